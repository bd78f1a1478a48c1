// The MotionPlanner: construction, the planner over the roadmap, plans and what a plan reads
// off (path edges, references). World updates, attachments and lazy evaluation have their own
// units beside it.
#include "armplan/planning/motion_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/search/heuristics.hpp"
#include "attachment.hpp"

namespace armplan {

const char* toString(AttachStatus s) {
  switch (s) {
    case AttachStatus::Attached:
      return "attached";
    case AttachStatus::OutsideLimits:
      return "outside_limits";
    case AttachStatus::InCollision:
      return "in_collision";
    case AttachStatus::Isolated:
      return "isolated";
    case AttachStatus::WrongSize:
      return "wrong_size";
  }
  return "?";
}

MotionPlanner::MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim,
                             World world, const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                             MotionPlannerOptions options)
    : model_(model), sim_(std::move(sim)), world_(std::move(world)), options_(options) {
  options_.costs = effectiveWeights(options_.costs, sim_ != nullptr);
  const CollisionChecker base(model_, world_, options_.collision);
  roadmap_ = buildRoadmap(base, options_.roadmap, {start, goal}, sim_.get(), options_.costs);
  init(0, 1, false);
}

MotionPlanner::MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim,
                             World world, Roadmap roadmap, NodeId start, NodeId goal,
                             MotionPlannerOptions options, RoadmapTrust trust)
    : model_(model),
      sim_(std::move(sim)),
      world_(std::move(world)),
      options_(options),
      roadmap_(std::move(roadmap)) {
  options_.costs = effectiveWeights(options_.costs, sim_ != nullptr);
  if (roadmap_.dof != model_.dof())
    throw Error("MotionPlanner: the roadmap is for " + std::to_string(roadmap_.dof) +
                " joints, the robot has " + std::to_string(model_.dof()));
  roadmap_.checkLayout("MotionPlanner");
  if (sim_ && sim_->model().dof() != model_.dof())
    throw Error("MotionPlanner: the simulator is for another robot");
  const CollisionChecker base(model_, world_, options_.collision);  // validates the world
  if (trust == RoadmapTrust::Recheck)
    recheckRoadmap(roadmap_, base, options_.roadmap, sim_ && sim_->simulation().regeneration);
  // A roadmap without energies gets them all (its free edges) from the simulator.
  const bool simulate_all = sim_ && !roadmap_.has_energy;
  if (sim_ && (simulate_all || trust == RoadmapTrust::Recheck)) {
    std::vector<EdgeId> edges = edgesMissingEnergy(roadmap_);
    if (simulate_all) {
      edges.resize(static_cast<size_t>(roadmap_.numEdges()));
      std::iota(edges.begin(), edges.end(), 0);
    }
    fillEdgeEnergies(roadmap_, *sim_, edges, options_.roadmap.threads);
  }
  init(start, goal, trust == RoadmapTrust::Recheck || simulate_all);
}

MotionPlanner::~MotionPlanner() = default;

void MotionPlanner::init(NodeId start, NodeId goal, bool recompute_costs) {
  const CollisionChecker base(model_, World{}, options_.collision);
  roadmap_checks_ = options_.collision;
  if (options_.roadmap.conservative)
    roadmap_checks_.padding += motionPadding(base, options_.roadmap.resolution);
  kappa_ = sim_ ? sim_->energyBoundFactor() : 0.0;
  if (recompute_costs) computeCosts(roadmap_, options_.costs, kappa_);
  base_nodes_ = roadmap_.numNodes();
  base_edges_ = roadmap_.numEdges();
  index_ = std::make_unique<RoadmapIndex>(roadmap_);
  restartSearch(start, goal);
}

void MotionPlanner::restartSearch(NodeId start, NodeId goal) {
  if (!lazy_queue_.empty()) repriceQueued();  // what the lazy evaluation simulated so far
  reserveLazy();
  const Roadmap& rm = roadmap_;
  const CostWeights w = effectiveWeights(options_.costs, rm.has_energy);
  const Heuristic h = options_.energy_heuristic ? energyBoundHeuristic(rm.potential, rm.configs,
                                                                       w.energy, w.length, kappa_)
                                                : zeroHeuristic();
  heuristic_ = h;
  planner_ = armplan::makePlanner(options_.planner, rm.graph, rm.cost, start, goal, h);
  planner_->reserveForReplanning(static_cast<size_t>(rm.numEdges()));
}

