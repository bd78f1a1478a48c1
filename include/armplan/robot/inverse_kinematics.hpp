#pragma once
/// \file
/// Collision-free position inverse kinematics of the tool-frame origin (damped least squares
/// with seeded random restarts).
/// Thread safety: reentrant; it reads the checker (thread-safe) and owns its scratch.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "armplan/collision/checker.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// Options of inverseKinematics.
struct ARMPLAN_API IkOptions {
  int seeds = 32;           ///< random restarts besides the given seeds
  int iterations = 300;     ///< damped least-squares iterations per seed
  double tolerance = 1e-4;  ///< tip position error [m]
  double damping = 0.05;    ///< λ of (JJᵀ + λ²I)⁻¹ [m]
  std::uint64_t seed = 1;
};

/// Joint configuration whose tool-frame origin is at `target` (world [m]), within limits and
/// collision-free in `checker`'s world, closest (joint space) to `reference` among the
/// solutions found from `reference`, then seeded random restarts. nullopt if none is found.
[[nodiscard]] ARMPLAN_API std::optional<Eigen::VectorXd> inverseKinematics(
    const CollisionChecker& checker, const Eigen::Vector3d& target,
    const Eigen::Ref<const Eigen::VectorXd>& reference, const IkOptions& options = {});

}  // namespace armplan
