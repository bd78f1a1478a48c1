#include "armplan/planning/motion_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/search/heuristics.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool sameShape(const Shape& a, const Shape& b) {
  return a.kind == b.kind && a.pose.matrix() == b.pose.matrix() && a.size == b.size &&
         a.radius == b.radius && a.length == b.length && a.height == b.height &&
         a.polygon == b.polygon && a.vertices == b.vertices && a.triangles == b.triangles;
}

bool sameZone(const HazardZone& a, const HazardZone& b) {
  return a.name == b.name && a.multiplier == b.multiplier && a.forbidden == b.forbidden &&
         sameShape(a.shape, b.shape);
}

size_t findZone(const World& w, const std::string& name) {
  for (size_t k = 0; k < w.hazards.size(); ++k)
    if (w.hazards[k].name == name) return k;
  throw Error("no hazard zone named '" + name + "'");
}

size_t findObstacleOrThrow(const World& w, const std::string& name) {
  const auto k = w.findObstacle(name);
  if (!k) throw Error("no obstacle named '" + name + "'");
  return *k;
}

}  // namespace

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

/// An attached configuration: its node and edges as last written into the roadmap.
struct MotionPlanner::Attachment {
  Eigen::VectorXd q;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  double potential = 0.0;
  std::uint8_t node_free = 1;
  Aabb box;
  std::vector<NodeId> neighbours;  ///< base roadmap nodes
  struct Directed {
    double length = 0.0, duration = 0.0, energy = 0.0, hazard = 1.0, cost = 0.0;
    std::vector<double> joint_energy;
    EdgeStatus status = EdgeStatus::Ok;
    std::uint8_t free = 0;
    Aabb swept;
  };
  std::vector<Directed> out, in;  ///< to and from neighbours[k]
  std::vector<AabbF> link_swept;  ///< per neighbour k, link j at k·dof + j
  NodeId node = kNoNode;          ///< its id in the roadmap now
  EdgeId first_edge = -1;         ///< id of out[0]; in[k] is first_edge + 2k + 1
};

MotionPlanner::MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim,
                             World world, const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                             MotionPlannerOptions options)
    : model_(model), sim_(std::move(sim)), world_(std::move(world)), options_(options) {
  const CollisionChecker base(model_, world_, options_.collision);
  roadmap_ = buildRoadmap(base, options_.roadmap, {start, goal}, sim_.get(), options_.costs);
  init(0, 1);
}

MotionPlanner::MotionPlanner(const RobotModel& model, std::unique_ptr<EdgeSimulator> sim,
                             World world, Roadmap roadmap, NodeId start, NodeId goal,
                             MotionPlannerOptions options, RoadmapTrust trust)
    : model_(model),
      sim_(std::move(sim)),
      world_(std::move(world)),
      options_(options),
      roadmap_(std::move(roadmap)) {
  const Roadmap& rm = roadmap_;
  const auto N = static_cast<size_t>(rm.numNodes()), E = static_cast<size_t>(rm.numEdges());
  if (rm.dof != model_.dof() || rm.configs.rows() != model_.dof() || rm.node_free.size() != N ||
      rm.node_box.size() != N || rm.potential.size() != N || rm.reverse.size() != E ||
      rm.collision_free.size() != E || rm.swept.size() != E || rm.hazard.size() != E ||
      rm.energy.size() != E || rm.duration.size() != E || rm.length.size() != E ||
      rm.joint_energy.size() != E * static_cast<size_t>(rm.dof) || rm.energy_status.size() != E ||
      rm.energy_simulated.size() != E ||
      rm.link_swept.size() != E / 2 * static_cast<size_t>(rm.dof))
    throw Error("MotionPlanner: the roadmap's arrays do not fit this robot or each other");
  if (sim_ && sim_->model().dof() != model_.dof())
    throw Error("MotionPlanner: the simulator is for another robot");
  const CollisionChecker base(model_, world_, options_.collision);  // validates the world
  if (trust == RoadmapTrust::Recheck) {
    recheckRoadmap(roadmap_, base, options_.roadmap);
    if (sim_ && roadmap_.has_energy)
      fillEdgeEnergies(roadmap_, *sim_, edgesMissingEnergy(roadmap_), options_.roadmap.threads);
    roadmap_.cost.clear();  // recomputed by init
  }
  init(start, goal);
}

MotionPlanner::~MotionPlanner() = default;

