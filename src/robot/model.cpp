// The immutable robot model: validation of a RobotSpec, link frames, inertias and geometry.
#include "armplan/robot/model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "armplan/collision/world.hpp"
#include "armplan/error.hpp"

namespace armplan {
namespace {

std::string jointLabel(const RobotSpec& spec, size_t i) {
  std::ostringstream os;
  os << "robot '" << spec.name << "' joint " << (i + 1);
  if (!spec.joints[i].name.empty()) os << " ('" << spec.joints[i].name << "')";
  return os.str();
}

[[noreturn]] void fail(const RobotSpec& spec, size_t i, const std::string& field,
                       const std::string& msg) {
  throw Error(jointLabel(spec, i) + ": " + field + ": " + msg);
}

void requireFinite(const RobotSpec& spec, size_t i, const std::string& field, double v) {
  if (!std::isfinite(v)) fail(spec, i, field, "must be finite, got " + std::to_string(v));
}

void requireNonNegative(const RobotSpec& spec, size_t i, const std::string& field, double v) {
  requireFinite(spec, i, field, v);
  if (v < 0.0) fail(spec, i, field, "must be >= 0, got " + std::to_string(v));
}

void requirePositive(const RobotSpec& spec, size_t i, const std::string& field, double v) {
  requireFinite(spec, i, field, v);
  if (v <= 0.0) fail(spec, i, field, "must be > 0, got " + std::to_string(v));
}

/// Symmetric and positive semidefinite (zero principal moments are allowed: published models
/// such as the PUMA 560 give degenerate inertias for massless or slender links).
void requireInertia(const RobotSpec& spec, size_t i, const std::string& field,
                    const Eigen::Matrix3d& inertia) {
  if (!inertia.allFinite()) fail(spec, i, field, "must be finite");
  const double scale = std::max(1e-12, inertia.cwiseAbs().maxCoeff());
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    fail(spec, i, field, "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia, Eigen::EigenvaluesOnly);
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale) {
    std::ostringstream os;
    os << "must be positive semidefinite, smallest eigenvalue " << eig.eigenvalues().minCoeff();
    fail(spec, i, field, os.str());
  }
}

/// Rotation taking z to the unit vector `axis`.
Eigen::Isometry3d turnZTo(const Eigen::Vector3d& axis) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  return T;
}

/// Standard DH transform without the joint motion: Rz(offset)·Tz(d)·Tx(a)·Rx(α).
Eigen::Isometry3d dhTransform(const JointSpec& j) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(j.offset, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(j.a * std::cos(j.offset), j.a * std::sin(j.offset), j.d);
  return T;
}

bool isRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         R.determinant() > 0.0;
}

}  // namespace

