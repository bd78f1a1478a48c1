#pragma once
/// \file
/// Robot descriptions from URDF (read with urdfdom): the serial chain between two links.

#include <string>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

/// Largest URDF file loadUrdf reads [bytes].
inline constexpr unsigned long long kMaxUrdfBytes = 64ull << 20;

/// Which chain of a URDF to model, and the values URDF does not give.
struct ARMPLAN_API UrdfOptions {
  std::string base_link;  ///< first link of the chain (fixed to the world); empty: the root
  std::string tip_link;   ///< last link (the tool frame); empty: the one leaf link
  /// Position range of continuous joints, [-range, range] [rad] (URDF gives them none).
  double continuous_range = 3.141592653589793;
  /// Acceleration limit of every joint [rad/s² or m/s²] (URDF has no acceleration limits).
  double acceleration = 2.0;
  /// An SRDF file (MoveIt's semantic description; empty: none) whose
  /// `<disable_collisions link1 link2>` pairs become RobotSpec::allowed_collisions: links by
  /// URDF name, a link fixed to a moving one counting as it; pairs with the base or with links
  /// off the chain are dropped (those are not checked against the arm's links anyway).
  std::string srdf;
};

/// Reads the URDF file at `path` into a RobotSpec with one joint placement per revolute,
/// continuous or prismatic joint from `base_link` to `tip_link`:
/// - joint origins and axes as given (any axis, any origin); limits (position, velocity,
///   effort); `<dynamics damping friction>` as viscous and Coulomb friction;
/// - inertials (mass, centre of mass, full inertia tensor in the inertial frame) per link;
///   links attached by fixed joints are merged into their parent link (inertia and geometry),
///   those before the first moving joint into the base; the tool frame is the tip link's frame;
/// - collision elements (box, cylinder, sphere, mesh with its scale) with their origins as
///   the link's shapes. Mesh file names are relative to the URDF's folder or absolute
///   (`file://` allowed); `package://` names need a ROS package path and are refused.
/// Gravity is (0, 0, -9.81) m/s² (z up, the ROS convention).
/// The base link's collision elements, and those of links fixed to it, become
/// RobotSpec::base_shapes (in the base link's frame). Throws armplan::Error naming the file, the
/// element and the reason: a malformed file, a link that does not exist or is not below the base,
/// floating or planar joints on the chain, mimic joints, moving joints that branch off the chain, a
/// mesh that does not load.
[[nodiscard]] ARMPLAN_API RobotSpec loadUrdf(const std::string& path,
                                             const UrdfOptions& options = {});

/// The same from URDF text: `source` names it in errors, mesh file names resolve against
/// `directory`.
[[nodiscard]] ARMPLAN_API RobotSpec parseUrdf(const std::string& xml, const UrdfOptions& options,
                                              const std::string& source = "<urdf>",
                                              const std::string& directory = ".");

}  // namespace armplan