void MotionPlanner::init(NodeId start, NodeId goal) {
  const CollisionChecker base(model_, World{}, options_.collision);
  roadmap_checks_ = options_.collision;
  if (options_.roadmap.conservative)
    roadmap_checks_.padding += motionPadding(base, options_.roadmap.resolution);
  kappa_ = sim_ ? sim_->energyBoundFactor() : 0.0;
  if (roadmap_.cost.size() != static_cast<size_t>(roadmap_.numEdges()))
    computeCosts(roadmap_, options_.costs, kappa_);
  base_nodes_ = roadmap_.numNodes();
  base_edges_ = roadmap_.numEdges();
  index_ = RoadmapIndex(roadmap_);
  makePlanner(start, goal);
}

void MotionPlanner::makePlanner(NodeId start, NodeId goal) {
  const Roadmap& rm = roadmap_;
  const double wE = rm.has_energy ? options_.costs.energy : 0.0;
  const Heuristic h =
      options_.energy_heuristic
          ? energyBoundHeuristic(rm.potential, rm.configs, wE, options_.costs.length, kappa_)
          : zeroHeuristic();
  planner_ = armplan::makePlanner(options_.planner, rm.graph, rm.cost, start, goal, h);
  planner_->reserveForReplanning(static_cast<size_t>(rm.numEdges()));
}

const CollisionChecker& MotionPlanner::roadmapChecker() const {
  if (!checker_) checker_ = std::make_unique<CollisionChecker>(model_, world_, roadmap_checks_);
  return *checker_;
}

// --- World updates -------------------------------------------------------------------------

void MotionPlanner::reprice(const std::vector<EdgeId>& edges, WorldUpdate& u) {
  std::vector<EdgeCostChange> changes;
  for (EdgeId e : edges) {
    const double c = edgeCost(roadmap_, e, options_.costs, kappa_);
    double& old = roadmap_.cost[static_cast<size_t>(e)];
    if (c == old || (std::isinf(c) && std::isinf(old))) continue;
    old = c;
    changes.push_back({e, c});
    u.cost_changed.push_back(e);
  }
  planner_->setEdgeCosts(changes);
}

void MotionPlanner::finish(WorldUpdate& u, double seconds) {
  u.seconds = seconds;
  ++pending_.world_updates;
  pending_.world_update_seconds += seconds;
  pending_.recheck_seconds += u.recheck_seconds;
  pending_.energy_seconds += u.energy_seconds;
}

WorldUpdate MotionPlanner::updateWorld(World next, std::vector<Obstacle> added,
                                       const Aabb& removed) {
  const auto t0 = Clock::now();
  WorldUpdate u;
  Roadmap& rm = roadmap_;
  const double res = options_.roadmap.resolution;
  const int threads = options_.roadmap.threads;
  // Checkers first: they validate the new shapes, so misuse throws before anything changes.
  std::unique_ptr<CollisionChecker> full, only;
  Aabb added_region;
  for (const Obstacle& o : added) added_region.extend(shapeAabb(o.shape));
  if (!added.empty())
    only = std::make_unique<CollisionChecker>(model_, World{std::move(added), {}}, roadmap_checks_);
  if (!removed.empty()) full = std::make_unique<CollisionChecker>(model_, next, roadmap_checks_);
  const auto t1 = Clock::now();
  // New shapes can only block; old shapes' regions can only free (see RecheckScope).
  RoadmapRecheck rc;
  auto merge = [](std::vector<std::int32_t>& into, const std::vector<std::int32_t>& from) {
    into.insert(into.end(), from.begin(), from.end());
    std::sort(into.begin(), into.end());
    into.erase(std::unique(into.begin(), into.end()), into.end());
  };
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 0 && !only) continue;
    if (pass == 1 && !full) continue;
    const RoadmapRecheck r =
        pass == 0
            ? recheckRegion(rm, *only, index_, added_region, res, RecheckScope::Added, threads)
            : recheckRegion(rm, *full, index_, removed, res, RecheckScope::Removed, threads);
    merge(rc.nodes_checked, r.nodes_checked);
    merge(rc.nodes_changed, r.nodes_changed);
    merge(rc.edges_checked, r.edges_checked);
    merge(rc.edges_changed, r.edges_changed);
  }
  u.recheck_seconds = since(t1);
  world_ = std::move(next);
  checker_ = std::move(full);  // null when nothing was removed: rebuilt when next needed
  u.nodes_checked = static_cast<int>(rc.nodes_checked.size());
  u.edges_checked = static_cast<int>(rc.edges_checked.size());
  for (NodeId n : rc.nodes_changed)
    (rm.node_free[static_cast<size_t>(n)] ? u.nodes_freed : u.nodes_blocked).push_back(n);
  std::vector<EdgeId> to_simulate;
  for (EdgeId e : rc.edges_changed) {
    const auto i = static_cast<size_t>(e);
    (rm.collision_free[i] ? u.edges_freed : u.edges_blocked).push_back(e);
    // Freed edges get the energies they never had (failed simulations are not retried).
    if (sim_ && rm.collision_free[i] && !std::isfinite(rm.energy[i]) &&
        rm.energy_status[i] == EdgeStatus::Ok)
      to_simulate.push_back(e);
  }
  if (!to_simulate.empty()) {
    const auto t2 = Clock::now();
    fillEdgeEnergies(rm, *sim_, to_simulate, threads);
    u.energy_seconds = since(t2);
    u.energies_simulated = static_cast<int>(to_simulate.size());
  }
  reprice(rc.edges_changed, u);
  finish(u, since(t0));
  return u;
}