void mergeInto(RigidBodyInertia& a, const RigidBodyInertia& b, const Eigen::Isometry3d& pose) {
  const double m = a.mass + b.mass;
  if (m <= 0.0) return;
  const Eigen::Vector3d cb = pose * b.com;
  const Eigen::Vector3d c = (a.mass * a.com + b.mass * cb) / m;
  auto shifted = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass *
                           (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  const Eigen::Matrix3d rb = pose.linear();
  a.inertia = a.inertia + shifted(a.mass, a.com - c) + rb * b.inertia * rb.transpose() +
              shifted(b.mass, cb - c);
  a.mass = m;
  a.com = c;
}

Eigen::Matrix3d solidCylinderInertia(double mass, double radius, double length,
                                     const Eigen::Vector3d& axis) {
  const double axial = 0.5 * mass * radius * radius;
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  const Eigen::Vector3d u = axis.normalized();
  return transverse * Eigen::Matrix3d::Identity() + (axial - transverse) * u * u.transpose();
}

void checkSize(const RobotModel& model, Eigen::Index size, const char* what) {
  if (size != model.dof()) {
    std::ostringstream os;
    os << what << ": expected " << model.dof() << " entries, got " << size;
    throw Error(os.str());
  }
}

RobotModel::RobotModel(RobotSpec spec) : spec_(std::move(spec)) {
  const size_t n = spec_.joints.size();
  if (n == 0) throw Error("robot '" + spec_.name + "': needs at least one joint");
  if (!spec_.gravity.allFinite()) throw Error("robot '" + spec_.name + "': gravity must be finite");
  if (!spec_.base.matrix().allFinite())
    throw Error("robot '" + spec_.name + "': base must be finite");
  if (!spec_.tool.matrix().allFinite())
    throw Error("robot '" + spec_.name + "': tool must be finite");
  if (!(spec_.coulomb_epsilon > 0.0) || !std::isfinite(spec_.coulomb_epsilon))
    throw Error("robot '" + spec_.name + "': coulomb_epsilon must be finite and > 0");
  allowed_.assign((n + 1) * (n + 1), 0);
  for (const auto& [a, b] : spec_.allowed_collisions) {
    if (a < kBaseLink || b < kBaseLink || a >= static_cast<int>(n) || b >= static_cast<int>(n) ||
        a == b)
      throw Error("robot '" + spec_.name + "': allowed collision pair (" + std::to_string(a + 1) +
                  ", " + std::to_string(b + 1) + ") needs two different links of 1 to " +
                  std::to_string(n) + " (0: the base)");
    const auto ua = static_cast<size_t>(a + 1), ub = static_cast<size_t>(b + 1);
    allowed_[ua * (n + 1) + ub] = 1;
    allowed_[ub * (n + 1) + ua] = 1;
  }
  bodies_.resize(n);
  cos_alpha_.resize(n);
  sin_alpha_.resize(n);
  size_t placed = 0;
  for (const JointSpec& j : spec_.joints) placed += j.placement.has_value();
  if (placed != 0 && placed != n)
    throw Error("robot '" + spec_.name +
                "': give joint placements for every joint or for none (DH rows)");
  placements_ = placed == n;
  post_.assign(n, Eigen::Isometry3d::Identity());
  link_frame_.assign(n, Eigen::Isometry3d::Identity());
  theta_offset_.assign(n, 0.0);
  shift_.assign(n, Eigen::Vector3d::Zero());
  // Joint frames turned so that each axis is z: A_i = origin_i · turn(z → axis_i).
  std::vector<Eigen::Isometry3d> turn(n), joint_frame(n);
  for (size_t i = 0; i < n && placements_; ++i) {
    const JointSpec& j = spec_.joints[i];
    const JointPlacement& p = *j.placement;
    for (const auto& [field, v] : {std::pair{"a", j.a}, std::pair{"alpha", j.alpha},
                                   std::pair{"d", j.d}, std::pair{"offset", j.offset}})
      if (v != 0.0) fail(spec_, i, field, "must be 0 for a joint given by its placement");
    if (!isRotation(p.origin.linear()))
      fail(spec_, i, "placement.origin", "rotation must be finite and orthonormal");
    if (!p.origin.translation().allFinite() ||
        p.origin.translation().cwiseAbs().maxCoeff() > kMaxRobotDimension)
      fail(spec_, i, "placement.origin",
           "translation must be finite and within ±" + std::to_string(kMaxRobotDimension) + " m");
    if (!p.axis.allFinite() || !(p.axis.norm() > 1e-9))
      fail(spec_, i, "placement.axis", "must be finite and non-zero");
    turn[i] = turnZTo(p.axis.normalized());
    joint_frame[i] = p.origin * turn[i];
  }
  if (placements_) {
    base_ = spec_.base * joint_frame[0];
    tool_ = Eigen::Isometry3d::Identity();
    // G_i = turn_iᵀ · A_{i+1}. Its rotation is Rz(θ₀)·Rx(α)·Rz(γ); the trailing Rz(γ) commutes
    // with the next joint's motion about z, so it moves into the next G (frame i turns by −γ
    // about its z). Each joint is then a DH-like Rz(q + θ₀)·Rx(α) with a full translation, and
    // forward kinematics costs what a DH row's does.
    Eigen::Matrix3d carry = Eigen::Matrix3d::Identity();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Isometry3d next = i + 1 < n ? joint_frame[i + 1] : spec_.tool;
      const Eigen::Isometry3d G = turn[i].inverse() * next;
      const Eigen::Matrix3d R = carry * G.linear();
      const Eigen::Vector3d p = carry * G.translation();
      const double sb = std::hypot(R(0, 2), R(1, 2));
      const double alpha = std::atan2(sb, R(2, 2));
      const double theta0 =
          sb > 1e-12 ? std::atan2(R(0, 2), -R(1, 2)) : std::atan2(R(1, 0), R(0, 0));
      const Eigen::Matrix3d head = (Eigen::AngleAxisd(theta0, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
      const Eigen::Matrix3d rest = head.transpose() * R;  // Rz(γ)
      const double gamma = std::atan2(rest(1, 0), rest(0, 0));
      theta_offset_[i] = theta0;
      cos_alpha_[i] = std::cos(alpha);
      sin_alpha_[i] = std::sin(alpha);
      shift_[i] = Eigen::AngleAxisd(-theta0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * p;
      post_[i].linear() = head;
      post_[i].translation() = p;
      carry = Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      link_frame_[i] = Eigen::Isometry3d(carry) * next.inverse();
    }
    tool_ = Eigen::Isometry3d(carry);
  } else {
    base_ = spec_.base;
    tool_ = spec_.tool;
    for (size_t i = 0; i < n; ++i) {
      const JointSpec& j = spec_.joints[i];
      post_[i] = dhTransform(j);
      theta_offset_[i] = j.offset;
      shift_[i] = Eigen::Vector3d(j.a, 0.0, j.d);
      cos_alpha_[i] = std::cos(j.alpha);
      sin_alpha_[i] = std::sin(j.alpha);
    }
  }
  // Origin of frame i-1 seen from frame i (at q = 0; for all q at a revolute joint):
  // -Rx(-α)·[a, 0, d] for a DH row.
  auto previousOrigin = [&](size_t i) {
    const JointSpec& j = spec_.joints[i];
    return placements_ ? Eigen::Vector3d(-(post_[i].linear().transpose() * post_[i].translation()))
                       : Eigen::Vector3d(-j.a, -j.d * sin_alpha_[i], -j.d * cos_alpha_[i]);
  };
  geometry_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    JointSpec& j = spec_.joints[i];
    if (j.name.empty()) j.name = "joint" + std::to_string(i + 1);
    requireFinite(spec_, i, "a", j.a);
    requireFinite(spec_, i, "alpha", j.alpha);
    requireFinite(spec_, i, "d", j.d);
    requireFinite(spec_, i, "offset", j.offset);
    requireFinite(spec_, i, "limits.lower", j.limits.lower);
    requireFinite(spec_, i, "limits.upper", j.limits.upper);
    for (const double l : {j.limits.lower, j.limits.upper})
      if (std::abs(l) > kMaxJointLimit)
        fail(spec_, i, "limits",
             "must be within ±" + std::to_string(kMaxJointLimit) + " rad (or m), got " +
                 std::to_string(l));
    for (const double g : {j.a, j.d, j.geometry.radius})
      if (std::abs(g) > kMaxRobotDimension)
        fail(spec_, i, "a, d, geometry.radius",
             "must be within ±" + std::to_string(kMaxRobotDimension) + " m, got " +
                 std::to_string(g));
    if (j.limits.lower > j.limits.upper) {
      std::ostringstream os;
      os << "inverted: lower " << j.limits.lower << " > upper " << j.limits.upper;
      fail(spec_, i, "limits", os.str());
    }
    requirePositive(spec_, i, "limits.velocity", j.limits.velocity);
    requirePositive(spec_, i, "limits.acceleration", j.limits.acceleration);
    if (j.limits.effort) requirePositive(spec_, i, "limits.effort", *j.limits.effort);
    requireNonNegative(spec_, i, "mass", j.mass);
    requireNonNegative(spec_, i, "viscous_friction", j.viscous_friction);
    requireNonNegative(spec_, i, "coulomb_friction", j.coulomb_friction);
    requireNonNegative(spec_, i, "armature", j.armature);
    requireNonNegative(spec_, i, "geometry.radius", j.geometry.radius);
    if (j.geometry.kind == LinkGeometry::Kind::Box) {
      if (!j.geometry.box_size.allFinite() || (j.geometry.box_size.array() <= 0.0).any())
        fail(spec_, i, "geometry.box_size", "must be finite and > 0 in every axis");
      if (!j.geometry.box_pose.matrix().allFinite())
        fail(spec_, i, "geometry.box_pose", "must be finite");
    }
    if (j.geometry.kind == LinkGeometry::Kind::Shapes) {
      for (size_t k = 0; k < j.geometry.shapes.size(); ++k) try {
          if (j.geometry.shapes[k].kind == Shape::Kind::Occupancy)
            throw Error("shape " + std::to_string(k + 1) + ": occupancy is an obstacle kind");
          validateShape(j.geometry.shapes[k], "shape " + std::to_string(k + 1));
        } catch (const Error& e) {
          fail(spec_, i, "geometry.shapes", e.what());
        }
    }
    // Geometry in frame i.
    const Eigen::Isometry3d& X = link_frame_[i];
    LinkGeometry& g = geometry_[i];
    g = j.geometry;
    if (g.kind == LinkGeometry::Kind::Box) {  // one form for the checks: shapes
      Shape box;
      box.kind = Shape::Kind::Box;
      box.size = g.box_size;
      box.pose = g.box_pose;
      g.kind = LinkGeometry::Kind::Shapes;
      g.shapes = {box};
    }
    for (Shape& sh : g.shapes) sh.pose = X * sh.pose;
    if (j.inertia && !j.com) fail(spec_, i, "inertia", "an explicit inertia needs an explicit com");

    RigidBodyInertia& b = bodies_[i];
    b.mass = j.mass;
    const Eigen::Vector3d prev = previousOrigin(i);
    if (j.com) {
      if (!j.com->allFinite()) fail(spec_, i, "com", "must be finite");
      b.inertia = j.inertia ? *j.inertia : Eigen::Matrix3d::Zero();
      requireInertia(spec_, i, "inertia", b.inertia);
      b.com = X * *j.com;
      b.inertia = X.linear() * b.inertia * X.linear().transpose();
    } else {
      b.com = 0.5 * prev;
      const double length = prev.norm();
      const Eigen::Vector3d axis =
          length > 0.0 ? Eigen::Vector3d(prev / length) : Eigen::Vector3d::UnitZ();
      b.inertia = solidCylinderInertia(j.mass, j.geometry.radius, length, axis);
    }
  }
  // Tool and payload shapes join the last link's geometry, in frame n.
  if (!spec_.tool_shapes.empty() || !spec_.payload.shapes.empty()) {
    LinkGeometry& g = geometry_.back();
    const JointSpec& last = spec_.joints.back();
    if (g.kind == LinkGeometry::Kind::Capsule) {
      if (last.type != JointType::Revolute)
        fail(spec_, n - 1, "tool and payload shapes",
             "need a revolute last joint when the last link is a capsule (a prismatic joint "
             "stretches it); give the last link shapes instead");
      // The capsule from frame n-1's origin to frame n's, fixed in frame n for a revolute joint.
      const Eigen::Vector3d prev = previousOrigin(n - 1);
      g.kind = LinkGeometry::Kind::Shapes;
      g.shapes.clear();
      if (g.radius > 0.0) {
        Shape link;
        const double length = prev.norm();
        link.kind = length > 0.0 ? Shape::Kind::Capsule : Shape::Kind::Sphere;
        link.radius = g.radius;
        link.length = length;
        link.pose.translation() = 0.5 * prev;
        if (length > 0.0)
          link.pose.linear() =
              Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), prev / length)
                  .toRotationMatrix();
        g.shapes.push_back(link);
      }
    }
    const Eigen::Isometry3d at_tool = link_frame_.back() * spec_.tool;
    auto add = [&](const std::vector<Shape>& shapes, const char* what) {
      for (size_t k = 0; k < shapes.size(); ++k) {
        try {
          if (shapes[k].kind == Shape::Kind::Occupancy)
            throw Error(std::string(what) + " " + std::to_string(k + 1) +
                        ": occupancy is an obstacle kind");
          validateShape(shapes[k], std::string(what) + " " + std::to_string(k + 1));
        } catch (const Error& e) {
          fail(spec_, n - 1, what, e.what());
        }
        Shape sh = shapes[k];
        sh.pose = at_tool * sh.pose;
        g.shapes.push_back(std::move(sh));
      }
    };
    add(spec_.tool_shapes, "tool_shapes");
    add(spec_.payload.shapes, "payload.shapes");
  }
  for (size_t k = 0; k < spec_.base_shapes.size(); ++k) {
    Shape sh = spec_.base_shapes[k];
    const std::string what = "base_shapes " + std::to_string(k + 1);
    if (sh.kind == Shape::Kind::Occupancy) throw Error(what + ": occupancy is an obstacle kind");
    validateShape(sh, what);
    sh.pose = spec_.base * sh.pose;
    base_shapes_.push_back(std::move(sh));
  }
  const Payload& p = spec_.payload;
  requireNonNegative(spec_, n - 1, "payload.mass", p.mass);
  if (!p.com.allFinite()) fail(spec_, n - 1, "payload.com", "must be finite");
  requireInertia(spec_, n - 1, "payload.inertia", p.inertia);
  if (p.mass > 0.0)
    mergeInto(bodies_.back(), RigidBodyInertia{p.mass, p.com, p.inertia},
              link_frame_.back() * spec_.tool);
}

