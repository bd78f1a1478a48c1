#pragma once
/// \file
/// The embedding entry point. A MotionPlanner owns the robot model, its motors and edge
/// simulator, the world, the roadmap with its costs and one planner. It turns world changes
/// into roadmap updates that are as safe as a fresh build (nodes and edges re-checked with the
/// same padded checker, endpoints included), simulates the energies of edges a change frees,
/// hands the cost changes to the planner and plans or replans, optionally within a budget.
///
/// Real-time calls: after construction and a first plan, setEdgeCosts, setStart(node) and
/// plan(path, budget) into a caller's vector whose capacity holds the path (reserve
/// numNodes()) allocate nothing and throw nothing (failures are status codes), with every
/// EnergyEvaluation; plan keeps to the budget's deadline, the RK4 simulations of lazy
/// evaluation included (they run in slices; see plan). World updates, setGoal and attaching
/// arbitrary configurations allocate (they check and simulate) and are not bounded.
///
/// Thread safety: a MotionPlanner is not thread-safe; use it from one thread at a time (it runs its
/// collision checks and simulations in parallel internally, see MotionPlannerOptions::threads).
/// Different planners are independent and may run concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/world.hpp"
#include "armplan/config.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/search/planner.hpp"
#include "armplan/sim/edge_run.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"