WorldUpdate MotionPlanner::updateHazardsIn(World next, const Aabb& region) {
  const auto t0 = Clock::now();
  WorldUpdate u;
  (void)CollisionChecker(model_, next, roadmap_checks_);  // validates the zones
  std::vector<EdgeId> cand;
  index_.connections(region, cand);
  for (size_t k = 0, m = cand.size(); k < m; ++k)
    cand.push_back(roadmap_.reverse[static_cast<size_t>(cand[k])]);
  std::sort(cand.begin(), cand.end());
  const auto t1 = Clock::now();
  updateHazards(roadmap_, model_, roadmap_checks_.padding, next.hazards, cand,
                options_.roadmap.resolution, options_.roadmap.threads);
  u.recheck_seconds = since(t1);
  u.edges_checked = static_cast<int>(cand.size());
  world_.hazards = std::move(next.hazards);
  reprice(cand, u);
  finish(u, since(t0));
  return u;
}

WorldUpdate MotionPlanner::addObstacle(Obstacle obstacle) {
  if (world_.findObstacle(obstacle.name))
    throw Error("an obstacle named '" + obstacle.name + "' exists already");
  World next = world_;
  next.obstacles.push_back(obstacle);
  return updateWorld(std::move(next), {std::move(obstacle)}, Aabb{});
}

WorldUpdate MotionPlanner::moveObstacle(const std::string& name, const Eigen::Isometry3d& pose) {
  Shape s = world_.obstacles[findObstacleOrThrow(world_, name)].shape;
  s.pose = pose;
  return reshapeObstacle(name, s);
}

WorldUpdate MotionPlanner::reshapeObstacle(const std::string& name, const Shape& shape) {
  const size_t k = findObstacleOrThrow(world_, name);
  validateShape(shape, "obstacle '" + name + "'");
  World next = world_;
  const Aabb old = shapeAabb(next.obstacles[k].shape);
  next.obstacles[k].shape = shape;
  std::vector<Obstacle> added{next.obstacles[k]};
  return updateWorld(std::move(next), std::move(added), old);
}

WorldUpdate MotionPlanner::removeObstacle(const std::string& name) {
  const size_t k = findObstacleOrThrow(world_, name);
  World next = world_;
  const Aabb old = shapeAabb(next.obstacles[k].shape);
  next.obstacles.erase(next.obstacles.begin() + static_cast<std::ptrdiff_t>(k));
  return updateWorld(std::move(next), {}, old);
}

WorldUpdate MotionPlanner::addHazard(HazardZone zone) {
  for (const HazardZone& z : world_.hazards)
    if (z.name == zone.name) throw Error("a hazard zone named '" + zone.name + "' exists already");
  World next = world_;
  next.hazards.push_back(zone);
  return updateHazardsIn(std::move(next), shapeAabb(zone.shape));
}

WorldUpdate MotionPlanner::removeHazard(const std::string& name) {
  const size_t k = findZone(world_, name);
  World next = world_;
  const Aabb region = shapeAabb(next.hazards[k].shape);
  next.hazards.erase(next.hazards.begin() + static_cast<std::ptrdiff_t>(k));
  return updateHazardsIn(std::move(next), region);
}

