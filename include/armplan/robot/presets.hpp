#pragma once
/// \file
/// Ready-made robot descriptions: the thesis's planar arms, PUMA 560, UR5e, a generic 7-DoF arm.
/// Thread safety: the functions return new values and share no state.

#include <vector>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

/// Planar arm in the vertical x-y plane (gravity (0, -9.81, 0)), all revolute about z, standard
/// DH a_i = length_i, α = d = 0. Links are the default solid cylinders of `radius` [m].
/// Joint limits ±π, velocity 1 rad/s, acceleration 2 rad/s².
[[nodiscard]] ARMPLAN_API RobotSpec planarArm(const std::vector<double>& lengths,
                                              const std::vector<double>& masses,
                                              double radius = 0.02);

/// PUMA 560 with the published parameters (Corke & Armstrong-Hélouvry 1994, Robotics Toolbox
/// `Puma560`): DH, link masses/COM/inertias, joint limits, armature G²·J_m, viscous friction
/// G²·B and Coulomb friction |G|·(Tc⁺ − Tc⁻)/2 reflected to the joint. Gravity (0, 0, -9.81).
[[nodiscard]] ARMPLAN_API RobotSpec puma560();

/// Named PUMA 560 poses (radians): qz, qr, qs, qn.
struct ARMPLAN_API Puma560Poses {
  static Eigen::VectorXd qz();
  static Eigen::VectorXd qr();
  static Eigen::VectorXd qs();
  static Eigen::VectorXd qn();
};

/// A generic 7-DoF anthropomorphic arm (spherical shoulder, elbow, spherical wrist) with
/// cylinder links, about 20 kg in all. Gravity (0, 0, -9.81).
[[nodiscard]] ARMPLAN_API RobotSpec generic7Dof();

/// Universal Robots UR5e: the manufacturer's published standard DH rows, link masses and centres
/// of mass; inertias of uniform solid cylinders of each link (none are published with them);
/// joint ranges ±2π (elbow ±π), 180°/s, efforts 150/150/150/28/28/28 N·m. Joint names as in
/// Universal Robots' URDF. Capsule links. Gravity (0, 0, -9.81).
[[nodiscard]] ARMPLAN_API RobotSpec ur5e();

}  // namespace armplan
