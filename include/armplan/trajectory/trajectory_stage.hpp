#pragma once
/// \file
/// The trajectory stage after the search: it turns a route (the planned node sequence) into one
/// smooth joint trajectory that passes the waypoints without stopping and minimises the motors'
/// electrical energy (+ w_T·duration), under joint position, velocity and acceleration limits
/// and motor current, voltage and torque limits. It shortcuts the route where the straight
/// motion is collision-free, optimises the via velocities and segment durations of a C²
/// piecewise quintic (NLopt's SLSQP on small problems, a Newton method on an augmented
/// Lagrangian on larger ones; analytic gradients), checks the result along its own path with the
/// roadmap's conservative padding and on a dense grid of the limits, and simulates it closed
/// loop with RK4. The rest-to-rest chain of the route's edges is the baseline and the fallback:
/// the result is never worse than it.
/// Thread safety: smoothRoute is reentrant (the simulator and checker are only read).

#include <Eigen/Core>
#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/config.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/smooth_trajectory.hpp"

namespace armplan {

/// Settings of the trajectory stage. Plain data with defaults.
struct ARMPLAN_API TrajectoryOptions {
  double time_weight = 0.0;  ///< w_T [J/s]: the stage minimises E + w_T·T
  /// Largest |Δq_j| between two collision-check points of the trajectory [rad|m]: the
  /// roadmap's resolution, so the roadmap checker's motion padding covers what lies between.
  double resolution = 0.02;
  /// The optimiser keeps every limit within (1 − margin) of it; the dense check of the result
  /// allows the full limit.
  double limit_margin = 0.03;
  /// No stop inside: between the first and last 10 % of the motion the joint speed ‖q̇‖ stays
  /// above this fraction of its peak (0 allows stops).
  double min_speed_fraction = 0.06;
  bool shortcut = true;        ///< drop waypoints where the straight motion is collision-free
  int max_evaluations = 3000;  ///< the optimiser's objective evaluations per attempt
  int check_samples = 100;     ///< limit-check samples per segment (dense grid)
};

/// What the stage returned.
enum class TrajectoryStatus {
  Smooth,      ///< the optimised trajectory: checked, simulated and better than rest-to-rest
  RestToRest,  ///< the route's rest-to-rest chain (see TrajectoryResult::reason)
  /// From a moving state: the route could not be joined smoothly, so the arm brakes to rest
  /// along its current path (checked like any motion); plan again from where it stops.
  Braking,
  /// From a moving state: even braking along the current path collides in the known world or
  /// breaks a limit; `trajectory` is the least bad stop (the rest of the current motion).
  Unsafe,
  /// From a moving state: no new motion joins smoothly, but the rest of the current motion
  /// still passes every check in the known world and ends at the goal; `trajectory` is that
  /// rest (the current motion from t on, unchanged), which the arm keeps following.
  Continuing,
};
[[nodiscard]] ARMPLAN_API const char* toString(TrajectoryStatus status);

/// The trajectory to execute and what it costs, beside the rest-to-rest baseline.
struct [[nodiscard]] ARMPLAN_API TrajectoryResult {
  SmoothTrajectory trajectory;  ///< the motion to track (one reference, rest to rest)
  TrajectoryStatus status = TrajectoryStatus::RestToRest;
  std::string reason;            ///< why the rest-to-rest chain was kept; empty when smooth
  double energy = 0.0;           ///< RK4 closed-loop energy of `trajectory` [J]
  Eigen::VectorXd joint_energy;  ///< the same per joint [J]
  /// RK4 energy of the rest-to-rest chain [J]; NaN from a moving start, which has none.
  double rest_to_rest_energy = 0.0;
  double duration = 0.0;               ///< of `trajectory` [s]
  double rest_to_rest_duration = 0.0;  ///< [s]; NaN from a moving start
  double peak_velocity = 0.0;          ///< max over joints and the dense grid of |q̇_j| / v_max_j
  double peak_current = 0.0;           ///< max |i| over joints in the RK4 run [A]
  double max_tracking_error = 0.0;     ///< max |q_ref − q| in the RK4 run [rad|m]
  int waypoints = 0;                   ///< waypoints the trajectory passes (after shortcuts)
  int evaluations = 0;                 ///< optimiser objective evaluations, all attempts
  /// The objective of the returned trajectory: energy + w_T·duration [J].
  [[nodiscard]] double objective(double time_weight) const {
    return energy + time_weight * duration;
  }
};

/// Smooths `route` (dof × m, m >= 2: the planned nodes' configurations, all valid with
/// `checker`, consecutive ones joined by collision-free edges) into the trajectory to execute.
/// `checker` is the motion checker (makeMotionChecker of the roadmap's checker: its padding
/// includes the motion padding of options.resolution, and the forbidden hazard zones are
/// obstacles). Throws armplan::Error for a route of the wrong size or bad options.
ARMPLAN_API TrajectoryResult smoothRoute(const EdgeSimulator& sim, const CollisionChecker& checker,
                                         const Eigen::MatrixXd& route,
                                         const TrajectoryOptions& options = {});

/// Re-times from a moving state: the arm follows `current` and is at current(t) (t in
/// [0, duration)) when the world changed; `route` (its first column current's q(t)) is the new
/// plan from there. Returns the optimised trajectory from that state (q, q̇, q̈ of current(t)),
/// checked and simulated like smoothRoute's (status Smooth); if none passes, continueOrBrake's
/// result toward the route's end, with both reasons. Throws armplan::Error for a route that
/// does not start at q(t).
ARMPLAN_API TrajectoryResult smoothRouteFrom(const EdgeSimulator& sim,
                                             const CollisionChecker& checker,
                                             const SmoothTrajectory& current, double t,
                                             const Eigen::MatrixXd& route,
                                             const TrajectoryOptions& options = {});

/// The safe alternative to a new plan: from current(t), brake to rest along the current path
/// (a time scaling of it), as fast as every limit allows, checked with `checker` and the dense
/// limit grid and simulated with RK4. Status Braking, or Unsafe (see TrajectoryStatus).
ARMPLAN_API TrajectoryResult brakeToRest(const EdgeSimulator& sim, const CollisionChecker& checker,
                                         const SmoothTrajectory& current, double t,
                                         const TrajectoryOptions& options = {});

/// The safe alternative when no new motion joins from current(t): the rest of `current` from t
/// if it ends at `goal` and still passes every check of smoothRoute's results with `checker`
/// (collisions along its path, the dense limit grid, the nominal currents, the RK4 run; status
/// Continuing), else brakeToRest's result, with the reason.
ARMPLAN_API TrajectoryResult continueOrBrake(const EdgeSimulator& sim,
                                             const CollisionChecker& checker,
                                             const SmoothTrajectory& current, double t,
                                             const Eigen::Ref<const Eigen::VectorXd>& goal,
                                             const TrajectoryOptions& options = {});

/// True if every configuration of `trajectory` is valid by `checker`, checked at points where no
/// joint moves more than `resolution` between two of them (from a bound on each piece's
/// velocity), so with the roadmap checker's padding the whole motion is collision-free as a
/// roadmap edge is. `first_hit`, if given, receives the time of the first invalid point [s].
[[nodiscard]] ARMPLAN_API bool trajectoryIsValid(const CollisionChecker& checker,
                                                 const SmoothTrajectory& trajectory,
                                                 double resolution, double* first_hit = nullptr);

}  // namespace armplan