WorldUpdate MotionPlanner::setWorld(World next) {
  Aabb removed, zones;
  std::vector<Obstacle> added;
  for (const Obstacle& o : next.obstacles) {
    const auto k = world_.findObstacle(o.name);
    if (!k || !sameShape(world_.obstacles[*k].shape, o.shape)) {
      added.push_back(o);
      if (k) removed.extend(shapeAabb(world_.obstacles[*k].shape));
    }
  }
  for (const Obstacle& o : world_.obstacles)
    if (!next.findObstacle(o.name)) removed.extend(shapeAabb(o.shape));
  auto zoneIn = [](const World& w, const HazardZone& z) {
    return std::any_of(w.hazards.begin(), w.hazards.end(),
                       [&](const HazardZone& x) { return sameZone(x, z); });
  };
  for (const HazardZone& z : next.hazards)
    if (!zoneIn(world_, z)) zones.extend(shapeAabb(z.shape));
  for (const HazardZone& z : world_.hazards)
    if (!zoneIn(next, z)) zones.extend(shapeAabb(z.shape));
  World obstacles_only = next;
  obstacles_only.hazards = world_.hazards;
  WorldUpdate u = updateWorld(std::move(obstacles_only), std::move(added), removed);
  if (!zones.empty()) {
    const WorldUpdate z = updateHazardsIn(std::move(next), zones);
    u.edges_checked += z.edges_checked;
    u.cost_changed.insert(u.cost_changed.end(), z.cost_changed.begin(), z.cost_changed.end());
    u.recheck_seconds += z.recheck_seconds;
    u.seconds += z.seconds;
    --pending_.world_updates;  // one update for the caller
  }
  return u;
}

// --- Start, goal and attached configurations ------------------------------------------------

bool MotionPlanner::setStart(NodeId node) noexcept {
  if (node < 0 || node >= roadmap_.numNodes()) return false;
  planner_->setStart(node);
  return true;
}

bool MotionPlanner::setGoal(NodeId node) {
  if (node < 0 || node >= roadmap_.numNodes()) return false;
  makePlanner(planner_->start(), node);
  return true;
}

AttachResult MotionPlanner::setStart(const Eigen::VectorXd& q) {
  return attach(q, true);
}

AttachResult MotionPlanner::setGoal(const Eigen::VectorXd& q) {
  return attach(q, false);
}

