// World updates of a MotionPlanner: obstacle and hazard-zone changes and whole new worlds
// turned into the exact re-checks of the roadmap they need, then re-priced for the planner.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iterator>
#include <map>
#include <utility>

#include "../collision/voxel_blocks.hpp"
#include "../util/sorted_ids.hpp"
#include "armplan/collision/occupancy.hpp"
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

/// What a world update writes into the roadmap, restored unless the update commits: an update
/// that throws part-way (a simulation error, memory) leaves the roadmap as it was.
class RoadmapUndo {
 public:
  explicit RoadmapUndo(Roadmap& rm) : rm_(rm) {}
  RoadmapUndo(const RoadmapUndo&) = delete;
  RoadmapUndo& operator=(const RoadmapUndo&) = delete;
  ~RoadmapUndo() {
    if (committed_) return;
    if (flags_) {
      rm_.node_free.swap(node_free_);
      rm_.collision_free.swap(collision_free_);
    }
    const auto n = static_cast<size_t>(rm_.dof);
    for (size_t k = 0; k < edges_.size(); ++k) {
      const auto i = static_cast<size_t>(edges_[k]);
      const Saved& v = saved_[k];
      rm_.energy[i] = v.energy;
      rm_.energy_status[i] = v.status;
      rm_.energy_simulated[i] = v.simulated;
      rm_.duration[i] = v.duration;
      rm_.settle[i] = v.settle;
      rm_.hazard[i] = v.hazard;
      std::copy_n(joint_energy_.begin() + static_cast<std::ptrdiff_t>(k * n), n,
                  rm_.joint_energy.begin() + static_cast<std::ptrdiff_t>(i * n));
    }
  }
  /// Keeps the node and edge flags.
  void keepFlags() {
    node_free_ = rm_.node_free;
    collision_free_ = rm_.collision_free;
    flags_ = true;
  }
  /// Keeps the energies, durations and hazard multipliers of `edges`.
  void keepEdges(const std::vector<EdgeId>& edges) {
    const auto n = static_cast<size_t>(rm_.dof);
    saved_.reserve(saved_.size() + edges.size());
    edges_.reserve(edges_.size() + edges.size());
    joint_energy_.reserve(joint_energy_.size() + edges.size() * n);
    for (const EdgeId e : edges) {
      const auto i = static_cast<size_t>(e);
      saved_.push_back({rm_.energy[i], rm_.duration[i], rm_.settle[i], rm_.hazard[i],
                        rm_.energy_status[i], rm_.energy_simulated[i]});
      edges_.push_back(e);
      joint_energy_.insert(joint_energy_.end(),
                           rm_.joint_energy.begin() + static_cast<std::ptrdiff_t>(i * n),
                           rm_.joint_energy.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
    }
  }
  void commit() noexcept { committed_ = true; }

 private:
  struct Saved {
    double energy, duration, settle, hazard;
    EdgeStatus status;
    std::uint8_t simulated;
  };
  Roadmap& rm_;
  bool flags_ = false, committed_ = false;
  std::vector<std::uint8_t> node_free_, collision_free_;
  std::vector<EdgeId> edges_;
  std::vector<Saved> saved_;
  std::vector<double> joint_energy_;
};

}  // namespace

std::vector<EdgeCostChange> MotionPlanner::priceChanges(const std::vector<EdgeId>& edges) const {
  std::vector<EdgeCostChange> changes;
  for (EdgeId e : edges) {
    const double c = edgeCost(roadmap_, e, options_.costs, kappa_);
    const double old = roadmap_.cost[static_cast<size_t>(e)];
    if (c == old || (std::isinf(c) && std::isinf(old))) continue;
    changes.push_back({e, c});
  }
  return changes;
}

void MotionPlanner::applyCostChanges(std::span<const EdgeCostChange> changes) noexcept {
  for (const EdgeCostChange& c : changes) roadmap_.cost[static_cast<size_t>(c.edge)] = c.cost;
  // Roadmap costs are >= 0 and the planner's change log holds every edge: this cannot throw.
  planner_->setEdgeCosts(changes);
}

