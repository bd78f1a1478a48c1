// Embeds armplan: gravity torques of the PUMA 560 at its zero pose, then a small version of the
// default scenario planned and executed through the library API.
#include <armplan/robot/dynamics.hpp>
#include <armplan/robot/presets.hpp>
#include <armplan/scenario/executor.hpp>
#include <armplan/scenario/scenario.hpp>
#include <cmath>
#include <iostream>

int main() {
  const armplan::RobotModel model(armplan::puma560());
  armplan::Workspace ws(model);
  Eigen::VectorXd g(6);
  armplan::gravityTorques(model, ws, armplan::Puma560Poses::qz(), g);
  std::cout << "PUMA 560 gravity torques at qz [N m]: " << g.transpose() << "\n";
  if (std::abs(g[1] - 37.4837) > 1e-3) return 1;

  armplan::Scenario s = armplan::parseScenario(armplan::defaultScenarioYaml(), "default");
  s.roadmap.nodes = 60;
  const auto setup = armplan::prepare(s);
  const armplan::RunResult run = armplan::execute(s, *setup, armplan::PlannerKind::MPDStarLite);
  std::cout << "default scenario with 60 nodes: "
            << (run.reachedGoal() ? "reached goal" : "no path") << ", " << run.executed_path.size()
            << " nodes, " << run.energy << " J\n";
  return setup->roadmap.numNodes() == 62 ? 0 : 1;
}
