#include "armplan/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "../util/utf8.hpp"
#include "armplan/collision/mesh_io.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"

namespace armplan {

namespace {

constexpr double kPi = 3.141592653589793;

/// Parsing context: the source name for messages.
struct Ctx {
  std::string src;
  std::string dir = ".";  // the scenario file's folder: files it names are relative to it

  /// `file` relative to the scenario's folder (absolute paths unchanged).
  [[nodiscard]] std::string path(const std::string& file) const {
    const std::filesystem::path p(file);
    return p.is_absolute() ? file : (std::filesystem::path(dir) / p).string();
  }

  [[nodiscard]] std::string loc(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return src;
    return src + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field,
                         const std::string& msg) const {
    throw Error(loc(n) + ": " + field + ": " + msg);
  }
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

/// A mapping node with its field path; every key must be in `allowed`.
class MapNode {
 public:
  MapNode(const Ctx& ctx, const YAML::Node& node, std::string path,
          std::vector<std::string> allowed)
      : ctx_(ctx), node_(node), path_(std::move(path)) {
    if (!node_.IsMap()) ctx_.fail(node_, path_, "expected a mapping");
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (!it->first.IsScalar()) ctx_.fail(it->first, path_, "keys must be plain strings");
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second) ctx_.fail(it->first, field(key), "duplicate key");
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        ctx_.fail(it->first, field(key), "unknown key (expected one of: " + join(allowed) + ")");
    }
  }
  [[nodiscard]] bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  [[nodiscard]] YAML::Node get(const std::string& key) const { return node_[key]; }
  [[nodiscard]] YAML::Node required(const std::string& key) const {
    if (!has(key)) ctx_.fail(node_, field(key), "missing required field");
    return node_[key];
  }
  [[nodiscard]] std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  [[nodiscard]] const YAML::Node& node() const { return node_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
};

/// Parses "1.5", "-2e-3", "pi", "-pi/2", "3*pi/4", "0.5*pi"; nullopt if not a number.
std::optional<double> parseNumber(const std::string& text) {
  std::string s;
  for (char c : text)
    if (c != ' ') s += c;
  if (s.empty()) return std::nullopt;
  auto plain = [](const std::string& t) -> std::optional<double> {
    if (t.empty()) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || errno == ERANGE) return std::nullopt;
    // Reject strtod's "inf"/"nan" spellings; YAML's .inf/.nan fail the check above.
    for (char c : t)
      if (std::isalpha(static_cast<unsigned char>(c)) && c != 'e' && c != 'E') return std::nullopt;
    return v;
  };
  const size_t p = s.find("pi");
  if (p == std::string::npos) return plain(s);
  double sign = 1.0;
  std::string before = s.substr(0, p), after = s.substr(p + 2);
  if (before == "-") {
    sign = -1.0;
    before.clear();
  } else if (before == "+") {
    before.clear();
  }
  double factor = 1.0;
  if (!before.empty()) {
    if (before.back() != '*') return std::nullopt;
    const auto f = plain(before.substr(0, before.size() - 1));
    if (!f) return std::nullopt;
    factor = *f;
  }
  double divisor = 1.0;
  if (!after.empty()) {
    if (after.front() != '/') return std::nullopt;
    const auto d = plain(after.substr(1));
    if (!d || *d == 0.0) return std::nullopt;
    divisor = *d;
  }
  return sign * factor * kPi / divisor;
}

double number(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a number");
  const auto v = parseNumber(n.Scalar());
  if (!v) c.fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
  if (!std::isfinite(*v)) c.fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
  return *v;
}

double positiveNumber(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const double v = number(c, n, field);
  if (v <= 0.0) c.fail(n, field, "must be > 0, got " + n.Scalar());
  return v;
}

double nonNegativeNumber(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const double v = number(c, n, field);
  if (v < 0.0) c.fail(n, field, "must be >= 0, got " + n.Scalar());
  return v;
}

long long integer(const Ctx& c, const YAML::Node& n, const std::string& field, long long lo,
                  long long hi) {
  if (!n.IsScalar()) c.fail(n, field, "expected an integer");
  const std::string& s = n.Scalar();
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    c.fail(n, field, "expected an integer, got '" + s + "'");
  if (v < lo || v > hi)
    c.fail(n, field,
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
  return v;
}

bool boolean(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected true or false");
  const std::string& s = n.Scalar();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  c.fail(n, field, "expected true or false, got '" + s + "'");
}

std::string string(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a string");
  const std::string& v = n.Scalar();
  if (!validUtf8(v)) c.fail(n, field, "is not valid UTF-8");
  for (const char ch : v)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F)
      c.fail(n, field, "contains a control character");
  if (v.size() > 1000) c.fail(n, field, "is longer than 1000 bytes");
  return v;
}

std::vector<double> numbers(const Ctx& c, const YAML::Node& n, const std::string& field,
                            std::optional<size_t> size = std::nullopt) {
  if (!n.IsSequence()) c.fail(n, field, "expected a list of numbers");
  if (size && n.size() != *size)
    c.fail(n, field,
           "expected " + std::to_string(*size) + " numbers, got " + std::to_string(n.size()));
  std::vector<double> v;
  for (size_t i = 0; i < n.size(); ++i)
    v.push_back(number(c, n[i], field + "[" + std::to_string(i) + "]"));
  return v;
}

Eigen::Vector3d vec3(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const auto v = numbers(c, n, field, 3);
  return {v[0], v[1], v[2]};
}

/// Fixed-axis roll-pitch-yaw [rad]: R = Rz(yaw)·Ry(pitch)·Rx(roll).
Eigen::Matrix3d rpy(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// {xyz: [..], rpy: [..]} (both optional) into an isometry.
Eigen::Isometry3d pose(const Ctx& c, const MapNode& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (m.has("xyz")) T.translation() = vec3(c, m.get("xyz"), m.field("xyz"));
  if (m.has("rpy")) T.linear() = rpy(vec3(c, m.get("rpy"), m.field("rpy")));
  return T;
}

Eigen::Isometry3d poseNode(const Ctx& c, const YAML::Node& n, const std::string& field) {
  return pose(c, MapNode(c, n, field, {"xyz", "rpy"}));
}

const std::vector<std::string> kShapeKeys = {"name",      "shape",  "xyz",     "rpy",    "size",
                                             "radius",    "length", "polygon", "height", "vertices",
                                             "triangles", "file",   "scale"};

/// Shape fields of an obstacle or zone mapping (keys checked by the caller).
Shape shape(const Ctx& c, const MapNode& m) {
  Shape s;
  const std::string kind = string(c, m.required("shape"), m.field("shape"));
  if (kind == "box")
    s.kind = Shape::Kind::Box;
  else if (kind == "sphere")
    s.kind = Shape::Kind::Sphere;
  else if (kind == "cylinder")
    s.kind = Shape::Kind::Cylinder;
  else if (kind == "capsule")
    s.kind = Shape::Kind::Capsule;
  else if (kind == "prism")
    s.kind = Shape::Kind::Prism;
  else if (kind == "mesh")
    s.kind = Shape::Kind::Mesh;
  else
    c.fail(m.get("shape"), m.field("shape"),
           "unknown shape '" + kind + "' (expected box, sphere, cylinder, capsule, prism or mesh)");
  s.pose = pose(c, m);
  auto need = [&](const char* key) { return m.required(key); };
  auto forbid = [&](std::initializer_list<const char*> keys) {
    for (const char* k : keys)
      if (m.has(k)) c.fail(m.get(k), m.field(k), "not used by shape '" + kind + "'");
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      s.size = vec3(c, need("size"), m.field("size"));
      for (int i = 0; i < 3; ++i)
        if (s.size[i] <= 0) c.fail(m.get("size"), m.field("size"), "every extent must be > 0");
      forbid({"radius", "length", "polygon", "height", "vertices", "triangles", "file", "scale"});
      break;
    case Shape::Kind::Sphere:
      s.radius = positiveNumber(c, need("radius"), m.field("radius"));
      forbid({"size", "length", "polygon", "height", "vertices", "triangles", "file", "scale"});
      break;
    case Shape::Kind::Cylinder:
    case Shape::Kind::Capsule:
      s.radius = positiveNumber(c, need("radius"), m.field("radius"));
      s.length = positiveNumber(c, need("length"), m.field("length"));
      forbid({"size", "polygon", "height", "vertices", "triangles", "file", "scale"});
      break;
    case Shape::Kind::Prism: {
      const YAML::Node poly = need("polygon");
      if (!poly.IsSequence() || poly.size() < 3)
        c.fail(poly, m.field("polygon"), "expected a list of at least 3 [x, y] points");
      for (size_t i = 0; i < poly.size(); ++i) {
        const auto p = numbers(c, poly[i], m.field("polygon") + "[" + std::to_string(i) + "]", 2);
        s.polygon.emplace_back(p[0], p[1]);
      }
      s.height = m.has("height") ? positiveNumber(c, m.get("height"), m.field("height")) : 1.0;
      forbid({"size", "radius", "length", "vertices", "triangles", "file", "scale"});
      break;
    }
    case Shape::Kind::Mesh: {
      forbid({"size", "radius", "length", "polygon", "height"});
      if (m.has("file")) {
        // A mesh file (STL, OBJ, DAE, ...) relative to the scenario file, scaled per axis.
        forbid({"vertices", "triangles"});
        Eigen::Vector3d scale = Eigen::Vector3d::Ones();
        if (m.has("scale")) {
          const YAML::Node sc = m.get("scale");
          scale = sc.IsSequence()
                      ? vec3(c, sc, m.field("scale"))
                      : Eigen::Vector3d::Constant(positiveNumber(c, sc, m.field("scale")));
          if ((scale.array() <= 0.0).any())
            c.fail(sc, m.field("scale"), "every factor must be > 0");
        }
        const Eigen::Isometry3d placed = s.pose;
        try {
          s = loadMesh(c.path(string(c, m.get("file"), m.field("file"))), scale);
        } catch (const Error& e) {
          c.fail(m.get("file"), m.field("file"), e.what());
        }
        s.pose = placed;
        break;
      }
      if (m.has("scale")) c.fail(m.get("scale"), m.field("scale"), "only used with file");
      const YAML::Node v = need("vertices"), t = need("triangles");
      if (!v.IsSequence() || !t.IsSequence())
        c.fail(m.node(), m.path(), "mesh vertices and triangles must be lists");
      for (size_t i = 0; i < v.size(); ++i)
        s.vertices.push_back(vec3(c, v[i], m.field("vertices") + "[" + std::to_string(i) + "]"));
      for (size_t i = 0; i < t.size(); ++i) {
        const std::string f = m.field("triangles") + "[" + std::to_string(i) + "]";
        if (!t[i].IsSequence() || t[i].size() != 3) c.fail(t[i], f, "expected 3 vertex indices");
        std::array<int, 3> tri{};
        for (size_t k = 0; k < 3; ++k)
          tri[k] = static_cast<int>(
              integer(c, t[i][k], f, 0, static_cast<long long>(s.vertices.size()) - 1));
        s.triangles.push_back(tri);
      }
      break;
    }
  }
  try {
    validateShape(s, m.path());
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(m.path() + ": ", 0) == 0) what.erase(0, m.path().size() + 2);  // c.fail adds it
    c.fail(m.node(), m.path(), what);
  }
  return s;
}

Obstacle obstacle(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const MapNode m(c, n, field, kShapeKeys);
  Obstacle o;
  o.name = string(c, m.required("name"), m.field("name"));
  o.shape = shape(c, m);
  return o;
}

HazardZone hazard(const Ctx& c, const YAML::Node& n, const std::string& field) {
  std::vector<std::string> keys = kShapeKeys;
  keys.push_back("multiplier");
  keys.push_back("forbidden");
  const MapNode m(c, n, field, keys);
  HazardZone z;
  z.name = string(c, m.required("name"), m.field("name"));
  z.shape = shape(c, m);
  if (m.has("multiplier")) {
    z.multiplier = number(c, m.get("multiplier"), m.field("multiplier"));
    if (z.multiplier < 1.0) c.fail(m.get("multiplier"), m.field("multiplier"), "must be >= 1");
  }
  if (m.has("forbidden")) z.forbidden = boolean(c, m.get("forbidden"), m.field("forbidden"));
  return z;
}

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

RobotSpec robot(const Ctx& c, const YAML::Node& n) {
  const MapNode m(
      c, n, "robot",
      {"name", "preset", "lengths", "masses", "radius", "joints", "urdf", "base_link", "tip_link",
       "continuous_range", "base", "tool", "payload", "gravity", "limits", "coulomb_epsilon"});
  const int forms = (m.has("preset") ? 1 : 0) + (m.has("lengths") ? 1 : 0) +
                    (m.has("joints") ? 1 : 0) + (m.has("urdf") ? 1 : 0);
  if (forms != 1)
    c.fail(n, "robot",
           "give exactly one of preset, lengths (planar arm), joints (DH rows) or urdf");
  if (!m.has("urdf"))
    for (const char* k : {"base_link", "tip_link", "continuous_range"})
      if (m.has(k)) c.fail(m.get(k), m.field(k), "only used with urdf");
  RobotSpec spec;
  if (m.has("urdf")) {
    UrdfOptions o;
    if (m.has("base_link")) o.base_link = string(c, m.get("base_link"), "robot.base_link");
    if (m.has("tip_link")) o.tip_link = string(c, m.get("tip_link"), "robot.tip_link");
    if (m.has("continuous_range"))
      o.continuous_range = positiveNumber(c, m.get("continuous_range"), "robot.continuous_range");
    try {
      spec = loadUrdf(c.path(string(c, m.get("urdf"), "robot.urdf")), o);
    } catch (const Error& e) {
      c.fail(m.get("urdf"), "robot.urdf", e.what());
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
  if (m.has("base")) spec.base = poseNode(c, m.get("base"), "robot.base");
  if (m.has("tool")) {
    // With a URDF the tool is placed in the tip link's frame.
    const Eigen::Isometry3d tool = poseNode(c, m.get("tool"), "robot.tool");
    spec.tool = m.has("urdf") ? Eigen::Isometry3d(spec.tool * tool) : tool;
  }
  if (m.has("gravity")) spec.gravity = vec3(c, m.get("gravity"), "robot.gravity");
  if (m.has("coulomb_epsilon"))
    spec.coulomb_epsilon = positiveNumber(c, m.get("coulomb_epsilon"), "robot.coulomb_epsilon");
  if (m.has("payload")) {
    const MapNode p(c, m.get("payload"), "robot.payload", {"mass", "com", "inertia"});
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
      const YAML::Node jn = jm.required("joint");
      long long idx = 0;
      const std::string text = jn.IsScalar() ? jn.Scalar() : std::string();
      for (size_t k = 0; k < dof && idx == 0; ++k)
        if (!text.empty() && spec.joints[k].name == text) idx = static_cast<long long>(k) + 1;
      if (idx == 0) {
        if (text.empty() || std::isdigit(static_cast<unsigned char>(text[0])) == 0) {
          std::string known;
          for (const JointSpec& j : spec.joints) known += (known.empty() ? "" : ", ") + j.name;
          c.fail(
              jn, jm.field("joint"),
              "no joint named '" + text + "' (joints: " + known + "; or give its 1-based index)");
        }
        idx = integer(c, jn, jm.field("joint"), 1, static_cast<long long>(dof));
      }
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

Target target(const Ctx& c, const YAML::Node& n, const std::string& field, size_t dof) {
  const MapNode m(c, n, field, {"q", "tip"});
  if (m.has("q") == m.has("tip"))
    c.fail(n, field, "give exactly one of q (joint values) or tip (position)");
  Target t;
  if (m.has("q")) {
    const auto v = numbers(c, m.get("q"), m.field("q"), dof);
    t.q = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  } else {
    t.tip = vec3(c, m.get("tip"), m.field("tip"));
  }
  return t;
}

Event event(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const std::vector<std::string> effects = {"add_obstacle", "move_obstacle", "resize_obstacle",
                                            "remove_obstacle", "add_hazard"};
  std::vector<std::string> keys = {"name", "at"};
  keys.insert(keys.end(), effects.begin(), effects.end());
  const MapNode m(c, n, field, keys);
  Event e;
  e.location = c.loc(n);
  e.name = m.has("name") ? string(c, m.get("name"), m.field("name")) : field;
  const MapNode at(c, m.required("at"), m.field("at"), {"path_index", "time", "distance"});
  if ((at.has("path_index") ? 1 : 0) + (at.has("time") ? 1 : 0) + (at.has("distance") ? 1 : 0) != 1)
    c.fail(at.node(), at.path(), "give exactly one of path_index, time or distance");
  if (at.has("path_index")) {
    e.trigger.kind = EventTrigger::Kind::PathIndex;
    e.trigger.path_index =
        static_cast<int>(integer(c, at.get("path_index"), at.field("path_index"), 0, 1000000));
  } else if (at.has("time")) {
    e.trigger.kind = EventTrigger::Kind::Time;
    e.trigger.time = nonNegativeNumber(c, at.get("time"), at.field("time"));
  } else {
    e.trigger.kind = EventTrigger::Kind::Distance;
    e.trigger.distance = nonNegativeNumber(c, at.get("distance"), at.field("distance"));
  }
  int count = 0;
  for (const auto& k : effects) count += m.has(k) ? 1 : 0;
  if (count != 1) c.fail(n, field, "give exactly one effect: " + join(effects));
  if (m.has("add_obstacle")) {
    e.effect.kind = EventEffect::Kind::AddObstacle;
    e.effect.obstacle = obstacle(c, m.get("add_obstacle"), m.field("add_obstacle"));
  } else if (m.has("move_obstacle")) {
    e.effect.kind = EventEffect::Kind::MoveObstacle;
    const MapNode mm(c, m.get("move_obstacle"), m.field("move_obstacle"), {"name", "xyz", "rpy"});
    e.effect.target = string(c, mm.required("name"), mm.field("name"));
    if (!mm.has("xyz") && !mm.has("rpy")) c.fail(mm.node(), mm.path(), "give xyz and/or rpy");
    // A part not given keeps the obstacle's current value.
    if (mm.has("xyz")) e.effect.xyz = vec3(c, mm.get("xyz"), mm.field("xyz"));
    if (mm.has("rpy")) e.effect.rotation = rpy(vec3(c, mm.get("rpy"), mm.field("rpy")));
  } else if (m.has("resize_obstacle")) {
    e.effect.kind = EventEffect::Kind::ResizeObstacle;
    const MapNode rm(c, m.get("resize_obstacle"), m.field("resize_obstacle"),
                     {"name", "size", "radius", "length", "height", "scale"});
    e.effect.target = string(c, rm.required("name"), rm.field("name"));
    if (rm.has("size")) e.effect.size = vec3(c, rm.get("size"), rm.field("size"));
    if (rm.has("radius")) e.effect.radius = positiveNumber(c, rm.get("radius"), rm.field("radius"));
    if (rm.has("length")) e.effect.length = positiveNumber(c, rm.get("length"), rm.field("length"));
    if (rm.has("height")) e.effect.height = positiveNumber(c, rm.get("height"), rm.field("height"));
    if (rm.has("scale")) e.effect.scale = positiveNumber(c, rm.get("scale"), rm.field("scale"));
    if (!rm.has("size") && !rm.has("radius") && !rm.has("length") && !rm.has("height") &&
        !rm.has("scale"))
      c.fail(rm.node(), rm.path(), "give size, radius, length, height or scale");
  } else if (m.has("remove_obstacle")) {
    e.effect.kind = EventEffect::Kind::RemoveObstacle;
    const MapNode rm(c, m.get("remove_obstacle"), m.field("remove_obstacle"), {"name"});
    e.effect.target = string(c, rm.required("name"), rm.field("name"));
  } else {
    e.effect.kind = EventEffect::Kind::AddHazard;
    e.effect.hazard = hazard(c, m.get("add_hazard"), m.field("add_hazard"));
  }
  return e;
}

}  // namespace

std::string Scenario::where(const std::string& field) const {
  const auto it = locations.find(field);
  return (it != locations.end() ? it->second : source) + ": " + field + ": ";
}

PlannerKind plannerFromName(std::string_view name) {
  if (name == "mpdstar") return PlannerKind::MPDStarLite;
  if (name == "dstar") return PlannerKind::DStarLite;
  if (name == "astar") return PlannerKind::AStar;
  throw Error("unknown planner '" + std::string(name) + "' (expected mpdstar, dstar or astar)");
}

const char* plannerName(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::MPDStarLite:
      return "mpdstar";
    case PlannerKind::DStarLite:
      return "dstar";
    case PlannerKind::AStar:
      return "astar";
  }
  return "unknown";
}

Scenario parseScenario(std::string_view yaml, const std::string& source) {
  Ctx c{source};
  if (const auto parent = std::filesystem::path(source).parent_path(); !parent.empty())
    c.dir = parent.string();
  if (yaml.size() > (8u << 20)) throw Error(source + ": scenario file is larger than 8 MiB");
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": yaml: " + e.msg);
  }
  if (!root.IsMap()) throw Error(source + ":1:1: scenario: expected a mapping of sections");
  Scenario s;
  s.source = source;
  try {
    const MapNode m(c, root, "",
                    {"name", "description", "robot", "motors", "controller", "simulation",
                     "collision", "obstacles", "hazards", "roadmap", "costs", "start", "goal",
                     "planner", "heuristic", "events", "outputs", "threads"});
    if (m.has("name")) s.name = string(c, m.get("name"), "name");
    if (m.has("description")) s.description = string(c, m.get("description"), "description");
    s.locations["robot"] = c.loc(m.required("robot"));
    s.robot = robot(c, m.get("robot"));
    const size_t dof = s.robot.joints.size();
    if (m.has("motors")) {
      s.locations["motors"] = c.loc(m.get("motors"));
      s.motors = motors(c, m.get("motors"), s.robot);
    } else {
      s.motors.assign(dof, motorPreset(MotorPreset::Thesis));
    }
    if (m.has("controller")) s.controller = controller(c, m.get("controller"));
    if (m.has("simulation")) {
      const MapNode sm(c, m.get("simulation"), "simulation",
                       {"dt", "electrical", "regeneration", "regeneration_efficiency", "energy",
                        "evaluation", "plant"});
      s.locations["simulation"] = c.loc(sm.node());
      if (sm.has("dt")) {
        s.simulation.dt = positiveNumber(c, sm.get("dt"), "simulation.dt");
        s.locations["simulation.dt"] = c.loc(sm.get("dt"));
      }
      if (sm.has("electrical")) {
        const std::string e = string(c, sm.get("electrical"), "simulation.electrical");
        if (e == "dynamic")
          s.simulation.electrical = ElectricalModel::Dynamic;
        else if (e == "quasi_static")
          s.simulation.electrical = ElectricalModel::QuasiStatic;
        else if (e == "auto")
          s.simulation.electrical = ElectricalModel::Auto;
        else
          c.fail(sm.get("electrical"), "simulation.electrical",
                 "expected dynamic, quasi_static or auto, got '" + e + "'");
      }
      if (sm.has("regeneration"))
        s.simulation.regeneration = boolean(c, sm.get("regeneration"), "simulation.regeneration");
      if (sm.has("regeneration_efficiency")) {
        s.simulation.regeneration_efficiency =
            number(c, sm.get("regeneration_efficiency"), "simulation.regeneration_efficiency");
        if (s.simulation.regeneration_efficiency < 0 || s.simulation.regeneration_efficiency > 1)
          c.fail(sm.get("regeneration_efficiency"), "simulation.regeneration_efficiency",
                 "must be in [0, 1]");
      }
      if (sm.has("energy")) s.energy = boolean(c, sm.get("energy"), "simulation.energy");
      if (sm.has("evaluation")) {
        const std::string e = string(c, sm.get("evaluation"), "simulation.evaluation");
        if (e == "eager")
          s.simulation.evaluation = EnergyEvaluation::Eager;
        else if (e == "fast")
          s.simulation.evaluation = EnergyEvaluation::Fast;
        else if (e == "lazy")
          s.simulation.evaluation = EnergyEvaluation::Lazy;
        else
          c.fail(sm.get("evaluation"), "simulation.evaluation",
                 "expected eager, fast or lazy, got '" + e + "'");
      }
      if (sm.has("plant")) {
        const MapNode pm(c, sm.get("plant"), "simulation.plant",
                         {"payload_mass", "payload_com", "mass_scale", "friction_scale"});
        PlantMismatch& p = s.simulation.plant;
        // A value in [lo, hi] (lo excluded when open_lo); `range` spells the interval.
        auto bounded = [&](const char* key, double lo, double hi, bool open_lo, const char* range) {
          const std::string field = std::string("simulation.plant.") + key;
          const double v = number(c, pm.get(key), field);
          if (v < lo || (open_lo && v == lo) || v > hi)
            c.fail(pm.get(key), field,
                   std::string("must be in ") + range + ", got " + pm.get(key).Scalar());
          return v;
        };
        if (pm.has("payload_mass"))
          p.payload_mass = bounded("payload_mass", 0.0, 1e4, false, "[0, 10000] kg");
        if (pm.has("payload_com")) {
          p.payload_com = vec3(c, pm.get("payload_com"), "simulation.plant.payload_com");
          if (p.payload_com.cwiseAbs().maxCoeff() > kMaxRobotDimension)
            c.fail(pm.get("payload_com"), "simulation.plant.payload_com",
                   "must lie within 10000 m of the tool frame");
        }
        if (pm.has("mass_scale")) p.mass_scale = bounded("mass_scale", 0.0, 1e3, true, "(0, 1000]");
        if (pm.has("friction_scale"))
          p.friction_scale = bounded("friction_scale", 0.0, 1e3, false, "[0, 1000]");
      }
    }
    if (s.energy) {  // an unstable dt or a bad controller is a scenario error
      try {
        (void)EdgeSimulator(RobotModel(s.robot), s.motors, s.controller, s.simulation);
      } catch (const Error& e) {
        const std::string where =
            s.locations.count("simulation.dt") ? "simulation.dt" : "simulation";
        throw Error(s.where(where) + e.what());
      }
    }
    if (m.has("collision")) {
      const MapNode cm(c, m.get("collision"), "collision", {"self_collision", "padding"});
      if (cm.has("self_collision"))
        s.collision.self_collision =
            boolean(c, cm.get("self_collision"), "collision.self_collision");
      if (cm.has("padding"))
        s.collision.padding = nonNegativeNumber(c, cm.get("padding"), "collision.padding");
    }
    std::set<std::string> names;
    if (m.has("obstacles")) {
      const YAML::Node os = m.get("obstacles");
      if (!os.IsSequence()) c.fail(os, "obstacles", "expected a list");
      for (size_t i = 0; i < os.size(); ++i) {
        const std::string f = "obstacles[" + std::to_string(i) + "]";
        s.world.obstacles.push_back(obstacle(c, os[i], f));
        if (!names.insert(s.world.obstacles.back().name).second)
          c.fail(os[i], f + ".name",
                 "duplicate obstacle name '" + s.world.obstacles.back().name + "'");
      }
    }
    if (m.has("hazards")) {
      const YAML::Node hs = m.get("hazards");
      if (!hs.IsSequence()) c.fail(hs, "hazards", "expected a list");
      for (size_t i = 0; i < hs.size(); ++i)
        s.world.hazards.push_back(hazard(c, hs[i], "hazards[" + std::to_string(i) + "]"));
    }
    if (m.has("roadmap")) {
      const MapNode rm(c, m.get("roadmap"), "roadmap",
                       {"sampler", "nodes", "k", "radius", "seed", "resolution", "tip_cell",
                        "conservative", "attempts_per_node", "file"});
      if (rm.has("sampler")) {
        try {
          s.roadmap.sampler = samplerFromName(string(c, rm.get("sampler"), "roadmap.sampler"));
        } catch (const Error& e) {
          c.fail(rm.get("sampler"), "roadmap.sampler", e.what());
        }
      }
      for (const char* key : {"nodes", "k", "radius", "resolution"})
        if (rm.has(key)) s.locations[std::string("roadmap.") + key] = c.loc(rm.get(key));
      if (rm.has("nodes"))
        s.roadmap.nodes =
            static_cast<int>(integer(c, rm.get("nodes"), "roadmap.nodes", 0, 2000000));
      if (rm.has("k"))
        s.roadmap.k = static_cast<int>(integer(c, rm.get("k"), "roadmap.k", 1, 1000));
      if (rm.has("radius"))
        s.roadmap.radius = positiveNumber(c, rm.get("radius"), "roadmap.radius");
      if (rm.has("seed"))
        s.roadmap.seed =
            static_cast<std::uint64_t>(integer(c, rm.get("seed"), "roadmap.seed", 0, (1ll << 62)));
      if (rm.has("resolution"))
        s.roadmap.resolution = positiveNumber(c, rm.get("resolution"), "roadmap.resolution");
      if (rm.has("tip_cell"))
        s.roadmap.tip_cell = positiveNumber(c, rm.get("tip_cell"), "roadmap.tip_cell");
      if (rm.has("conservative"))
        s.roadmap.conservative = boolean(c, rm.get("conservative"), "roadmap.conservative");
      if (rm.has("attempts_per_node"))
        s.roadmap.attempts_per_node = static_cast<int>(
            integer(c, rm.get("attempts_per_node"), "roadmap.attempts_per_node", 1, 100000));
      if (rm.has("file")) {
        s.roadmap_file = string(c, rm.get("file"), "roadmap.file");
        s.locations["roadmap.file"] = c.loc(rm.get("file"));
      }
    }
    if (m.has("costs")) {
      const MapNode cm(c, m.get("costs"), "costs", {"energy", "length", "time"});
      if (cm.has("energy")) s.costs.energy = nonNegativeNumber(c, cm.get("energy"), "costs.energy");
      if (cm.has("length")) s.costs.length = nonNegativeNumber(c, cm.get("length"), "costs.length");
      if (cm.has("time")) s.costs.time = nonNegativeNumber(c, cm.get("time"), "costs.time");
      if (s.costs.energy == 0 && s.costs.length == 0 && s.costs.time == 0)
        c.fail(cm.node(), "costs", "at least one weight must be > 0");
    }
    if (!s.energy) s.costs.energy = 0.0;
    if (!s.energy && s.costs.length == 0 && s.costs.time == 0) s.costs.length = 1.0;
    s.locations["start"] = c.loc(m.required("start"));
    s.start = target(c, m.get("start"), "start", dof);
    s.locations["goal"] = c.loc(m.required("goal"));
    s.goal = target(c, m.get("goal"), "goal", dof);
    if (m.has("planner")) {
      try {
        s.planner = plannerFromName(string(c, m.get("planner"), "planner"));
      } catch (const Error& e) {
        c.fail(m.get("planner"), "planner", e.what());
      }
    }
    if (m.has("heuristic")) {
      const std::string h = string(c, m.get("heuristic"), "heuristic");
      if (h == "energy")
        s.energy_heuristic = true;
      else if (h == "zero")
        s.energy_heuristic = false;
      else
        c.fail(m.get("heuristic"), "heuristic", "expected energy or zero, got '" + h + "'");
    }
    if (m.has("events")) {
      const YAML::Node es = m.get("events");
      if (!es.IsSequence()) c.fail(es, "events", "expected a list");
      std::set<std::string> live = names;
      for (size_t i = 0; i < es.size(); ++i) {
        const std::string f = "events[" + std::to_string(i) + "]";
        Event e = event(c, es[i], f);
        const auto& eff = e.effect;
        if (eff.kind == EventEffect::Kind::AddObstacle) {
          if (!live.insert(eff.obstacle.name).second)
            c.fail(es[i], f, "obstacle '" + eff.obstacle.name + "' already exists");
        } else if (eff.kind != EventEffect::Kind::AddHazard) {
          if (!live.count(eff.target))
            c.fail(es[i], f, "no obstacle named '" + eff.target + "' exists at this event");
          if (eff.kind == EventEffect::Kind::RemoveObstacle) live.erase(eff.target);
        }
        s.events.push_back(std::move(e));
      }
    }
    if (m.has("outputs")) {
      const MapNode om(c, m.get("outputs"), "outputs", {"plots", "trajectory", "roadmap_json"});
      if (om.has("plots")) s.outputs.plots = boolean(c, om.get("plots"), "outputs.plots");
      if (om.has("trajectory"))
        s.outputs.trajectory = boolean(c, om.get("trajectory"), "outputs.trajectory");
      if (om.has("roadmap_json"))
        s.outputs.roadmap_json = boolean(c, om.get("roadmap_json"), "outputs.roadmap_json");
    }
    if (m.has("threads"))
      s.roadmap.threads = static_cast<int>(integer(c, m.get("threads"), "threads", 0, 1024));
  } catch (const YAML::Exception& e) {  // e.g. a bad node access deep inside yaml-cpp
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": yaml: " + e.msg);
  }
  return s;
}

Scenario loadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseScenario(ss.str(), path);
}

}  // namespace armplan