namespace armplan {

class RoadmapIndex;

/// Settings of a MotionPlanner. Plain data with defaults.
struct ARMPLAN_API MotionPlannerOptions {
  CheckerOptions collision;  ///< self-collision and extra link padding [m]
  /// Roadmap build; its resolution and conservative padding also govern every later check.
  PrmParams roadmap;
  CostWeights costs;
  PlannerKind planner = PlannerKind::MPDStarLite;
  bool energy_heuristic = true;  ///< the consistent energy bound (else h = 0)
  /// Nearest roadmap nodes (joint-space distance) an attached configuration connects to.
  int attach_neighbours = 10;
};

/// What one world update changed.
struct ARMPLAN_API WorldUpdate {
  int nodes_checked = 0;              ///< nodes re-checked
  int edges_checked = 0;              ///< directed edges re-checked (or re-priced for a zone)
  std::vector<NodeId> nodes_blocked;  ///< nodes that became invalid
  std::vector<NodeId> nodes_freed;    ///< nodes that became valid again
  std::vector<EdgeId> edges_blocked;  ///< directed edges that stopped being collision-free
  std::vector<EdgeId> edges_freed;    ///< directed edges that became collision-free
  std::vector<EdgeId> cost_changed;   ///< directed edges whose planner cost changed
  int energies_simulated = 0;         ///< freed edges that got their first energy
  int voxels_added = 0;               ///< integrateScan: cells that became occupied
  int voxels_removed = 0;             ///< integrateScan: cells that became free
  double scan_seconds = 0.0;          ///< integrateScan: the scan into the map (fusion) [s]
  double recheck_seconds = 0.0;       ///< collision re-checks (or hazard checks) [s]
  double energy_seconds = 0.0;        ///< edge simulations [s]
  double seconds = 0.0;               ///< the whole update [s]
};

/// Work and time of the last plan call, with the world updates since the one before.
struct ARMPLAN_API ReplanStats {
  SearchStats search;
  int world_updates = 0;              ///< updates applied since the previous plan call
  double world_update_seconds = 0.0;  ///< their total time [s]
  double recheck_seconds = 0.0;       ///< of which collision re-checks [s]
  double energy_seconds = 0.0;        ///< of which edge simulations [s]
  double search_seconds = 0.0;        ///< the search and path read-off [s]
  double lazy_seconds = 0.0;          ///< RK4 simulations of path edges (lazy evaluation) [s]
  std::int64_t lazy_work = 0;         ///< their work units (see EdgeRun::advance)
};

/// Outcome of attaching a configuration to the roadmap.
enum class AttachStatus {
  Attached,       ///< a roadmap node with at least one collision-free edge
  OutsideLimits,  ///< outside the joint limits
  InCollision,    ///< closer to an obstacle (or itself) than the roadmap's padding
  Isolated,       ///< valid, but no edge to a nearby node is collision-free
  WrongSize,      ///< the vector does not have one value per joint
};
[[nodiscard]] ARMPLAN_API const char* toString(AttachStatus status);

/// Ids: the base roadmap's nodes and edges (ids below baseNodes() and baseEdges()) keep their
/// ids for the planner's lifetime. Attached configurations follow them, and every attach
/// renumbers them: the kept attachment of the other role moves first, then the new one. Ids of
/// attached nodes and edges held across an attach are stale; take them again from the result
/// (and from start() / goal() for the kept one).
struct [[nodiscard]] ARMPLAN_API AttachResult {
  AttachStatus status = AttachStatus::Attached;
  NodeId node = kNoNode;  ///< the node that stands for the configuration (Attached)
  int free_edges = 0;     ///< collision-free directed edges to and from it
  /// Its directed edges, first_edge .. first_edge + edges − 1: to neighbour k (first_edge + 2k)
  /// and back (first_edge + 2k + 1).
  EdgeId first_edge = -1;
  int edges = 0;
  double seconds = 0.0;  ///< wall time of the attach, search restart included [s]
};

/// One edge of a path: what the roadmap knows about it.
struct ARMPLAN_API PathEdge {
  EdgeId edge = -1;
  NodeId from = kNoNode, to = kNoNode;
  double duration = 0.0;  ///< until the joints lock: reference duration + settle time [s]
  double energy = 0.0;    ///< electrical energy [J] (NaN without a simulator)
  double cost = 0.0;      ///< planner cost
};

/// The quintic reference an edge's energy was simulated on, sampled at a fixed rate.
struct ARMPLAN_API EdgeReference {
  std::vector<double> t;  ///< sample times from 0 to the reference duration [s]
  Eigen::MatrixXd q;      ///< dof × samples [rad|m]
  Eigen::MatrixXd qd;     ///< [rad/s|m/s]
  Eigen::MatrixXd qdd;    ///< [rad/s²|m/s²]
};

/// Whether a roadmap handed to a MotionPlanner is re-checked first.
enum class RoadmapTrust {
  Recheck,  ///< re-derive its geometry in the planner's world (safe for any source)
  Checked,  ///< built or re-checked in this world with these options already
};

class ARMPLAN_API MotionPlanner {
 public:
  /// Builds the roadmap in `world` with `start` and `goal` as its required nodes 0 and 1 (each
  /// valid with the roadmap's padding, else armplan::Error). `sim` null: no energies, costs use
  /// length and time only (effectiveWeights: w_L = 1 when neither is weighted).
  MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim, World world,
                const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                MotionPlannerOptions options = {});
  /// Takes a roadmap built (or loaded) for this robot and simulator. By default it is not
  /// trusted: recheckRoadmap re-derives all its geometry in `world` (the cost of a build's
  /// collision checks, not of its energies), free edges without an energy are simulated and
  /// the costs recomputed. RoadmapTrust::Checked skips that for a roadmap just built or
  /// re-checked in this very world with these options. A roadmap without energies handed
  /// with a simulator gets every free edge simulated and its costs recomputed, either way.
  MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim, World world,
                Roadmap roadmap, NodeId start, NodeId goal, MotionPlannerOptions options = {},
                RoadmapTrust trust = RoadmapTrust::Recheck);
  ~MotionPlanner();
  MotionPlanner(const MotionPlanner&) = delete;
  MotionPlanner& operator=(const MotionPlanner&) = delete;

  // --- World updates. Each leaves every node and edge flag equal to a full re-check of the
  // roadmap in the new world, simulates freed edges and hands changed costs to the planner.
  // All or nothing: misuse (unknown or duplicate name, invalid shape) throws armplan::Error,
  // and anything else thrown part-way (a simulation error, std::bad_alloc) propagates, with
  // the planner left exactly as before the call.
  WorldUpdate addObstacle(Obstacle obstacle);
  WorldUpdate moveObstacle(const std::string& name, const Eigen::Isometry3d& pose);
  /// Gives the obstacle a new shape (kind and dimensions; the pose is `shape.pose`).
  WorldUpdate reshapeObstacle(const std::string& name, const Shape& shape);
  WorldUpdate removeObstacle(const std::string& name);
  WorldUpdate addHazard(HazardZone zone);
  WorldUpdate removeHazard(const std::string& name);
  /// The whole new world at once (e.g. from a perception pipeline): obstacles compared by name
  /// and shape, the union of what changed re-checked.
  WorldUpdate setWorld(World world);
  /// Integrates a depth scan into the occupancy obstacle `name` (see integrateScan in
  /// occupancy.hpp: each return's cell becomes occupied, the cells its ray crossed free): the
  /// cells that became occupied are re-checked like an added obstacle, the ones that became free
  /// like a removed one. `points` and `origin` are in the world frame [m]. Returns whose cell
  /// overlaps the robot's base shapes are left out (withoutBaseReturns).
  WorldUpdate integrateScan(const std::string& name, const std::vector<Eigen::Vector3d>& points,
                            const Eigen::Vector3d& origin,
                            double max_range = std::numeric_limits<double>::infinity());

  // --- Start and goal.
  /// Moves the start to a roadmap node. Allocation-free; false for an unknown node.
  bool setStart(NodeId node) noexcept;
  /// Starts from an arbitrary configuration (e.g. where the arm stopped part-way along an edge):
  /// attaches it as a node with checked, simulated edges to its nearest nodes. The previous
  /// attached start, if any, is detached. Rebuilds the graph arrays and restarts the search;
  /// renumbers attached ids (see AttachResult). If it throws, the previous attachments, start
  /// and goal are rebuilt as they were.
  AttachResult setStart(const Eigen::VectorXd& q);
  /// Changes the goal (restarts the search); the configuration form attaches like setStart.
  bool setGoal(NodeId node);
  AttachResult setGoal(const Eigen::VectorXd& q);

  // --- Costs and planning.
  /// Overrides planner costs of directed edges (>= edgeCostFloor(edge), +∞ blocks).
  /// Transactional: false, and nothing changed, if any entry is NaN, below its edge's floor or
  /// names an unknown edge. A later world update re-prices the edges it touches from the
  /// roadmap data. Allocation-free.
  bool setEdgeCosts(std::span<const EdgeCostChange> changes) noexcept;
  /// The least cost the search accepts on `edge`: the heuristic's bound h(u, v) between its
  /// ends (0 with energy_heuristic off or for an unknown edge). A cost below it would make the
  /// heuristic inconsistent, and plans silently suboptimal; roadmap costs are never below it.
  [[nodiscard]] double edgeCostFloor(EdgeId edge) const noexcept;
  /// Plans or repairs the best path from the start to the goal within `budget` into `path`.
  /// BudgetExhausted: call again (after more changes, if any) to resume; `path` is then empty.
  /// With EnergyEvaluation::Lazy, the edges of a path found whose energies are nominal are
  /// simulated with RK4 and re-priced, and the search repairs the plan, until the returned
  /// path is simulated throughout (LazySP's path evaluation). Those simulations run in slices
  /// of kLazySlice work units with the deadline checked between slices (each call does at
  /// least one), and resume in the next call; max_expansions bounds the search only. Without a
  /// deadline and with more than one thread, two edges are simulated at a time (the results
  /// are the same).
  [[nodiscard]] PlanStatus plan(std::vector<NodeId>& path, const SearchBudget& budget = {});
  /// Work units (EdgeRun::advance) of lazy simulation between two deadline checks in plan:
  /// about 30 µs of RK4 for a 6-DoF arm.
  static constexpr std::int64_t kLazySlice = 32;
  /// Unbudgeted plan returning a new path.
  [[nodiscard]] PlanResult plan();
  /// Cost of the last path found (+∞ if none).
  [[nodiscard]] double lastCost() const;
  [[nodiscard]] const ReplanStats& lastStats() const { return stats_; }
  /// The last setStart(q) or setGoal(q), replanFrom's included.
  [[nodiscard]] const AttachResult& lastAttach() const { return last_attach_; }
  /// Edges simulated on demand so far by the lazy evaluation (EnergyEvaluation::Lazy).
  [[nodiscard]] int lazilySimulatedEdges() const { return lazy_simulated_; }
  /// Largest |E_RK4 − E_nominal| / |E_RK4| over those edges.
  [[nodiscard]] double lazyWorstDifference() const { return lazy_worst_; }
  /// b = max(0, c_nominal / c_RK4 − 1) over those edges, c the search cost priced with the
  /// nominal or the RK4 energy (≥ 0 also when regeneration makes energies negative): the
  /// largest overestimate seen. If no edge's nominal cost overestimates its RK4 cost by more
  /// than b, a returned path costs at most (1 + b) times the optimum over the fully simulated
  /// roadmap (the path is priced with RK4 throughout and was optimal under costs that are at
  /// most (1 + b) times the true ones); b = 0 when the nominal values only underestimate.
  [[nodiscard]] double lazySuboptimalityBound() const { return lazy_bound_; }

  // --- Reading the plan.
  /// The edges of a node path, with their durations, energies and costs.
  [[nodiscard]] std::vector<PathEdge> pathEdges(std::span<const NodeId> path) const;
  /// The reference of directed edge `edge` sampled every `1 / rate` seconds [Hz], end included.
  [[nodiscard]] EdgeReference edgeReference(EdgeId edge, double rate) const;
  /// The motion to execute along a node path: the trajectory stage (smoothRoute) on the path's
  /// configurations with the roadmap checker and resolution, never worse than the path's
  /// rest-to-rest chain. `result.trajectory.sample(t, q, qd, qdd)` is allocation-free for a
  /// control loop. Throws armplan::Error without a simulator or for a path of fewer than 2 nodes.
  [[nodiscard]] TrajectoryResult smoothTrajectory(std::span<const NodeId> path,
                                                  TrajectoryOptions options = {}) const;
  /// Replans while moving: the arm follows `current` and is at current(t) when the world
  /// changed (updateWorld first). Attaches q(t) as the start, plans from it and re-times the
  /// new path from the arm's state q, q̇, q̈ at t (smoothRouteFrom): status Smooth, the new
  /// motion to switch to at t without stopping. Without a path, or if none joins smoothly, the
  /// arm keeps following `current` where its rest still passes every check in the new world
  /// and ends at the goal (status Continuing), else brakes to rest along it (status Braking, or
  /// Unsafe; see continueOrBrake); after a braking, plan again from where it stops. `plan`, if
  /// given, receives the search from q(t) (its path starts at the attached node of q(t)). Throws
  /// armplan::Error without a simulator or for t outside [0, current.duration()).
  [[nodiscard]] TrajectoryResult replanFrom(const SmoothTrajectory& current, double t,
                                            TrajectoryOptions options = {},
                                            PlanResult* plan = nullptr);

  // --- State.
  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] const EdgeSimulator* simulator() const { return sim_.get(); }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const Roadmap& roadmap() const { return roadmap_; }
  [[nodiscard]] const MotionPlannerOptions& options() const { return options_; }
  /// The checker every roadmap node and edge is checked with (current world, padding included).
  [[nodiscard]] const CollisionChecker& roadmapChecker() const;
  /// The checker every motion of smoothTrajectory and replanFrom is checked with: the roadmap
  /// checker with the forbidden hazard zones as obstacles (makeMotionChecker).
  [[nodiscard]] const CollisionChecker& motionChecker() const;
  [[nodiscard]] const Planner& planner() const { return *planner_; }
  [[nodiscard]] NodeId start() const { return planner_->start(); }
  [[nodiscard]] NodeId goal() const { return planner_->goal(); }
  [[nodiscard]] int numNodes() const { return roadmap_.numNodes(); }
  /// Nodes and directed edges of the roadmap without attached configurations (stable ids).
  [[nodiscard]] int baseNodes() const { return base_nodes_; }
  [[nodiscard]] int baseEdges() const { return base_edges_; }
  /// Energy-bound factor κ of the heuristic and the cost floor (0 without a simulator).
  [[nodiscard]] double kappa() const { return kappa_; }

 private:
  struct Attachment;
  void init(NodeId start, NodeId goal, bool recompute_costs);
  /// `next` differs from the current world by the `added` obstacles (new, or new shapes), by
  /// what lay in the `removed` box (old shapes) and by hazard zones within the `zones` box.
  /// All or nothing: if it throws, the planner is as it was.
  WorldUpdate updateWorld(World next, std::vector<Obstacle> added, const Aabb& removed,
                          const Aabb& zones);
  /// The planner-cost changes the roadmap data now gives `edges` (nothing is written).
  [[nodiscard]] std::vector<EdgeCostChange> priceChanges(const std::vector<EdgeId>& edges) const;
  /// Writes them into the roadmap and the planner.
  void applyCostChanges(std::span<const EdgeCostChange> changes) noexcept;
  /// Both, listing the changed edges in `update`.
  void reprice(const std::vector<EdgeId>& edges, WorldUpdate& update);
  void finish(WorldUpdate& update, double seconds);
  AttachResult attach(const Eigen::VectorXd& q, bool as_start);
  void rebuildAttachments();
  /// A new planner over the roadmap from `start` to `goal` (the search starts afresh).
  void restartSearch(NodeId start, NodeId goal);
  /// Lazy evaluation: queues the path's edges that carry nominal energies (false if none).
  bool queueNominalEdges(const std::vector<NodeId>& path) noexcept;
  /// Simulates the queued edges in slices until done (then re-prices them: true) or the
  /// deadline passes (false; resumed by the next call). Allocation-free.
  bool evaluateQueued(const SearchBudget& budget) noexcept;
  /// Stores a finished run's result `r` as edge e's energy.
  void storeLazyResult(EdgeId e, const EdgeResult& r) noexcept;
  /// Without a deadline: simulates the next two queued edges at once, whole (false, nothing
  /// done, if there is no second run or edge, or a run cannot start).
  bool evaluatePair() noexcept;
  /// Re-prices the queued edges simulated so far and empties the queue.
  void repriceQueued() noexcept;
  /// Sizes the lazy evaluation's buffers for the roadmap as it is (allocates).
  void reserveLazy();

  RobotModel model_;
  std::unique_ptr<EdgeSimulator> sim_;
  World world_;
  MotionPlannerOptions options_;
  CheckerOptions roadmap_checks_;  ///< options of the roadmap checker (padding included)
  mutable std::unique_ptr<CollisionChecker> checker_;  ///< current world; built when needed
  /// makeMotionChecker of the current world: the trajectory stage's; built when needed.
  mutable std::unique_ptr<CollisionChecker> motion_checker_;
  Roadmap roadmap_;
  std::unique_ptr<RoadmapIndex> index_;  ///< boxes of the roadmap items, for world updates
  int base_nodes_ = 0, base_edges_ = 0;  ///< the roadmap without attached configurations
  std::vector<std::unique_ptr<Attachment>> attachments_;
  std::unique_ptr<Planner> planner_;
  Heuristic heuristic_;  ///< the planner's (for edgeCostFloor)
  double kappa_ = 0.0;
  ReplanStats stats_, pending_;
  AttachResult last_attach_{AttachStatus::Attached, kNoNode, 0};
  std::unique_ptr<EdgeWorkspace> lazy_ws_;
  std::unique_ptr<EdgeRun> lazy_run_;
  std::unique_ptr<EdgeWorkspace> lazy_ws2_;  ///< a second run (more than one thread)
  std::unique_ptr<EdgeRun> lazy_run2_;
  EdgeResult lazy_result2_;
  std::vector<EdgeId> lazy_queue_;  ///< the last path's nominal edges, in path order
  size_t lazy_next_ = 0;            ///< lazy_queue_[0, lazy_next_) are simulated
  std::vector<EdgeCostChange> lazy_changes_;
  EdgeResult lazy_result_;
  int lazy_simulated_ = 0;
  double lazy_worst_ = 0.0;
  double lazy_bound_ = 0.0;
};

}  // namespace armplan
