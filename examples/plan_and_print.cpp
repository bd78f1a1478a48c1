// Plans the energy-optimal motion of a planar 3-link arm around a box, all set up in code, and
// prints the path with each edge's duration and electrical energy.
#include <armplan/actuation/dc_motor.hpp>
#include <armplan/planning/motion_planner.hpp>
#include <armplan/robot/presets.hpp>
#include <iostream>
#include <memory>

int main() {
  using namespace armplan;
  // The arm: three links in the vertical plane, joint limits ±π, 3 rad/s, 6 rad/s².
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  for (JointSpec& j : spec.joints) {
    j.limits.velocity = 3.0;
    j.limits.acceleration = 6.0;
  }
  const RobotModel arm(spec);
  // A geared DC motor at every joint; edges are simulated with RK4 at 2 ms (quasi-static current
  // where the motors' electrical time constant is shorter than a stable step).
  SimulationParams integration;
  integration.dt = 2e-3;
  integration.electrical = ElectricalModel::Auto;
  auto sim = std::make_unique<EdgeSimulator>(
      arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Geared)), ControllerParams{},
      integration);
  // The world: one box in the arm's plane.
  World world;
  Obstacle box{"box", {}};
  box.shape.kind = Shape::Kind::Box;
  box.shape.pose.translation() = Eigen::Vector3d(0.8, 0.6, 0.0);
  box.shape.size = Eigen::Vector3d(0.15, 0.5, 1.0);
  world.obstacles.push_back(box);

  MotionPlannerOptions options;
  options.roadmap.nodes = 150;
  MotionPlanner planner(arm, std::move(sim), world, Eigen::Vector3d(-2.0, 0.5, 0.3),
                        Eigen::Vector3d(-0.3, -0.6, 0.4), options);
  const PlanResult plan = planner.plan();
  if (!plan.found()) {
    std::cout << "no path\n";
    return 1;
  }
  double total = 0.0;
  std::cout << "path over " << plan.path.size() << " nodes of " << planner.numNodes() << ":\n";
  for (const PathEdge& e : planner.pathEdges(plan.path)) {
    std::cout << "  " << e.from << " -> " << e.to << ": " << e.duration << " s, " << e.energy
              << " J\n";
    total += e.energy;
  }
  std::cout << "energy " << total << " J (planner cost " << plan.cost << ")\n";
  return total > 0.0 ? 0 : 1;
}
