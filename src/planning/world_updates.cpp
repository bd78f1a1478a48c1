// World updates of a MotionPlanner: obstacle and hazard-zone changes and whole new worlds
// turned into the exact re-checks of the roadmap they need, then re-priced for the planner.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_update.hpp"

namespace armplan {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool sameZone(const HazardZone& a, const HazardZone& b) {
  return a.name == b.name && a.multiplier == b.multiplier && a.forbidden == b.forbidden &&
         a.shape == b.shape;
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
            ? recheckRegion(rm, *only, *index_, added_region, res, RecheckScope::Added, threads)
            : recheckRegion(rm, *full, *index_, removed, res, RecheckScope::Removed, threads);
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
  index_->connections(region, cand);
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
    if (!k || !(world_.obstacles[*k].shape == o.shape)) {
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

}  // namespace armplan