const CollisionChecker& MotionPlanner::roadmapChecker() const {
  if (!checker_) checker_ = std::make_unique<CollisionChecker>(model_, world_, roadmap_checks_);
  return *checker_;
}

const CollisionChecker& MotionPlanner::motionChecker() const {
  if (!motion_checker_) motion_checker_ = makeMotionChecker(model_, world_, roadmap_checks_);
  return *motion_checker_;
}

// --- Start, goal and attached configurations ------------------------------------------------

bool MotionPlanner::setStart(NodeId node) noexcept {
  if (node < 0 || node >= roadmap_.numNodes()) return false;
  planner_->setStart(node);
  return true;
}

bool MotionPlanner::setGoal(NodeId node) {
  if (node < 0 || node >= roadmap_.numNodes()) return false;
  restartSearch(planner_->start(), node);
  return true;
}

// --- Costs and planning ---------------------------------------------------------------------

double MotionPlanner::edgeCostFloor(EdgeId edge) const noexcept {
  if (edge < 0 || edge >= roadmap_.numEdges()) return 0.0;
  return heuristic_(roadmap_.graph.source(edge), roadmap_.graph.target(edge));
}

bool MotionPlanner::setEdgeCosts(std::span<const EdgeCostChange> changes) noexcept {
  if (!planner_->acceptsEdgeCosts(changes)) return false;
  // The heuristic is a quasi-metric (see Heuristic), so c(u→v) >= h(u, v) on every edge keeps
  // it consistent for any goal; the slack absorbs rounding between the two formulas.
  for (const EdgeCostChange& c : changes)
    if (c.cost < edgeCostFloor(c.edge) * (1.0 - 1e-9)) return false;
  for (const EdgeCostChange& c : changes) roadmap_.cost[static_cast<size_t>(c.edge)] = c.cost;
  planner_->setEdgeCosts(changes);
  return true;
}

PlanStatus MotionPlanner::plan(std::vector<NodeId>& path, const SearchBudget& budget) {
  const bool lazy = lazy_run_ != nullptr;
  PlanStatus status = PlanStatus::BudgetExhausted;
  for (;;) {
    // Lazy: the last path's nominal edges first (resumed from an earlier call), then repair.
    if (lazy && !lazy_queue_.empty() && !evaluateQueued(budget)) {
      path.clear();
      status = PlanStatus::BudgetExhausted;
      break;
    }
    status = planner_->plan(budget, path);
    if (!lazy || status != PlanStatus::Found || !queueNominalEdges(path)) break;
  }
  stats_ = pending_;
  stats_.search = planner_->lastStats();
  stats_.search_seconds = stats_.search.search_seconds + stats_.search.readoff_seconds;
  pending_ = ReplanStats{};
  return status;
}

PlanResult MotionPlanner::plan() {
  PlanResult r;
  r.status = plan(r.path);
  r.cost = lastCost();
  r.stats = stats_.search;
  return r;
}

double MotionPlanner::lastCost() const {
  return planner_->lastCost();
}

std::vector<PathEdge> MotionPlanner::pathEdges(std::span<const NodeId> path) const {
  std::vector<PathEdge> out;
  for (size_t k = 1; k < path.size(); ++k) {
    const EdgeId e = roadmap_.findEdge(path[k - 1], path[k]);
    if (e < 0)
      throw Error("pathEdges: no edge from node " + std::to_string(path[k - 1]) + " to node " +
                  std::to_string(path[k]));
    const auto i = static_cast<size_t>(e);
    out.push_back({e, path[k - 1], path[k], roadmap_.duration[i] + roadmap_.settle[i],
                   roadmap_.energy[i], roadmap_.cost[i]});
  }
  return out;
}

