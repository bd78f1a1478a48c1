#pragma once
// Shared by the roadmap tests: a planar 3-link arm, a cluttered world, the thesis motors.
#include <queue>
#include <string>
#include <vector>

#include "armplan/collision/world.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan::test {

inline Obstacle boxAt(const std::string& name, double x, double y, double sx, double sy) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::Box;
  o.shape.pose = Eigen::Translation3d(x, y, 0.0) * Eigen::Isometry3d::Identity();
  o.shape.size = Eigen::Vector3d(sx, sy, 1.0);
  return o;
}

inline World clutter() {
  World w;
  w.obstacles.push_back(boxAt("left", -0.8, 0.6, 0.3, 0.4));
  w.obstacles.push_back(boxAt("right", 0.9, 0.2, 0.2, 0.6));
  Obstacle tri;
  tri.name = "tri";
  tri.shape.kind = Shape::Kind::Prism;
  tri.shape.polygon = {{-0.2, 1.0}, {0.3, 1.0}, {0.05, 1.4}};
  tri.shape.height = 1.0;
  w.obstacles.push_back(tri);
  return w;
}

inline RobotModel planar3() {
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  for (auto& j : spec.joints) {
    j.limits.velocity = 3.0;  // short edges keep the energy tests quick
    j.limits.acceleration = 6.0;
  }
  return RobotModel(spec);
}

inline int reachable(const Roadmap& rm, NodeId from) {
  std::vector<char> seen(static_cast<size_t>(rm.numNodes()), 0);
  std::queue<NodeId> q;
  q.push(from);
  seen[static_cast<size_t>(from)] = 1;
  int count = 1;
  while (!q.empty()) {
    const NodeId u = q.front();
    q.pop();
    for (const Arc& a : rm.graph.successors(u))
      if (rm.collision_free[static_cast<size_t>(a.edge)] && !seen[static_cast<size_t>(a.node)]) {
        seen[static_cast<size_t>(a.node)] = 1;
        ++count;
        q.push(a.node);
      }
  }
  return count;
}

inline EdgeSimulator thesisSim(const RobotModel& arm,
                               EnergyEvaluation evaluation = EnergyEvaluation::Eager) {
  SimulationParams sp;
  sp.dt = 2e-3;
  sp.evaluation = evaluation;
  return EdgeSimulator(
      arm,
      std::vector<MotorParams>(static_cast<size_t>(arm.dof()), motorPreset(MotorPreset::Thesis)),
      {}, sp);
}

}  // namespace armplan::test
