#pragma once
/// \file
/// Forward kinematics, geometric Jacobians and potential energy of a serial chain.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/workspace.hpp"

namespace armplan {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Computes all frames (world ← frame i, i = 0..n, frame 0 = base) and link COMs in world
/// coordinates for configuration q [rad|m]. Allocation-free.
ARMPLAN_API void forwardKinematics(const RobotModel& model, Workspace& ws,
                                   const Eigen::Ref<const Eigen::VectorXd>& q);

/// The frames only (ws.R, ws.o) of frames 0..`frames` (at most n) for configuration q, the
/// same values as forwardKinematics; the other frames and the COMs are left as they were.
/// For collision bounds that need the first links only. Allocation-free.
ARMPLAN_API void forwardFrames(const RobotModel& model, Workspace& ws,
                               const Eigen::Ref<const Eigen::VectorXd>& q, int frames);

/// Link inertias about their COMs in world axes (ws.inertia), after forwardKinematics.
ARMPLAN_API void worldInertias(const RobotModel& model, Workspace& ws);

/// World pose of DH frame i (0 = base, n = last link) after forwardKinematics.
[[nodiscard]] ARMPLAN_API Eigen::Isometry3d framePose(const Workspace& ws, int i);

/// World pose of the tool frame after forwardKinematics.
[[nodiscard]] ARMPLAN_API Eigen::Isometry3d tipPose(const RobotModel& model, const Workspace& ws);

/// Convenience: forward kinematics then tool pose.
[[nodiscard]] ARMPLAN_API Eigen::Isometry3d tipPose(const RobotModel& model, Workspace& ws,
                                                    const Eigen::Ref<const Eigen::VectorXd>& q);

/// Geometric Jacobian (rows: linear velocity [m/s], angular velocity [rad/s], world axes) of the
/// point `point` given in DH frame `frame` (0..n), after forwardKinematics. Joints beyond
/// `frame` get zero columns. `J` must be 6 x n.
ARMPLAN_API void pointJacobian(const RobotModel& model, const Workspace& ws, int frame,
                               const Eigen::Vector3d& point, Eigen::Ref<Matrix6Xd> J);

/// Jacobian of the tool-frame origin, after forwardKinematics.
ARMPLAN_API void tipJacobian(const RobotModel& model, const Workspace& ws, Eigen::Ref<Matrix6Xd> J);

/// Potential energy of the arm in the gravity field, -Σ m_i g·c_i [J], after forwardKinematics.
[[nodiscard]] ARMPLAN_API double potentialEnergy(const RobotModel& model, const Workspace& ws);

/// Convenience: forward kinematics then potential energy [J].
[[nodiscard]] ARMPLAN_API double potentialEnergy(const RobotModel& model, Workspace& ws,
                                                 const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace armplan