AttachResult MotionPlanner::attach(const Eigen::VectorXd& q, bool as_start) {
  AttachResult out;
  Roadmap& rm = roadmap_;
  const int n = model_.dof();
  if (q.size() != n) return {AttachStatus::WrongSize, kNoNode, 0};
  if (!model_.withinLimits(q)) return {AttachStatus::OutsideLimits, kNoNode, 0};
  const CollisionChecker& checker = roadmapChecker();
  CollisionWorkspace ws(checker);
  if (!checker.isValid(ws, q)) return {AttachStatus::InCollision, kNoNode, 0};

  auto a = std::make_unique<Attachment>();
  a->q = q;
  a->box = checker.linkAabb(ws, q);
  {
    Workspace rws(model_);
    forwardKinematics(model_, rws, q);
    a->tip = tipPose(model_, rws).translation();
    a->potential = potentialEnergy(model_, rws);
  }
  // Nearest valid base nodes in joint space.
  std::vector<std::pair<double, NodeId>> near;
  for (NodeId u = 0; u < base_nodes_; ++u)
    if (rm.node_free[static_cast<size_t>(u)]) near.emplace_back((rm.configs.col(u) - q).norm(), u);
  const size_t k =
      std::min(near.size(), static_cast<size_t>(std::max(1, options_.attach_neighbours)));
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  const double min_duration =
      sim_ ? sim_->controller().min_duration : ControllerParams{}.min_duration;
  std::vector<Aabb> links(static_cast<size_t>(n));
  for (size_t j = 0; j < k; ++j) {
    const NodeId v = near[j].second;
    const MotionCheck m =
        checker.checkMotion(ws, q, rm.configs.col(v), options_.roadmap.resolution, false, links);
    for (const Aabb& b : links) a->link_swept.emplace_back(b);
    Attachment::Directed d;
    d.free = m.valid ? 1 : 0;
    d.swept = m.swept;
    d.length = near[j].first;
    d.energy = std::numeric_limits<double>::quiet_NaN();
    d.joint_energy.assign(static_cast<size_t>(n), std::numeric_limits<double>::quiet_NaN());
    Attachment::Directed back = d;
    d.duration = quinticDuration(model_, q, rm.configs.col(v), min_duration);
    back.duration = quinticDuration(model_, rm.configs.col(v), q, min_duration);
    out.free_edges += 2 * d.free;
    a->neighbours.push_back(v);
    a->out.push_back(std::move(d));
    a->in.push_back(std::move(back));
  }
  if (out.free_edges == 0) return {AttachStatus::Isolated, kNoNode, 0};

  // Keep the other role's attachment (as last written), replace this role's.
  const NodeId other = as_start ? planner_->goal() : planner_->start();
  Attachment* kept = nullptr;
  for (auto& att : attachments_)
    if (att->node == other) kept = att.get();
  std::unique_ptr<Attachment> kept_owned;
  for (auto& att : attachments_)
    if (att.get() == kept) kept_owned = std::move(att);
  attachments_.clear();
  if (kept_owned) {
    // Refresh its record from the roadmap (world updates may have changed its flags).
    Attachment& b = *kept_owned;
    b.node_free = rm.node_free[static_cast<size_t>(b.node)];
    for (size_t j = 0; j < b.neighbours.size(); ++j)
      for (int dir = 0; dir < 2; ++dir) {
        Attachment::Directed& d = dir == 0 ? b.out[j] : b.in[j];
        const auto e = static_cast<size_t>(b.first_edge + 2 * static_cast<EdgeId>(j) + dir);
        d.free = rm.collision_free[e];
        d.hazard = rm.hazard[e];
        d.energy = rm.energy[e];
        d.duration = rm.duration[e];
        d.status = rm.energy_status[e];
        d.cost = rm.cost[e];
        d.joint_energy.assign(rm.joint_energy.begin() + static_cast<std::ptrdiff_t>(e * n),
                              rm.joint_energy.begin() + static_cast<std::ptrdiff_t>((e + 1) * n));
      }
    attachments_.push_back(std::move(kept_owned));
  }
  Attachment* fresh = a.get();
  attachments_.push_back(std::move(a));
  rebuildAttachments();

  // The new edges' hazards, energies and costs.
  std::vector<EdgeId> edges;
  for (size_t j = 0; j < fresh->neighbours.size(); ++j) {
    edges.push_back(fresh->first_edge + 2 * static_cast<EdgeId>(j));
    edges.push_back(fresh->first_edge + 2 * static_cast<EdgeId>(j) + 1);
  }
  if (!world_.hazards.empty())
    updateHazards(rm, model_, roadmap_checks_.padding, world_.hazards, edges,
                  options_.roadmap.resolution, options_.roadmap.threads);
  if (sim_) fillEdgeEnergies(rm, *sim_, edges, options_.roadmap.threads);
  for (EdgeId e : edges) rm.cost[static_cast<size_t>(e)] = edgeCost(rm, e, options_.costs, kappa_);
  const NodeId kept_node = kept ? kept->node : other;
  makePlanner(as_start ? fresh->node : kept_node, as_start ? kept_node : fresh->node);
  out.status = AttachStatus::Attached;
  out.node = fresh->node;
  return out;
}

