#pragma once
/// \file
/// Serial-chain robot description (standard DH rows or general joint placements, the URDF
/// convention) and the validated, immutable RobotModel.
/// Thread safety: a RobotModel is immutable after construction and safe to share; RobotSpec and
/// the other structs are plain values.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armplan/collision/shape.hpp"
#include "armplan/config.hpp"

namespace armplan {

enum class JointType { Revolute, Prismatic };

/// Position, velocity, acceleration and effort limits of one joint.
/// Largest |joint limit| [rad|m]: motion checks and references are sized from the ranges.
inline constexpr double kMaxJointLimit = 1000.0;
/// Largest |a|, |d| and link radius [m] (the collision world's extent, collision/world.hpp).
inline constexpr double kMaxRobotDimension = 1e4;

struct ARMPLAN_API JointLimits {
  double lower = -3.141592653589793;  ///< [rad] or [m]
  double upper = 3.141592653589793;   ///< [rad] or [m]
  double velocity = 1.0;              ///< [rad/s] or [m/s], > 0
  double acceleration = 2.0;          ///< [rad/s²] or [m/s²], > 0
  std::optional<double> effort;       ///< [N·m] or [N], > 0 when given
};

/// Collision geometry of a link, rigid in the link frame.
struct ARMPLAN_API LinkGeometry {
  enum class Kind { Capsule, Box, Shapes };
  Kind kind = Kind::Capsule;
  /// Capsule radius [m]: the capsule runs from the origin of frame i-1 to the origin of frame i
  /// (with joint placements: from this joint's origin to the next joint's, or to the tool
  /// origin for the last link).
  double radius = 0.05;
  /// Box full extents [m] along x, y, z of the box frame (Box only). A RobotModel keeps a box
  /// link as Shapes with that one box (linkGeometry).
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
  /// Box centre and orientation in the link frame (Box only).
  Eigen::Isometry3d box_pose = Eigen::Isometry3d::Identity();
  /// Shapes only: boxes, spheres, cylinders, capsules, prisms or meshes, each posed in the link
  /// frame (Shape::pose = link ← shape), as a URDF link's collision elements; none: the link is
  /// not checked.
  std::vector<Shape> shapes;
};

/// A joint placed by a fixed transform and an axis (the URDF convention) instead of a DH row:
/// the link's frame is `origin · motion(q)` in the previous link's frame (in the base frame for
/// the first joint), where the motion rotates about, or translates along, `axis`.
struct ARMPLAN_API JointPlacement {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< previous link ← joint, at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< in the joint frame, non-zero
};

/// One joint and the link it moves.
///
/// Standard DH (thesis eq. 2-1): A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α). Revolute: θ = q + offset,
/// d fixed. Prismatic: d = q + d (the row's d is the offset), θ = offset fixed. Link i is rigid
/// in DH frame i.
///
/// With `placement` (on every joint of a robot or on none) the DH fields stay 0 and the link
/// frame is the placement's (see JointPlacement); com, inertia and geometry are in that frame.
struct ARMPLAN_API JointSpec {
  std::string name;  ///< defaults to "joint<i>" (1-based)
  JointType type = JointType::Revolute;
  double a = 0.0;       ///< [m]
  double alpha = 0.0;   ///< [rad]
  double d = 0.0;       ///< [m] (offset of q for prismatic joints)
  double offset = 0.0;  ///< θ offset [rad] (the fixed θ for prismatic joints)
  JointLimits limits;
  double mass = 1.0;  ///< link mass [kg], >= 0
  /// COM in the link frame [m]. Without it (and without `inertia`) the link is a uniform solid
  /// cylinder from the origin of frame i-1 to the origin of frame i with radius `geometry.radius`
  /// (for a prismatic joint: its geometry at q = 0).
  std::optional<Eigen::Vector3d> com;
  /// Inertia tensor about the COM, link-frame axes [kg·m²]; requires `com`.
  std::optional<Eigen::Matrix3d> inertia;
  LinkGeometry geometry;
  double viscous_friction = 0.0;            ///< F_v [N·m·s/rad], >= 0 (joint side)
  double coulomb_friction = 0.0;            ///< F_s [N·m], >= 0, applied as F_s·tanh(q̇/ε)
  double armature = 0.0;                    ///< reflected rotor inertia N²·J_m [kg·m²], >= 0
  std::optional<JointPlacement> placement;  ///< general placement instead of the DH row
};

/// Load carried at the tool frame.
struct ARMPLAN_API Payload {
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< in the tool frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, tool axes [kg·m²]
  /// Collision shapes of the load, posed in the tool frame (Shape::pose = tool ← shape). They
  /// move with the last link and are checked as part of it (see RobotSpec::tool_shapes).
  std::vector<Shape> shapes;
};

/// Everything needed to build a RobotModel. Plain data; validated by RobotModel's constructor.
/// The base's index in link pairs (RobotSpec::allowed_collisions, self-collision contacts).
inline constexpr int kBaseLink = -1;

struct ARMPLAN_API RobotSpec {
  std::string name = "robot";
  std::vector<JointSpec> joints;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< world ← frame 0
  /// Collision shapes of the base (a pedestal, the base link's housing), posed in the base
  /// frame (Shape::pose = base ← shape, `base` placing that frame in the world; a URDF's base
  /// link frame). They do not move: an obstacle that overlaps them is refused, and with
  /// self-collision checks every link but the first (which turns in the base) is checked
  /// against them, unpadded like an obstacle.
  std::vector<Shape> base_shapes;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  ///< frame n ← tool
  /// Collision shapes of the tool (a gripper, a spindle), posed in the tool frame
  /// (Shape::pose = tool ← shape). With these or payload shapes the last link's geometry
  /// becomes Shapes: its own capsule (or box, or shapes) plus the tool's and the payload's, all
  /// checked against obstacles and, with self-collision, against the other links, with the
  /// same padding as any link. A capsule last link then needs a revolute last joint.
  std::vector<Shape> tool_shapes;
  Payload payload;
  Eigen::Vector3d gravity{0.0, -9.81, 0.0};  ///< world frame [m/s²]
  /// ε of the Coulomb smoothing tanh(q̇/ε) [rad/s], > 0. Its slope at rest, F_s/ε, is the
  /// stiffest term RK4 integrates for a robot with Coulomb friction (EdgeSimulator refuses a
  /// step it makes unstable); 0.02 rad/s keeps millisecond steps stable for the PUMA 560.
  double coulomb_epsilon = 0.02;
  /// Link pairs (0-based link indices; kBaseLink = −1 for the base shapes) that self-collision
  /// checks never test against each other, beyond adjacent links (never tested; the first link
  /// is adjacent to the base): links that always touch, as at a spherical wrist. The presets
  /// carry theirs (allowedCollisionPairs generates such a list).
  std::vector<std::pair<int, int>> allowed_collisions;
};

/// Inertial parameters of one rigid body, in its own link frame.
struct ARMPLAN_API RigidBodyInertia {
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM [kg·m²]
};

/// Merges body b, whose frame is `pose` in a's frame, into body a: total mass, combined centre
/// of mass, and the inertia about it (parallel-axis theorem).
ARMPLAN_API void mergeInto(RigidBodyInertia& a, const RigidBodyInertia& b,
                           const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

/// Validated, immutable serial-chain model. Algorithms take `const RobotModel&` plus a
/// Workspace (see workspace.hpp); the model itself never changes after construction.
///
/// The model's frames: frame 0 is fixed to the base, frame i to link i, and joint i+1 moves
/// about (or along) the z axis of frame i through its origin. For DH rows these are the DH
/// frames. For joint placements, frame i (i < n) is a frame of joint i+1 whose z is its axis,
/// frame 0 one of joint 1 in the base, and frame n one of the tool (tool() places the tool in
/// it); linkFrame(i) relates them to the placements' link frames. Each joint is then a
/// rotation or translation along z followed by the fixed transform jointTransform(i).
class ARMPLAN_API RobotModel {
 public:
  /// Validates `spec` and precomputes per-link constants. Throws armplan::Error naming the joint
  /// and field on negative mass, non-positive-definite inertia, non-finite values or inverted
  /// limits.
  explicit RobotModel(RobotSpec spec);

  [[nodiscard]] int dof() const { return static_cast<int>(spec_.joints.size()); }
  [[nodiscard]] const RobotSpec& spec() const { return spec_; }
  /// True if self-collision checks skip links i and j (kBaseLink: the base): adjacent, or an
  /// allowed pair.
  [[nodiscard]] bool collisionAllowed(int i, int j) const {
    return std::abs(i - j) < 2 || allowed_[static_cast<size_t>(i + 1) * (spec_.joints.size() + 1) +
                                           static_cast<size_t>(j + 1)] != 0;
  }
  [[nodiscard]] const JointSpec& joint(int i) const { return spec_.joints[static_cast<size_t>(i)]; }
  /// Inertial parameters of link i in frame i (payload merged into the last link).
  [[nodiscard]] const RigidBodyInertia& body(int i) const {
    return bodies_[static_cast<size_t>(i)];
  }
  [[nodiscard]] double cosAlpha(int i) const { return cos_alpha_[static_cast<size_t>(i)]; }
  [[nodiscard]] double sinAlpha(int i) const { return sin_alpha_[static_cast<size_t>(i)]; }
  /// True if the joints are given as placements rather than DH rows.
  [[nodiscard]] bool hasPlacements() const { return placements_; }
  /// World ← frame 0.
  [[nodiscard]] const Eigen::Isometry3d& base() const { return base_; }
  /// Frame n ← tool (with joint placements a rotation about z: frame n is on the tool).
  [[nodiscard]] const Eigen::Isometry3d& tool() const { return tool_; }
  /// Fixed part of joint i: frame i = frame i-1 · motion_z(q_i) · jointTransform(i), whose
  /// rotation is Rz(thetaOffset(i))·Rx(α_i). For a DH row Rz(offset)·Tz(d)·Tx(a)·Rx(α).
  [[nodiscard]] const Eigen::Isometry3d& jointTransform(int i) const {
    return post_[static_cast<size_t>(i)];
  }
  /// θ offset of joint i [rad] (a DH row's offset).
  [[nodiscard]] double thetaOffset(int i) const { return theta_offset_[static_cast<size_t>(i)]; }
  /// Translation of jointTransform(i) in the frame turned by q_i + thetaOffset(i) [m]: a DH
  /// row's (a, 0, d).
  [[nodiscard]] const Eigen::Vector3d& shift(int i) const { return shift_[static_cast<size_t>(i)]; }
  /// Pose of link i's own frame (the DH frame, or the placement's link frame) in frame i.
  [[nodiscard]] const Eigen::Isometry3d& linkFrame(int i) const {
    return link_frame_[static_cast<size_t>(i)];
  }
  /// RobotSpec::base_shapes posed in the world.
  [[nodiscard]] const std::vector<Shape>& baseShapes() const { return base_shapes_; }
  /// Collision geometry of link i in frame i.
  [[nodiscard]] const LinkGeometry& linkGeometry(int i) const {
    return geometry_[static_cast<size_t>(i)];
  }
  [[nodiscard]] const Eigen::Vector3d& gravity() const { return spec_.gravity; }
  [[nodiscard]] Eigen::VectorXd lowerLimits() const;
  [[nodiscard]] Eigen::VectorXd upperLimits() const;
  /// True if every q_i is within [lower_i, upper_i].
  [[nodiscard]] bool withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Human-readable multi-line summary (joints, DH rows, masses, limits).
  [[nodiscard]] std::string summary() const;

 private:
  RobotSpec spec_;
  std::vector<RigidBodyInertia> bodies_;
  std::vector<double> cos_alpha_, sin_alpha_;
  bool placements_ = false;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> post_, link_frame_;
  std::vector<double> theta_offset_;
  std::vector<Eigen::Vector3d> shift_;
  std::vector<LinkGeometry> geometry_;
  std::vector<Shape> base_shapes_;
  std::vector<std::uint8_t> allowed_;  ///< (n+1)²: allowed_collisions (base first), both orders
};

/// Inertia of a uniform solid cylinder of mass m, radius r and length L about its centre, with
/// its axis along the unit vector `axis` [kg·m²].
[[nodiscard]] ARMPLAN_API Eigen::Matrix3d solidCylinderInertia(double mass, double radius,
                                                               double length,
                                                               const Eigen::Vector3d& axis);

/// Throws armplan::Error if `q` does not have model.dof() entries.
ARMPLAN_API void checkSize(const RobotModel& model, Eigen::Index size, const char* what);

}  // namespace armplan
