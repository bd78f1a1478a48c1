// Checks the build contract between this program and the armplan library it links: the same
// version and the same size and alignment of every public type, whatever flags the program was
// compiled with (-march=native, another compiler, a shared library). Then it uses the library
// across that boundary: the PUMA 560's gravity torques against their published value, and the
// default scenario, smaller, planned and executed (objects made on one side, freed on the other).
#include <armplan/armplan.hpp>
#include <cmath>
#include <iostream>

int main() {
  using namespace armplan;
  std::cout << "armplan " << libraryVersion() << " (headers " << ARMPLAN_VERSION_STRING << "), "
            << programTypeLayouts().size() << " public types\n";
  const std::vector<std::string> mismatches = abiMismatches();
  for (const std::string& m : mismatches) std::cerr << "ABI mismatch: " << m << "\n";
  if (!mismatches.empty()) return 1;

  const RobotModel model(puma560());
  Workspace ws(model);
  Eigen::VectorXd g(6);
  gravityTorques(model, ws, Puma560Poses::qz(), g);
  std::cout << "PUMA 560 gravity torques at qz [N m]: " << g.transpose() << "\n";
  if (std::abs(g[1] - 37.4837) > 1e-3) return 1;

  Scenario s = parseScenario(defaultScenarioYaml(), "default");
  s.roadmap.nodes = 60;
  const std::unique_ptr<Setup> setup = prepare(s);
  const RunResult run = execute(s, *setup, PlannerKind::MPDStarLite);
  std::cout << "default scenario with 60 nodes: "
            << (run.reachedGoal() ? "reached goal" : "no path") << ", " << run.executed_path.size()
            << " nodes, " << run.energy << " J\n";
  return run.reachedGoal() && setup->roadmap.numNodes() == 62 ? 0 : 1;
}
