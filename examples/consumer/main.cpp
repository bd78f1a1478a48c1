// Embeds armplan: gravity torques of the PUMA 560 at its zero pose.
#include <armplan/robot/dynamics.hpp>
#include <armplan/robot/presets.hpp>
#include <cmath>
#include <iostream>

int main() {
  const armplan::RobotModel model(armplan::puma560());
  armplan::Workspace ws(model);
  Eigen::VectorXd g(6);
  armplan::gravityTorques(model, ws, armplan::Puma560Poses::qz(), g);
  std::cout << "PUMA 560 gravity torques at qz [N m]: " << g.transpose() << "\n";
  return std::abs(g[1] - 37.4837) < 1e-3 ? 0 : 1;
}
