#pragma once
/// \file
/// Reusable scratch memory for the kinematics and dynamics algorithms of one RobotModel.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

/// Per-thread scratch memory (Pinocchio's Data). Sized once for a model; every algorithm that
/// takes a Workspace performs no heap allocation. Not thread-safe: use one per thread.
struct ARMPLAN_API Workspace {
  explicit Workspace(const RobotModel& model);

  int n = 0;
  // Frames 0..n in world coordinates (frame 0 = base): rotation and origin.
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> o;
  std::vector<Eigen::Vector3d> vo;  ///< frame-origin velocities (kineticEnergy, coriolisMatrix)
  // Per link i (0-based, link i is rigid in frame i+1): COM and inertia about it, world axes.
  std::vector<Eigen::Vector3d> com;
  std::vector<Eigen::Matrix3d> inertia;
  // Newton-Euler recursion: angular velocity/acceleration, origin acceleration, force, moment.
  std::vector<Eigen::Vector3d> w, dw, a, f, m;
  // Link velocities (angular, COM linear) for energy and Coriolis matrix.
  std::vector<Eigen::Vector3d> vc;
  // Composite rigid bodies (CRBA).
  std::vector<double> cmass;
  std::vector<Eigen::Vector3d> ccom;
  std::vector<Eigen::Matrix3d> cinertia;
  // Spatial quantities in world coordinates (ABA; CRBA reuses S and U for axes and forces).
  std::vector<Eigen::Matrix<double, 6, 6>> IA;
  std::vector<Eigen::Matrix<double, 6, 1>> S, v6, c6, pA, U, a6;
  std::vector<double> Dinv, u;
  // Jacobian columns per link COM (Coriolis matrix), 6 x n each.
  Eigen::MatrixXd Jl, Jdl;
  Eigen::Matrix<double, 3, Eigen::Dynamic> T3;
  Eigen::MatrixXd M;
  Eigen::VectorXd h, zero;
};

}  // namespace armplan