void MotionPlanner::reprice(const std::vector<EdgeId>& edges, WorldUpdate& u) {
  const std::vector<EdgeCostChange> changes = priceChanges(edges);
  u.cost_changed.reserve(u.cost_changed.size() + changes.size());
  for (const EdgeCostChange& c : changes) u.cost_changed.push_back(c.edge);
  applyCostChanges(changes);
}

void MotionPlanner::finish(WorldUpdate& u, double seconds) {
  u.seconds = seconds;
  ++pending_.world_updates;
  pending_.world_update_seconds += seconds;
  pending_.recheck_seconds += u.recheck_seconds;
  pending_.energy_seconds += u.energy_seconds;
}

WorldUpdate MotionPlanner::updateWorld(World next, std::vector<Obstacle> added, const Aabb& removed,
                                       const Aabb& zones) {
  const auto t0 = Clock::now();
  WorldUpdate u;
  Roadmap& rm = roadmap_;
  const double res = options_.roadmap.resolution;
  const int threads = options_.roadmap.threads;
  const bool obstacles = !added.empty() || !removed.empty();
  // Checkers first: they validate the new shapes and zones, so misuse throws before anything
  // changes.
  std::unique_ptr<CollisionChecker> full, only;
  Aabb added_region;
  for (const Obstacle& o : added) added_region.extend(shapeAabb(o.shape));
  if (!added.empty())
    only = std::make_unique<CollisionChecker>(model_, World{std::move(added), {}}, roadmap_checks_);
  if (!removed.empty() || (!zones.empty() && !obstacles))
    full = std::make_unique<CollisionChecker>(model_, next, roadmap_checks_);
  const auto t1 = Clock::now();
  RoadmapUndo undo(rm);  // all or nothing: restored if anything below throws
  if (obstacles) undo.keepFlags();
  // New shapes can only block; old shapes' regions can only free (see RecheckScope).
  RoadmapRecheck rc;
  // A re-check's lists are sorted lists of distinct ids.
  using detail::mergeSorted;
  auto pass = [&](RoadmapRecheck&& r) {
    mergeSorted(rc.nodes_checked, std::move(r.nodes_checked));
    mergeSorted(rc.nodes_changed, std::move(r.nodes_changed));
    mergeSorted(rc.edges_checked, std::move(r.edges_checked));
    mergeSorted(rc.edges_changed, std::move(r.edges_changed));
  };
  // Added shapes over their region, then the removed region in the whole new world.
  if (only)
    pass(recheckRegion(rm, *only, *index_, added_region, res, RecheckScope::Added, threads));
  if (full && !removed.empty())
    pass(recheckRegion(rm, *full, *index_, removed, res, RecheckScope::Removed, threads));
  u.recheck_seconds = since(t1);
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
    undo.keepEdges(to_simulate);
    fillEdgeEnergies(rm, *sim_, to_simulate, threads);
    u.energy_seconds = since(t2);
    u.energies_simulated = static_cast<int>(to_simulate.size());
  }
  std::vector<EdgeId> priced = rc.edges_changed;
  if (!zones.empty()) {  // hazard multipliers of the edges whose swept boxes meet the zones
    const auto t3 = Clock::now();
    std::vector<EdgeId> cand;
    index_->connections(zones, cand);
    for (size_t k = 0, m = cand.size(); k < m; ++k)
      cand.push_back(rm.reverse[static_cast<size_t>(cand[k])]);
    std::sort(cand.begin(), cand.end());
    undo.keepEdges(cand);
    updateHazards(rm, model_, roadmap_checks_.padding, next.hazards, cand, res, threads);
    u.recheck_seconds += since(t3);
    u.edges_checked += static_cast<int>(cand.size());
    mergeSorted(priced, std::move(cand));
  }
  reprice(priced, u);  // the last step that can throw, before it changes anything
  undo.commit();
  world_ = std::move(next);
  motion_checker_ = nullptr;  // zones and obstacles both change it
  // The roadmap checker of the new world: built here when something was removed, else
  // rebuilt when next needed (zones do not change it).
  if (obstacles) checker_ = removed.empty() ? nullptr : std::move(full);
  finish(u, since(t0));
  return u;
}

