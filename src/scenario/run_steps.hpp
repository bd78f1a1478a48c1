#pragma once
// Internal: the steps both run loops share (executor.cpp: the rest-to-rest loop that follows
// the path edge by edge; smooth_run.cpp: the loop that follows smooth trajectories and replans
// while moving): the initial plan and its comparisons, firing events, sensing distances and
// reading a traced motion up to a time.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan::detail {

/// "path index 3", "time 2.5 s", "within 0.2 m".
std::string triggerText(const EventTrigger& t);

/// Lower bound on the smallest distance between the arm and the single obstacle of `single`
/// along the straight segment q0 → q1 [m] (check points `resolution` apart, less half the
/// arm's motion bound between two of them).
double sensedDistance(const CollisionChecker& single, const Eigen::VectorXd& q0,
                      const Eigen::VectorXd& q1, double resolution);

/// The checker of event i's true shape alone (what sensing measures).
CollisionChecker sensingChecker(const Scenario& s, const MotionPlanner& planner, size_t i);

/// Plans from the start and fills what a run reports before it moves: the initial plan and
/// search, the energizing energy, the length-optimal path and both paths' energies.
PlanResult beginRun(const Setup& setup, MotionPlanner& planner, RunResult& out);

/// Fires events `now` (marking them in `fired`): updates the planner's world through them,
/// records the new world versions in `out` and the events in `rec`. Errors name the event.
void fireEvents(const Scenario& s, MotionPlanner& planner, const std::vector<size_t>& now,
                std::vector<char>& fired, ReplanRecord& rec, RunResult& out);

/// Records the search of a replan: its statistics, status, path and cost.
inline void takePlan(ReplanRecord& rec, const PlanResult& plan) {
  rec.stats = plan.stats;
  rec.status = plan.status;
  rec.path = plan.path;
  rec.cost = plan.cost;
}

/// The last sample of `trace` at or before t [s] (all of them for t = +inf).
size_t lastSampleAt(const EdgeTrace& trace, double t);

/// Follows smooth trajectories (smooth_run.cpp): the run in TrajectoryMode::Smooth.
RunResult followSmooth(const Scenario& s, const Setup& setup, PlannerKind kind);

}  // namespace armplan::detail
