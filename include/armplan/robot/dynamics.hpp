#pragma once
/// \file
/// Rigid-body dynamics of a serial chain:
///   (D(q) + diag(armature)) q̈ + C(q,q̇) q̇ + G(q) + F_v q̇ + F_s tanh(q̇/ε) = τ
/// RNEA (O(n)), CRBA (O(n²)), ABA (O(n)); all allocation-free with a Workspace.
/// Thread safety: the functions read an immutable RobotModel and write only the Workspace and
/// outputs they are given: one Workspace per thread.

#include <Eigen/Core>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/workspace.hpp"

namespace armplan {

/// Which terms inverseDynamics includes.
struct ARMPLAN_API DynamicsTerms {
  bool gravity = true;   ///< G(q)
  bool friction = true;  ///< F_v q̇ + F_s tanh(q̇/ε)
  bool armature = true;  ///< diag(armature) q̈
};

/// RNEA: joint torques/forces τ [N·m|N] for (q, q̇, q̈). Also leaves forward kinematics in `ws`.
ARMPLAN_API void inverseDynamics(const RobotModel& model, Workspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                 Eigen::Ref<Eigen::VectorXd> tau, const DynamicsTerms& terms = {});

/// CRBA: joint-space mass matrix D(q) [kg·m²], plus diag(armature) if `with_armature`.
ARMPLAN_API void massMatrix(const RobotModel& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> M, bool with_armature = true);

/// Gravity torques G(q) [N·m|N].
ARMPLAN_API void gravityTorques(const RobotModel& model, Workspace& ws,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                Eigen::Ref<Eigen::VectorXd> g);

/// Coriolis and centrifugal torques C(q,q̇)q̇ [N·m|N].
ARMPLAN_API void coriolisTorques(const RobotModel& model, Workspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 Eigen::Ref<Eigen::VectorXd> c);

/// A Coriolis matrix C(q,q̇), n x n: C·q̇ is the Coriolis and centrifugal torque and Ḋ − 2C is
/// skew-symmetric (C + Cᵀ = Ḋ). It is the factorization C = Σ m·Jvᵀ·J̇v + Jωᵀ·I·J̇ω +
/// Jωᵀ·[ω]×·I·Jω, not the Christoffel-symbol matrix: the two can differ entry by entry while
/// giving the same C·q̇.
ARMPLAN_API void coriolisMatrix(const RobotModel& model, Workspace& ws,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                Eigen::Ref<Eigen::MatrixXd> C);

/// Forward dynamics q̈ [rad/s²|m/s²] for torques τ, friction and armature included, by
/// RNEA (bias torques) + CRBA + Cholesky.
ARMPLAN_API void forwardDynamicsCRBA(const RobotModel& model, Workspace& ws,
                                     const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                                     Eigen::Ref<Eigen::VectorXd> qdd);

/// Forward dynamics q̈ [rad/s²|m/s²] for torques τ, friction and armature included, by
/// Featherstone's articulated-body algorithm in ground coordinates (O(n); the CRBA path's
/// oracle in the tests).
ARMPLAN_API void forwardDynamicsABA(const RobotModel& model, Workspace& ws,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    const Eigen::Ref<const Eigen::VectorXd>& tau,
                                    Eigen::Ref<Eigen::VectorXd> qdd);

/// Forward dynamics q̈ [rad/s²|m/s²]: the faster of the two methods for serial arms of 3..7
/// DoF on the benchmark (README), which is forwardDynamicsCRBA since the scalar CRBA/RNEA
/// rewrite (ABA's 6x6 articulated inertias cost more than an O(n³) solve at these sizes).
ARMPLAN_API void forwardDynamics(const RobotModel& model, Workspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& tau,
                                 Eigen::Ref<Eigen::VectorXd> qdd);

/// Kinetic energy ½ Σ (m v_c² + ωᵀIω) + ½ Σ armature q̇² [J], from link velocities.
[[nodiscard]] ARMPLAN_API double kineticEnergy(const RobotModel& model, Workspace& ws,
                                               const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& qd);

}  // namespace armplan