EdgeReference MotionPlanner::edgeReference(EdgeId edge, double rate) const {
  if (edge < 0 || edge >= roadmap_.numEdges())
    throw Error("edgeReference: unknown edge " + std::to_string(edge));
  if (!(std::isfinite(rate) && rate > 0.0))
    throw Error("edgeReference: rate must be finite and > 0 [Hz]");
  const Eigen::VectorXd q0 = roadmap_.configs.col(roadmap_.graph.source(edge));
  const Eigen::VectorXd q1 = roadmap_.configs.col(roadmap_.graph.target(edge));
  const double min_duration =
      sim_ ? sim_->controller().min_duration : ControllerParams{}.min_duration;
  const double T = quinticDuration(model_, q0, q1, min_duration);
  const double steps = std::floor(T * rate * (1.0 + 1e-12));
  if (steps > 1e7) throw Error("edgeReference: more than 10^7 samples; lower the rate");
  const auto count = static_cast<Eigen::Index>(steps) + 1;
  const bool end_extra = static_cast<double>(count - 1) / rate < T * (1.0 - 1e-12);
  const Eigen::Index total = count + (end_extra ? 1 : 0);
  const QuinticProfile profile(q0, q1, T);
  EdgeReference r;
  const int n = model_.dof();
  r.t.resize(static_cast<size_t>(total));
  r.q.resize(n, total);
  r.qd.resize(n, total);
  r.qdd.resize(n, total);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (Eigen::Index k = 0; k < total; ++k) {
    const double t = k < count ? static_cast<double>(k) / rate : T;
    profile.evaluate(t, q, qd, qdd);
    r.t[static_cast<size_t>(k)] = t;
    r.q.col(k) = q;
    r.qd.col(k) = qd;
    r.qdd.col(k) = qdd;
  }
  return r;
}

TrajectoryResult MotionPlanner::smoothTrajectory(std::span<const NodeId> path,
                                                 TrajectoryOptions options) const {
  if (!sim_) throw Error("smoothTrajectory: the planner has no simulator (no energies)");
  if (path.size() < 2) throw Error("smoothTrajectory: a path of at least 2 nodes expected");
  Eigen::MatrixXd route(model_.dof(), static_cast<Eigen::Index>(path.size()));
  for (size_t k = 0; k < path.size(); ++k) {
    if (path[k] < 0 || path[k] >= roadmap_.numNodes())
      throw Error("smoothTrajectory: unknown node " + std::to_string(path[k]));
    route.col(static_cast<Eigen::Index>(k)) = roadmap_.configs.col(path[k]);
  }
  options.resolution = options_.roadmap.resolution;
  return smoothRoute(*sim_, motionChecker(), route, options);
}

TrajectoryResult MotionPlanner::replanFrom(const SmoothTrajectory& current, double t,
                                           TrajectoryOptions options, PlanResult* plan_out) {
  if (!sim_) throw Error("replanFrom: the planner has no simulator (no energies)");
  if (!(t >= 0.0 && t < current.duration()))
    throw Error("replanFrom: t must be in [0, duration) of the current trajectory");
  checkSize(model_, current.dof(), "replanFrom: the current trajectory");
  options.resolution = options_.roadmap.resolution;
  const int n = model_.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  current.sample(t, q, qd, qdd);
  auto fallback = [&](const std::string& why) {  // no new motion: continue or brake
    TrajectoryResult r =
        continueOrBrake(*sim_, motionChecker(), current, t, roadmap_.configs.col(goal()), options);
    r.reason = why + "; " + r.reason;
    return r;
  };
  if (plan_out) *plan_out = PlanResult{};
  const AttachResult attached = setStart(q);
  if (attached.status != AttachStatus::Attached)
    return fallback(std::string("the moving state does not attach (") + toString(attached.status) +
                    ")");
  const PlanResult plan = this->plan();
  if (plan_out) *plan_out = plan;
  if (!plan.found() || plan.path.size() < 2) return fallback("no path from the moving state");
  Eigen::MatrixXd route(n, static_cast<Eigen::Index>(plan.path.size()));
  for (size_t k = 0; k < plan.path.size(); ++k)
    route.col(static_cast<Eigen::Index>(k)) = roadmap_.configs.col(plan.path[k]);
  route.col(0) = q;  // the attached start is q itself
  return smoothRouteFrom(*sim_, motionChecker(), current, t, route, options);
}

}  // namespace armplan
