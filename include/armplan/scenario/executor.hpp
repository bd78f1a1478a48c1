#pragma once
/// \file
/// Runs a scenario: builds (or loads) the roadmap, plans, follows the path edge by edge, fires
/// events (world changes found through the edges' swept boxes, re-checked, costs changed) and
/// replans from the node the arm is at. Also evaluates the length-optimal path for comparison.
/// Thread safety: prepare() and execute() are reentrant; a Setup may be shared by concurrent
/// execute() calls, which only read it.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armplan/collision/checker.hpp"
#include "armplan/config.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/search/planner.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"

namespace armplan {

/// Worst-case work a scenario may imply, checked before anything is allocated (docs/scenario.md,
/// "Limits"). Estimates assume every connection spans the joints' whole ranges.
struct ARMPLAN_API WorkBudget {
  double connections = 1e7;   ///< undirected connections: nodes · k (all pairs with a radius)
  double check_points = 2e9;  ///< motion-check points: connections · (largest range / resolution)
  double steps_per_edge = 2e6;  ///< RK4 steps of the longest possible edge (and trace rows)
  double steps = 1e10;          ///< RK4 steps over all directed edges
  /// Rows of the executed trajectory (trajectory.csv and the plots): one per RK4 step, or per
  /// kUntimedSampleStep without energies.
  double trajectory_rows = 2e6;
};

/// Sample step of the executed trajectory of a run without energies (no RK4 steps) [s].
inline constexpr double kUntimedSampleStep = 0.01;

/// Command-line style overrides of a scenario.
struct ARMPLAN_API ExecutionOptions {
  std::optional<PlannerKind> planner;
  std::optional<std::uint64_t> seed;
  std::optional<int> threads;
  std::optional<std::string> roadmap_file;  ///< overrides roadmap.file
  bool force = false;                       ///< rebuild and overwrite a stale roadmap file
  double budget_scale = 1.0;                ///< multiplies every WorkBudget limit, > 0
  BuildProgress progress;                   ///< progress of long phases (none if empty)
};

/// Everything built once per scenario (shared by the planners of `compare`).
struct ARMPLAN_API Setup {
  std::unique_ptr<RobotModel> model;
  std::unique_ptr<EdgeSimulator> sim;         ///< null when simulation.energy is false
  std::unique_ptr<CollisionChecker> checker;  ///< initial world, no roadmap padding
  PrmParams prm;                              ///< with the overrides applied
  Roadmap roadmap;                            ///< initial world
  NodeId start = 0, goal = 1;
  double kappa = 0.0;                  ///< energy-bound factor of the heuristic
  double preprocessing_seconds = 0.0;  ///< roadmap build or load, energies included
  std::string roadmap_source;          ///< "built", "built and saved to F", "loaded from F"
  double budget_scale = 1.0;           ///< ExecutionOptions::budget_scale (output sizes)
};

/// Checks everything that can be checked without building the roadmap: models, dt, the work
/// budget, start and goal validity (goal tip by IK), a stale roadmap file. Throws armplan::Error
/// with `file:line:col: field:`. Returns the resolved start and goal configurations.
ARMPLAN_API std::pair<Eigen::VectorXd, Eigen::VectorXd> validateSetup(
    const Scenario& scenario, const ExecutionOptions& options = {});

/// Builds models, checker, simulator and the roadmap (or loads a fresh roadmap file).
[[nodiscard]] ARMPLAN_API std::unique_ptr<Setup> prepare(const Scenario& scenario,
                                                         const ExecutionOptions& options = {});

/// One replanning after events.
struct ARMPLAN_API ReplanRecord {
  std::vector<std::string> events;  ///< names of the events that fired together
  std::string trigger;              ///< human-readable trigger, e.g. "path index 3"
  /// The node the arm was at (smooth mode: the last roadmap node it passed; it replanned while
  /// moving on from there).
  NodeId at = kNoNode;
  int edges_traversed = 0;
  double motion_time = 0.0;     ///< arm time when it fired [s]
  int affected_edges = 0;       ///< edges whose cost changed
  double update_seconds = 0.0;  ///< world update + re-checks + energies [s]
  SearchStats stats;            ///< the replan's search
  PlanStatus status = PlanStatus::NoPath;
  /// New path from `at` (smooth mode: from the arm's moving state, attached as a node that
  /// later attachments renumber; for a continuing motion, the route the arm keeps, from `at`).
  std::vector<NodeId> path;
  /// The path's cost (a continuing route's: its roadmap edges' in the changed world).
  double cost = 0.0;
  /// Smooth mode: how the motion went on: Smooth (the new motion joined without stopping),
  /// Braking or Unsafe (see TrajectoryStatus), and why.
  TrajectoryStatus motion = TrajectoryStatus::Smooth;
  std::string reason;
};

/// One edge the arm executed.
struct ARMPLAN_API ExecutedEdge {
  /// The roadmap edge; -1 in smooth mode for the motion that joined a new route while moving
  /// (from the last node passed to the first node of the new route that the arm passed).
  EdgeId edge = -1;
  NodeId from = kNoNode, to = kNoNode;
  /// When the arm left `from` [s] (smooth mode: when it passed closest to it).
  double start_time = 0.0;
  int world_version = 0;  ///< index into RunResult::worlds of the world it moved in
  double energy = 0.0;    ///< electrical energy from `from` to `to` as executed [J]
};

/// Smooth mode: one motion the arm followed, from the start, a replan while moving or a stop,
/// until the next replan took over or the goal.
struct ARMPLAN_API ExecutedLeg {
  size_t first = 0, last = 0;  ///< the edges it passed in RunResult::executed, [first, last)
  double start_time = 0.0;     ///< [s]
  int world_version = 0;       ///< index into RunResult::worlds of the world it moved in
  /// The motion planned at its start (followed for `followed` seconds): smooth, the route's
  /// rest-to-rest chain (status RestToRest, see motion.reason), or a braking.
  TrajectoryResult motion;
  double followed = 0.0;               ///< [s]; motion.duration if it reached its end
  double energy = 0.0;                 ///< RK4 energy of the part followed [J]
  double rest_to_rest_energy = 0.0;    ///< the sum of the energies of its roadmap edges [J]
  double rest_to_rest_duration = 0.0;  ///< [s]
};

/// Result of one execution.
struct ARMPLAN_API RunResult {
  PlannerKind planner = PlannerKind::MPDStarLite;
  PlanStatus status = PlanStatus::NoPath;  ///< Found / StartIsGoal when the goal was reached
  std::vector<NodeId> initial_path;
  double initial_cost = 0.0;
  SearchStats initial_stats;
  std::vector<NodeId> executed_path;
  std::vector<ExecutedEdge> executed;
  std::vector<ReplanRecord> replans;
  std::vector<World> worlds;        ///< world versions (0 = initial, +1 per event)
  std::vector<double> world_times;  ///< when each world version came in force (motion time) [s]
  std::vector<std::string> fired;   ///< event names in firing order
  /// Energizing the motors at the start (EdgeSimulator::energizeEnergy) [J]; included once in
  /// every path energy below.
  double energize_energy = 0.0;
  Eigen::VectorXd joint_energy;                      ///< executed motion, per joint [J]
  double energy = 0.0;                               ///< executed motion [J]
  double length = 0.0;                               ///< executed joint-space length [rad]
  double duration = 0.0;                             ///< executed motion time [s]
  double cost = 0.0;                                 ///< sum of edge costs when executed
  TrajectoryMode mode = TrajectoryMode::RestToRest;  ///< how the motion was made
  std::vector<ExecutedLeg> legs;  ///< smooth mode: the legs (empty without energies)
  /// The scenario's rest-to-rest run (the arm stopping at every node, events at nodes): its
  /// energy (energizing and its edges) and duration, the baseline of the smooth motion; equal
  /// to `energy` and `duration` in rest-to-rest mode.
  double rest_to_rest_energy = 0.0;
  double rest_to_rest_duration = 0.0;
  // Energy-optimal vs shortest, on the initial roadmap and world.
  double initial_energy = 0.0;  ///< energy of the initial path [J]
  std::vector<NodeId> shortest_path;
  double shortest_energy = 0.0;           ///< [J] (NaN without energies)
  double shortest_length = 0.0;           ///< [rad]
  Roadmap roadmap;                        ///< after all events
  int lazily_simulated = 0;               ///< edges simulated on demand (EnergyEvaluation::Lazy)
  double lazy_worst_difference = 0.0;     ///< largest relative RK4 − nominal gap among them
  double lazy_suboptimality_bound = 0.0;  ///< MotionPlanner::lazySuboptimalityBound()
  [[nodiscard]] bool reachedGoal() const { return status != PlanStatus::NoPath; }
};

/// Executes the scenario with `planner` on the prepared roadmap.
[[nodiscard]] ARMPLAN_API RunResult execute(const Scenario& scenario, const Setup& setup,
                                            PlannerKind planner);

/// A motion planner over the prepared roadmap (copied), the scenario's world and settings.
[[nodiscard]] ARMPLAN_API std::unique_ptr<MotionPlanner> makeMotionPlanner(const Scenario& scenario,
                                                                           const Setup& setup,
                                                                           PlannerKind planner);
/// prepare() then makeMotionPlanner() with the scenario's planner (or the override).
[[nodiscard]] ARMPLAN_API std::unique_ptr<MotionPlanner> makeMotionPlanner(
    const Scenario& scenario, const ExecutionOptions& options = {});

/// Applies an event's effect to the planner's world (through its world-update calls).
ARMPLAN_API WorldUpdate applyEvent(MotionPlanner& planner, const EventEffect& effect);

/// Applies an event's effect to a world (throws armplan::Error if its target is missing).
ARMPLAN_API void applyEffect(World& world, const EventEffect& effect);

/// The shape an event is about after it happens (for sensing distance): the added obstacle or
/// zone, the moved/resized obstacle, or the obstacle being removed.
[[nodiscard]] ARMPLAN_API Shape eventShape(const World& before, const EventEffect& effect);

}  // namespace armplan
