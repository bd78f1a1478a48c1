// arm_plan: command-line front end. Until the scenario runner lands it prints the model summary
// and the dynamics of the default robot (the thesis's 3-link planar arm) at a sample pose.
#include <Eigen/Core>
#include <cstdio>
#include <exception>
#include <iostream>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"

int main(int argc, char** argv) {
  try {
    if (argc > 1 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
      std::cout << "usage: arm_plan\n  prints the default robot's model summary and dynamics\n";
      return 0;
    }
    const armplan::RobotModel model(armplan::planarArm({0.4, 0.3, 0.2}, {1.0, 0.8, 0.5}));
    armplan::Workspace ws(model);
    Eigen::VectorXd q(3), g(3);
    q << 0.3, -0.5, 0.8;
    Eigen::MatrixXd M(3, 3);
    armplan::massMatrix(model, ws, q, M);
    armplan::gravityTorques(model, ws, q, g);
    const Eigen::Isometry3d tip = armplan::tipPose(model, ws, q);
    std::cout << model.summary();
    const Eigen::IOFormat fmt(6, 0, ", ", "\n", "    [", "]");
    std::cout << "at q = [" << q.transpose() << "] rad:\n  tip position [m] = ["
              << tip.translation().transpose() << "]\n  potential energy [J] = "
              << armplan::potentialEnergy(model, ws) << "\n  gravity torque [N m] = ["
              << g.transpose() << "]\n  mass matrix [kg m^2] =\n"
              << M.format(fmt) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "arm_plan: error: " << e.what() << "\n";
    return 2;
  }
}