WorldUpdate MotionPlanner::addObstacle(Obstacle obstacle) {
  if (world_.findObstacle(obstacle.name))
    throw Error("an obstacle named '" + obstacle.name + "' exists already");
  World next = world_;
  next.obstacles.push_back(obstacle);
  return updateWorld(std::move(next), {std::move(obstacle)}, Aabb{}, Aabb{});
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
  return updateWorld(std::move(next), std::move(added), old, Aabb{});
}

WorldUpdate MotionPlanner::removeObstacle(const std::string& name) {
  const size_t k = findObstacleOrThrow(world_, name);
  World next = world_;
  const Aabb old = shapeAabb(next.obstacles[k].shape);
  next.obstacles.erase(next.obstacles.begin() + static_cast<std::ptrdiff_t>(k));
  return updateWorld(std::move(next), {}, old, Aabb{});
}

WorldUpdate MotionPlanner::addHazard(HazardZone zone) {
  for (const HazardZone& z : world_.hazards)
    if (z.name == zone.name) throw Error("a hazard zone named '" + zone.name + "' exists already");
  World next = world_;
  next.hazards.push_back(zone);
  return updateWorld(std::move(next), {}, Aabb{}, shapeAabb(zone.shape));
}

WorldUpdate MotionPlanner::removeHazard(const std::string& name) {
  const size_t k = findZone(world_, name);
  World next = world_;
  const Aabb region = shapeAabb(next.hazards[k].shape);
  next.hazards.erase(next.hazards.begin() + static_cast<std::ptrdiff_t>(k));
  return updateWorld(std::move(next), {}, Aabb{}, region);
}

WorldUpdate MotionPlanner::integrateScan(const std::string& name,
                                         const std::vector<Eigen::Vector3d>& points,
                                         const Eigen::Vector3d& origin, double max_range) {
  const auto t0 = Clock::now();
  const size_t k = findObstacleOrThrow(world_, name);
  const Shape& map = world_.obstacles[k].shape;
  if (map.kind != Shape::Kind::Occupancy)
    throw Error("integrateScan: obstacle '" + name + "' is not an occupancy map");
  // Returns from the robot's own base are not obstacles (the sensor sees the pedestal).
  ScanChange c =
      model_.baseShapes().empty()
          ? armplan::integrateScan(map, points, origin, max_range, options_.roadmap.threads)
          : armplan::integrateScan(map, withoutBaseReturns(model_, map, points), origin, max_range,
                                   options_.roadmap.threads);
  const int added_cells = static_cast<int>(c.added.size());
  const int removed_cells = static_cast<int>(c.removed.size());
  const Aabb removed =
      c.removed.empty() ? Aabb{} : shapeAabb(occupancyCells(map, std::move(c.removed)));
  World next = world_;
  next.obstacles[k].shape = std::move(c.map);
  // The added cells that some node's or edge's box meets (the others are beyond the arm's
  // reach: they block nothing and are not re-checked; they are in the map all the same), as
  // one added obstacle: the re-check bounds it block by block (RecheckScope::Added).
  Aabb reach;
  for (const Aabb& b : roadmap_.node_box) reach.extend(b);
  for (const Aabb& b : roadmap_.swept) reach.extend(b);
  const detail::CellWorldBox cellBox(map);
  std::erase_if(c.added, [&](const Eigen::Vector3d& v) { return !reach.overlaps(cellBox(v)); });
  std::vector<Obstacle> added;
  if (!c.added.empty())
    added.push_back({name + "#added", occupancyCells(next.obstacles[k].shape, std::move(c.added))});
  const double fusion = since(t0);
  WorldUpdate u = updateWorld(std::move(next), std::move(added), removed, Aabb{});
  u.voxels_added = added_cells;
  u.voxels_removed = removed_cells;
  u.scan_seconds = fusion;
  u.seconds += fusion;
  return u;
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
  return updateWorld(std::move(next), std::move(added), removed, zones);
}

}  // namespace armplan