void MotionPlanner::rebuildAttachments() {
  Roadmap& rm = roadmap_;
  const int n = rm.dof;
  const auto N0 = static_cast<size_t>(base_nodes_), E0 = static_cast<size_t>(base_edges_);
  std::vector<std::pair<NodeId, NodeId>> pairs;
  pairs.reserve(E0);
  for (EdgeId e = 0; e < base_edges_; ++e)
    pairs.emplace_back(rm.graph.source(e), rm.graph.target(e));
  size_t extra_nodes = attachments_.size(), extra_edges = 0;
  for (const auto& a : attachments_) extra_edges += 2 * a->neighbours.size();
  const size_t N = N0 + extra_nodes, E = E0 + extra_edges;
  rm.configs.conservativeResize(n, static_cast<Eigen::Index>(N));
  rm.tips.conservativeResize(3, static_cast<Eigen::Index>(N));
  rm.potential.resize(N);
  rm.node_free.resize(N);
  rm.node_box.resize(N);
  rm.reverse.resize(E);
  rm.length.resize(E);
  rm.duration.resize(E);
  rm.energy.resize(E);
  rm.joint_energy.resize(E * static_cast<size_t>(n));
  rm.energy_status.resize(E);
  rm.energy_simulated.resize(E, 1);
  rm.collision_free.resize(E);
  rm.hazard.resize(E);
  rm.swept.resize(E);
  rm.cost.resize(E);
  rm.link_swept.resize(E / 2 * static_cast<size_t>(n));
  size_t node = N0, edge = E0;
  for (auto& a : attachments_) {
    a->node = static_cast<NodeId>(node);
    a->first_edge = static_cast<EdgeId>(edge);
    const auto col = static_cast<Eigen::Index>(node);
    rm.configs.col(col) = a->q;
    rm.tips.col(col) = a->tip;
    rm.potential[node] = a->potential;
    rm.node_free[node] = a->node_free;
    rm.node_box[node] = a->box;
    std::copy(a->link_swept.begin(), a->link_swept.end(),
              rm.link_swept.begin() + static_cast<std::ptrdiff_t>(edge / 2 * n));
    for (size_t j = 0; j < a->neighbours.size(); ++j)
      for (int dir = 0; dir < 2; ++dir, ++edge) {
        const Attachment::Directed& d = dir == 0 ? a->out[j] : a->in[j];
        pairs.emplace_back(dir == 0 ? a->node : a->neighbours[j],
                           dir == 0 ? a->neighbours[j] : a->node);
        rm.reverse[edge] = static_cast<EdgeId>(edge ^ 1u);
        rm.length[edge] = d.length;
        rm.duration[edge] = d.duration;
        rm.energy[edge] = d.energy;
        std::copy(d.joint_energy.begin(), d.joint_energy.end(),
                  rm.joint_energy.begin() + static_cast<std::ptrdiff_t>(edge * n));
        rm.energy_status[edge] = d.status;
        rm.energy_simulated[edge] = 1;
        rm.collision_free[edge] = d.free;
        rm.hazard[edge] = d.hazard;
        rm.swept[edge] = d.swept;
        rm.cost[edge] = d.cost;
      }
    ++node;
  }
  rm.graph = DirectedGraph(static_cast<int>(N), pairs);
  index_.setExtras(rm, base_nodes_, base_edges_);
}

// --- Costs and planning ---------------------------------------------------------------------

bool MotionPlanner::setEdgeCosts(std::span<const EdgeCostChange> changes) noexcept {
  if (!planner_->acceptsEdgeCosts(changes)) return false;
  for (const EdgeCostChange& c : changes) roadmap_.cost[static_cast<size_t>(c.edge)] = c.cost;
  planner_->setEdgeCosts(changes);
  return true;
}

bool MotionPlanner::simulatePathEdges(const std::vector<NodeId>& path) {
  std::vector<EdgeId> edges;
  Roadmap& rm = roadmap_;
  const int n = rm.dof;
  for (size_t k = 1; k < path.size(); ++k) {
    const EdgeId e = rm.findEdge(path[k - 1], path[k]);
    const auto i = static_cast<size_t>(e);
    if (e < 0 || rm.energy_simulated[i] || !rm.collision_free[i]) continue;
    if (!lazy_ws_) lazy_ws_ = std::make_unique<EdgeWorkspace>(*sim_);
    const EdgeResult r =
        sim_->simulate(*lazy_ws_, rm.configs.col(path[k - 1]), rm.configs.col(path[k]));
    if (r.ok() && r.energy != 0.0) {
      lazy_worst_ = std::max(lazy_worst_, std::abs(r.energy - rm.energy[i]) / std::abs(r.energy));
      lazy_bound_ = std::max(lazy_bound_, rm.energy[i] / r.energy - 1.0);
    }
    rm.energy[i] = r.energy;
    rm.energy_status[i] = r.status;
    rm.duration[i] = r.duration;
    for (int j = 0; j < n; ++j)
      rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)] =
          r.ok() ? r.joint_energy[j] : kInf;
    rm.energy_simulated[i] = 1;
    edges.push_back(e);
    ++lazy_simulated_;
  }
  if (edges.empty()) return false;
  WorldUpdate ignored;
  reprice(edges, ignored);
  return true;
}

PlanStatus MotionPlanner::plan(std::vector<NodeId>& path, const SearchBudget& budget) {
  PlanStatus status = planner_->plan(budget, path);
  if (sim_ && sim_->simulation().evaluation == EnergyEvaluation::Lazy)
    while (status == PlanStatus::Found && simulatePathEdges(path))
      status = planner_->plan(budget, path);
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
    out.push_back(
        {e, path[k - 1], path[k], roadmap_.duration[i], roadmap_.energy[i], roadmap_.cost[i]});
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

}  // namespace armplan