Eigen::VectorXd RobotModel::lowerLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joint(i).limits.lower;
  return v;
}

Eigen::VectorXd RobotModel::upperLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joint(i).limits.upper;
  return v;
}

bool RobotModel::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  checkSize(*this, q.size(), "withinLimits: q");
  for (int i = 0; i < dof(); ++i)
    if (!(q[i] >= joint(i).limits.lower && q[i] <= joint(i).limits.upper)) return false;
  return true;
}

std::string RobotModel::summary() const {
  std::ostringstream os;
  double total = 0.0;
  for (const auto& b : bodies_) total += b.mass;
  os << "robot '" << spec_.name << "': " << dof() << " DoF, total mass " << total
     << " kg, gravity [" << spec_.gravity.transpose() << "] m/s^2\n";
  if (placements_) {
    os << "  j  type  origin xyz[m]                  axis                     mass[kg]  limits\n";
    for (int i = 0; i < dof(); ++i) {
      const JointSpec& j = joint(i);
      const Eigen::Vector3d o = j.placement->origin.translation();
      const Eigen::Vector3d u = j.placement->axis.normalized();
      char line[256];
      std::snprintf(line, sizeof line,
                    "  %-2d %-5s [%8.4f %8.4f %8.4f] [%7.4f %7.4f %7.4f] %-9.4f [%.4f, %.4f]\n",
                    i + 1, j.type == JointType::Revolute ? "R" : "P", o.x(), o.y(), o.z(), u.x(),
                    u.y(), u.z(), bodies_[static_cast<size_t>(i)].mass, j.limits.lower,
                    j.limits.upper);
      os << line;
    }
  }
  if (!placements_) os << "  j  type  a[m]      alpha[rad] d[m]      offset    mass[kg]  limits\n";
  for (int i = 0; i < dof() && !placements_; ++i) {
    const JointSpec& j = joint(i);
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %-2d %-5s %-9.4f %-10.4f %-9.4f %-9.4f %-9.4f [%.4f, %.4f]\n", i + 1,
                  j.type == JointType::Revolute ? "R" : "P", j.a, j.alpha, j.d, j.offset,
                  bodies_[static_cast<size_t>(i)].mass, j.limits.lower, j.limits.upper);
    os << line;
  }
  if (spec_.payload.mass > 0.0)
    os << "  payload " << spec_.payload.mass << " kg (merged into link " << dof() << ")\n";
  return os.str();
}

}  // namespace armplan
