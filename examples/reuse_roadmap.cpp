// Builds a roadmap once and saves it; a second process (this program run again with `plan
// FILE`) loads it, checks that it was built for the same robot, motors and world, and plans.
#include <armplan/planning/motion_planner.hpp>
#include <armplan/roadmap/roadmap_io.hpp>
#include <armplan/robot/presets.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>

namespace {
using namespace armplan;

struct Cell {  // what both processes set up in code
  RobotModel arm{planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03)};
  World world;
  MotionPlannerOptions options;
  Cell() {
    Obstacle box{"box", {}};
    box.shape.pose.translation() = Eigen::Vector3d(0.8, 0.6, 0.0);
    box.shape.size = Eigen::Vector3d(0.15, 0.5, 1.0);
    world.obstacles.push_back(box);
    options.roadmap.nodes = 200;
  }
  std::unique_ptr<EdgeSimulator> motors() const {
    return std::make_unique<EdgeSimulator>(
        arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Geared)), ControllerParams{},
        SimulationParams{.dt = 2e-3, .electrical = ElectricalModel::Auto});
  }
  std::uint64_t hash() const {
    const auto sim = motors();
    return setupHash(arm, world, options.roadmap, sim.get());
  }
};
}  // namespace

int main(int argc, char** argv) {
  const Cell cell;
  if (argc == 3 && std::string(argv[1]) == "plan") {  // the second process
    Roadmap roadmap = loadRoadmap(argv[2], cell.hash());
    MotionPlanner planner(cell.arm, cell.motors(), cell.world, std::move(roadmap), 0, 1,
                          cell.options);
    const PlanResult plan = planner.plan();
    std::cout << "loaded " << planner.numNodes() << " nodes; path of " << plan.path.size()
              << " nodes, cost " << plan.cost << "\n";
    return plan.found() ? 0 : 1;
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("armplan_reuse_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directory(dir);
  const std::string file = (dir / "cell.roadmap").string();
  const MotionPlanner planner(cell.arm, cell.motors(), cell.world, Eigen::Vector3d(-2.0, 0.5, 0.3),
                              Eigen::Vector3d(-0.3, -0.6, 0.4), cell.options);
  saveRoadmap(planner.roadmap(), cell.hash(), file);
  std::cout << "built and saved " << planner.numNodes() << " nodes to " << file << "\n";
  const int rc = std::system(("'" + std::string(argv[0]) + "' plan '" + file + "'").c_str());
  std::filesystem::remove_all(dir);
  return rc == 0 ? 0 : 1;
}
