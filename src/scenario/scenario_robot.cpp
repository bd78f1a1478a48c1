// The robot, motors and controller sections of a scenario file.
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
#include "sections.hpp"

namespace armplan::yaml {
namespace {

void limits(const Ctx& c, const YAML::Node& n, const std::string& field, JointLimits& l) {
  const MapNode m(c, n, field, {"lower", "upper", "velocity", "acceleration", "effort"});
  if (m.has("lower")) l.lower = number(c, m.get("lower"), m.field("lower"));
  if (m.has("upper")) l.upper = number(c, m.get("upper"), m.field("upper"));
  if (m.has("velocity")) l.velocity = positiveNumber(c, m.get("velocity"), m.field("velocity"));
  if (m.has("acceleration"))
    l.acceleration = positiveNumber(c, m.get("acceleration"), m.field("acceleration"));
  if (m.has("effort")) l.effort = positiveNumber(c, m.get("effort"), m.field("effort"));
  if (l.lower > l.upper) c.fail(n, field, "lower limit is above the upper limit");
}

JointSpec joint(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const MapNode m(c, n, field,
                  {"name", "type", "a", "alpha", "d", "offset", "mass", "com", "inertia", "limits",
                   "radius", "box", "viscous", "coulomb", "armature"});
  JointSpec j;
  if (m.has("name")) j.name = string(c, m.get("name"), m.field("name"));
  if (m.has("type")) {
    const std::string t = string(c, m.get("type"), m.field("type"));
    if (t == "revolute")
      j.type = JointType::Revolute;
    else if (t == "prismatic")
      j.type = JointType::Prismatic;
    else
      c.fail(m.get("type"), m.field("type"), "expected revolute or prismatic, got '" + t + "'");
  }
  if (m.has("a")) j.a = number(c, m.get("a"), m.field("a"));
  if (m.has("alpha")) j.alpha = number(c, m.get("alpha"), m.field("alpha"));
  if (m.has("d")) j.d = number(c, m.get("d"), m.field("d"));
  if (m.has("offset")) j.offset = number(c, m.get("offset"), m.field("offset"));
  if (m.has("mass")) j.mass = nonNegativeNumber(c, m.get("mass"), m.field("mass"));
  if (m.has("com")) j.com = vec3(c, m.get("com"), m.field("com"));
  if (m.has("inertia")) {
    if (!j.com) c.fail(m.get("inertia"), m.field("inertia"), "an explicit inertia needs com");
    const auto v = numbers(c, m.get("inertia"), m.field("inertia"), 6);  // ixx iyy izz ixy ixz iyz
    Eigen::Matrix3d I;
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    j.inertia = I;
  }
  if (m.has("limits")) limits(c, m.get("limits"), m.field("limits"), j.limits);
  if (m.has("radius")) j.geometry.radius = positiveNumber(c, m.get("radius"), m.field("radius"));
  if (m.has("box")) {
    const MapNode b(c, m.get("box"), m.field("box"), {"size", "xyz", "rpy"});
    j.geometry.kind = LinkGeometry::Kind::Box;
    j.geometry.box_size = vec3(c, b.required("size"), b.field("size"));
    j.geometry.box_pose = pose(c, b);
  }
  if (m.has("viscous"))
    j.viscous_friction = nonNegativeNumber(c, m.get("viscous"), m.field("viscous"));
  if (m.has("coulomb"))
    j.coulomb_friction = nonNegativeNumber(c, m.get("coulomb"), m.field("coulomb"));
  if (m.has("armature")) j.armature = nonNegativeNumber(c, m.get("armature"), m.field("armature"));
  return j;
}

}  // namespace

RobotSpec robot(const Ctx& c, const YAML::Node& n) {
  const MapNode m(c, n, "robot",
                  {"name", "preset", "lengths", "masses", "radius", "joints", "urdf", "srdf",
                   "base_link", "tip_link", "continuous_range", "base", "tool", "payload",
                   "gravity", "limits", "coulomb_epsilon"});
  const int forms = (m.has("preset") ? 1 : 0) + (m.has("lengths") ? 1 : 0) +
                    (m.has("joints") ? 1 : 0) + (m.has("urdf") ? 1 : 0);
  if (forms != 1)
    c.fail(n, "robot",
           "give exactly one of preset, lengths (planar arm), joints (DH rows) or urdf");
  if (!m.has("urdf"))
    for (const char* k : {"srdf", "base_link", "tip_link", "continuous_range"})
      if (m.has(k)) c.fail(m.get(k), m.field(k), "only used with urdf");
  RobotSpec spec;
  if (m.has("urdf")) {
    UrdfOptions o;
    if (m.has("base_link")) o.base_link = string(c, m.get("base_link"), "robot.base_link");
    if (m.has("tip_link")) o.tip_link = string(c, m.get("tip_link"), "robot.tip_link");
    if (m.has("continuous_range"))
      o.continuous_range = positiveNumber(c, m.get("continuous_range"), "robot.continuous_range");
    const std::string urdf = c.path(string(c, m.get("urdf"), "robot.urdf"));
    try {
      spec = loadUrdf(urdf, o);
    } catch (const Error& e) {
      c.fail(m.get("urdf"), "robot.urdf", e.what());
    }
    if (m.has("srdf")) {  // its <disable_collisions> pairs, mapped through the URDF's links
      o.srdf = c.path(string(c, m.get("srdf"), "robot.srdf"));
      try {
        spec = loadUrdf(urdf, o);
      } catch (const Error& e) {
        c.fail(m.get("srdf"), "robot.srdf", e.what());
      }
    }
    for (const char* k : {"masses", "radius"})
      if (m.has(k)) c.fail(m.get(k), m.field(k), "only used with lengths");
  } else if (m.has("preset")) {
    const std::string p = string(c, m.get("preset"), "robot.preset");
    if (p == "puma560")
      spec = puma560();
    else if (p == "ur5e")
      spec = ur5e();
    else if (p == "generic7dof")
      spec = generic7Dof();
    else
      c.fail(m.get("preset"), "robot.preset",
             "unknown preset '" + p + "' (expected puma560, ur5e or generic7dof)");
    for (const char* k : {"masses", "radius"})
      if (m.has(k)) c.fail(m.get(k), m.field(k), "only used with lengths");
  } else if (m.has("lengths")) {
    const auto len = numbers(c, m.get("lengths"), "robot.lengths");
    if (len.empty() || len.size() > 32)
      c.fail(m.get("lengths"), "robot.lengths", "expected 1 to 32 links");
    for (size_t i = 0; i < len.size(); ++i)
      if (len[i] <= 0) c.fail(m.get("lengths")[i], "robot.lengths", "every length must be > 0");
    std::vector<double> mass(len.size(), 1.0);
    if (m.has("masses")) mass = numbers(c, m.get("masses"), "robot.masses", len.size());
    for (size_t i = 0; i < mass.size(); ++i)
      if (mass[i] < 0) c.fail(m.get("masses")[i], "robot.masses", "every mass must be >= 0");
    const double r = m.has("radius") ? positiveNumber(c, m.get("radius"), "robot.radius") : 0.02;
    spec = planarArm(len, mass, r);
  } else {
    const YAML::Node js = m.get("joints");
    if (!js.IsSequence() || js.size() == 0 || js.size() > 32)
      c.fail(js, "robot.joints", "expected a list of 1 to 32 joints");
    for (size_t i = 0; i < js.size(); ++i)
      spec.joints.push_back(joint(c, js[i], "robot.joints[" + std::to_string(i) + "]"));
    for (const char* k : {"masses", "radius"})
      if (m.has(k)) c.fail(m.get(k), m.field(k), "only used with lengths");
  }
  if (m.has("name")) spec.name = string(c, m.get("name"), "robot.name");
  if (m.has("limits")) {
    // Applied to every joint (after the preset), e.g. faster velocity limits.
    for (auto& j : spec.joints) limits(c, m.get("limits"), "robot.limits", j.limits);
  }
  if (m.has("base")) {
    // The base frame's pose in the world, and the base's own collision shapes (a pedestal) in
    // it; with a URDF they join the base link's.
    const MapNode b(c, m.get("base"), "robot.base", {"xyz", "rpy", "shape", "shapes"});
    spec.base = pose(c, b);
    for (Shape& sh : carriedShapes(c, b)) spec.base_shapes.push_back(std::move(sh));
  }
  if (m.has("tool")) {
    // With a URDF the tool is placed in the tip link's frame.
    const MapNode t(c, m.get("tool"), "robot.tool", {"xyz", "rpy", "shape", "shapes"});
    const Eigen::Isometry3d tool = pose(c, t);
    spec.tool = m.has("urdf") ? Eigen::Isometry3d(spec.tool * tool) : tool;
    spec.tool_shapes = carriedShapes(c, t);
  }
  if (m.has("gravity")) spec.gravity = vec3(c, m.get("gravity"), "robot.gravity");
  if (m.has("coulomb_epsilon"))
    spec.coulomb_epsilon = positiveNumber(c, m.get("coulomb_epsilon"), "robot.coulomb_epsilon");
  if (m.has("payload")) {
    const MapNode p(c, m.get("payload"), "robot.payload",
                    {"mass", "com", "inertia", "shape", "shapes"});
    spec.payload.shapes = carriedShapes(c, p);
    spec.payload.mass = nonNegativeNumber(c, p.required("mass"), p.field("mass"));
    if (p.has("com")) spec.payload.com = vec3(c, p.get("com"), p.field("com"));
    if (p.has("inertia")) {
      const auto v = numbers(c, p.get("inertia"), p.field("inertia"), 6);
      spec.payload.inertia << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    }
  }
  try {
    (void)RobotModel(spec);
  } catch (const Error& e) {
    c.fail(n, "robot", e.what());
  }
  return spec;
}

void motorField(const Ctx& c, const MapNode& m, MotorParams& mp) {
  auto num = [&](const char* k, double& out) {
    if (m.has(k)) out = number(c, m.get(k), m.field(k));
  };
  num("resistance", mp.resistance);
  num("inductance", mp.inductance);
  num("torque_constant", mp.torque_constant);
  num("back_emf_constant", mp.back_emf_constant);
  num("rotor_inertia", mp.rotor_inertia);
  num("rotor_viscous", mp.rotor_viscous);
  num("gear_ratio", mp.gear_ratio);
  if (m.has("voltage_limit")) {
    if (m.get("voltage_limit").IsScalar() && m.get("voltage_limit").Scalar() == "none")
      mp.voltage_limit.reset();
    else
      mp.voltage_limit = number(c, m.get("voltage_limit"), m.field("voltage_limit"));
  }
  if (m.has("current_limit")) {
    if (m.get("current_limit").IsScalar() && m.get("current_limit").Scalar() == "none")
      mp.current_limit.reset();
    else
      mp.current_limit = number(c, m.get("current_limit"), m.field("current_limit"));
  }
}

size_t jointIndex(const Ctx& c, const YAML::Node& node, const std::string& field,
                  const RobotSpec& spec) {
  const size_t dof = spec.joints.size();
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  // A joint's name defaults to joint<i> (1-based), as RobotModel names it.
  auto nameOf = [&](size_t k) {
    return spec.joints[k].name.empty() ? "joint" + std::to_string(k + 1) : spec.joints[k].name;
  };
  for (size_t k = 0; k < dof; ++k)
    if (!text.empty() && nameOf(k) == text) return k;
  if (text.empty() || std::isdigit(static_cast<unsigned char>(text[0])) == 0) {
    std::string known;
    for (size_t k = 0; k < dof; ++k) known += (known.empty() ? "" : ", ") + nameOf(k);
    c.fail(node, field,
           "no joint named '" + text + "' (joints: " + known + "; or give its 1-based index)");
  }
  return static_cast<size_t>(integer(c, node, field, 1, static_cast<long long>(dof))) - 1;
}

std::vector<MotorParams> motors(const Ctx& c, const YAML::Node& n, const RobotSpec& spec) {
  const size_t dof = spec.joints.size();
  const std::vector<std::string> fields = {"resistance",        "inductance",    "torque_constant",
                                           "back_emf_constant", "rotor_inertia", "rotor_viscous",
                                           "gear_ratio",        "voltage_limit", "current_limit"};
  std::vector<std::string> keys = fields;
  keys.push_back("preset");
  keys.push_back("joints");
  const MapNode m(c, n, "motors", keys);
  MotorPreset preset = MotorPreset::Thesis;
  if (m.has("preset")) {
    try {
      preset = motorPresetFromName(string(c, m.get("preset"), "motors.preset"));
    } catch (const Error& e) {
      c.fail(m.get("preset"), "motors.preset", e.what());
    }
  }
  MotorParams base = motorPreset(preset);
  motorField(c, m, base);  // fields at this level apply to every motor
  std::vector<MotorParams> out(dof, base);
  if (m.has("joints")) {
    const YAML::Node js = m.get("joints");
    if (!js.IsSequence()) c.fail(js, "motors.joints", "expected a list of per-joint overrides");
    std::vector<std::string> jkeys = fields;
    jkeys.push_back("joint");
    jkeys.push_back("preset");
    for (size_t i = 0; i < js.size(); ++i) {
      const std::string f = "motors.joints[" + std::to_string(i) + "]";
      const MapNode jm(c, js[i], f, jkeys);
      // The joint by its 1-based index or by its name.
      const long long idx =
          static_cast<long long>(jointIndex(c, jm.required("joint"), jm.field("joint"), spec)) + 1;
      MotorParams& mp = out[static_cast<size_t>(idx - 1)];
      if (jm.has("preset")) {
        try {
          mp = motorPreset(motorPresetFromName(string(c, jm.get("preset"), jm.field("preset"))));
        } catch (const Error& e) {
          c.fail(jm.get("preset"), jm.field("preset"), e.what());
        }
      }
      motorField(c, jm, mp);
    }
  }
  for (size_t j = 0; j < dof; ++j) {
    try {
      validateMotor(out[j], "motor " + std::to_string(j + 1));
    } catch (const Error& e) {
      c.fail(n, "motors", e.what());
    }
  }
  return out;
}

ControllerParams controller(const Ctx& c, const YAML::Node& n) {
  const MapNode m(c, n, "controller",
                  {"law", "bandwidth", "damping_ratio", "current_loop_time_constant",
                   "inductance_feedforward", "thesis_kp", "min_duration", "position_tolerance",
                   "velocity_tolerance", "max_settle_time", "divergence_error"});
  ControllerParams p;
  if (m.has("law")) {
    const std::string law = string(c, m.get("law"), "controller.law");
    if (law == "feedforward_pd")
      p.law = ControlLaw::FeedforwardPD;
    else if (law == "thesis_p")
      p.law = ControlLaw::ThesisP;
    else
      c.fail(m.get("law"), "controller.law",
             "expected feedforward_pd or thesis_p, got '" + law + "'");
  }
  auto pos = [&](const char* k, double& out) {
    if (m.has(k)) out = positiveNumber(c, m.get(k), m.field(k));
  };
  pos("bandwidth", p.bandwidth);
  pos("damping_ratio", p.damping_ratio);
  pos("current_loop_time_constant", p.current_loop_time_constant);
  pos("thesis_kp", p.thesis_kp);
  pos("min_duration", p.min_duration);
  pos("position_tolerance", p.position_tolerance);
  pos("velocity_tolerance", p.velocity_tolerance);
  pos("divergence_error", p.divergence_error);
  if (m.has("max_settle_time"))
    p.max_settle_time =
        nonNegativeNumber(c, m.get("max_settle_time"), "controller.max_settle_time");
  if (m.has("inductance_feedforward"))
    p.inductance_feedforward =
        boolean(c, m.get("inductance_feedforward"), "controller.inductance_feedforward");
  return p;
}

}  // namespace armplan::yaml
