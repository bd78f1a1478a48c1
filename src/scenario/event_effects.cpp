// Scenario events' effects: on a World (applyEffect, eventShape) and on a MotionPlanner
// (applyEvent).
#include "armplan/collision/occupancy.hpp"
#include "armplan/error.hpp"
#include "armplan/scenario/executor.hpp"

namespace armplan {

void applyEffect(World& w, const EventEffect& e) {
  auto find = [&]() -> Obstacle& {
    const auto i = w.findObstacle(e.target);
    if (!i) throw Error("event: no obstacle named '" + e.target + "'");
    return w.obstacles[*i];
  };
  switch (e.kind) {
    case EventEffect::Kind::AddObstacle:
      w.obstacles.push_back(e.obstacle);
      break;
    case EventEffect::Kind::MoveObstacle: {
      Obstacle& o = find();
      if (e.xyz) o.shape.pose.translation() = *e.xyz;
      if (e.rotation) o.shape.pose.linear() = *e.rotation;
      break;
    }
    case EventEffect::Kind::ResizeObstacle: {
      Shape& sh = find().shape;
      if (e.scale) {
        sh.size *= *e.scale;
        sh.radius *= *e.scale;
        sh.length *= *e.scale;
        sh.height *= *e.scale;
        Eigen::Vector2d c = Eigen::Vector2d::Zero();  // scale polygons about their centroid
        for (const auto& v : sh.polygon) c += v;
        if (!sh.polygon.empty()) c /= static_cast<double>(sh.polygon.size());
        for (auto& v : sh.polygon) v = c + (v - c) * *e.scale;
        Eigen::Vector3d mc = Eigen::Vector3d::Zero();
        for (const auto& v : sh.vertices) mc += v;
        if (!sh.vertices.empty()) mc /= static_cast<double>(sh.vertices.size());
        for (auto& v : sh.vertices) v = mc + (v - mc) * *e.scale;
      }
      if (e.size) sh.size = *e.size;
      if (e.radius) sh.radius = *e.radius;
      if (e.length) sh.length = *e.length;
      if (e.height) sh.height = *e.height;
      validateShape(sh, "resized obstacle '" + e.target + "'");
      break;
    }
    case EventEffect::Kind::RemoveObstacle: {
      const auto i = w.findObstacle(e.target);
      if (!i) throw Error("event: no obstacle named '" + e.target + "'");
      w.obstacles.erase(w.obstacles.begin() + static_cast<std::ptrdiff_t>(*i));
      break;
    }
    case EventEffect::Kind::AddHazard:
      w.hazards.push_back(e.hazard);
      break;
    case EventEffect::Kind::SenseCloud: {
      Obstacle& o = find();
      if (o.shape.kind != Shape::Kind::Occupancy)
        throw Error("event: obstacle '" + e.target + "' is not an occupancy map");
      o.shape = integrateScan(o.shape, e.points, e.origin, e.max_range).map;
      break;
    }
  }
}

Shape eventShape(const World& before, const EventEffect& e) {
  switch (e.kind) {
    case EventEffect::Kind::AddObstacle:
      return e.obstacle.shape;
    case EventEffect::Kind::AddHazard:
      return e.hazard.shape;
    case EventEffect::Kind::RemoveObstacle: {
      const auto i = before.findObstacle(e.target);
      if (!i) throw Error("event: no obstacle named '" + e.target + "'");
      return before.obstacles[*i].shape;
    }
    case EventEffect::Kind::SenseCloud: {
      // What the scan sees: the cells of its returns within range, on the map's grid.
      const auto i = before.findObstacle(e.target);
      if (!i) throw Error("event: no obstacle named '" + e.target + "'");
      const Shape& map = before.obstacles[*i].shape;
      std::vector<Eigen::Vector3d> seen;
      const Eigen::Isometry3d to_map = map.pose.inverse();
      for (const Eigen::Vector3d& p : e.points)
        if ((p - e.origin).norm() <= e.max_range) seen.push_back(to_map * p);
      return occupancyFromPoints(seen, map.voxel_size, map.pose);
    }
    default: {
      World after = before;
      applyEffect(after, e);
      return after.obstacles[*after.findObstacle(e.target)].shape;
    }
  }
}

WorldUpdate applyEvent(MotionPlanner& planner, const EventEffect& e) {
  switch (e.kind) {
    case EventEffect::Kind::AddObstacle:
      return planner.addObstacle(e.obstacle);
    case EventEffect::Kind::AddHazard:
      return planner.addHazard(e.hazard);
    case EventEffect::Kind::RemoveObstacle:
      return planner.removeObstacle(e.target);
    case EventEffect::Kind::SenseCloud:
      return planner.integrateScan(e.target, e.points, e.origin, e.max_range);
    case EventEffect::Kind::MoveObstacle:
    case EventEffect::Kind::ResizeObstacle:
      break;
  }
  World w = planner.world();
  applyEffect(w, e);
  return planner.reshapeObstacle(e.target, w.obstacles[*w.findObstacle(e.target)].shape);
}

}  // namespace armplan
