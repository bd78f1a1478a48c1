#pragma once
/// \file
/// Synchronized rest-to-rest quintic (minimum-jerk) reference between two configurations.
/// Thread safety: a QuinticProfile is immutable once set; evaluate() from many threads is safe,
/// reset() needs exclusive access.

#include <Eigen/Core>

#include "armplan/actuation/joint_reference.hpp"
#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

/// Peak |ṡ| of the minimum-jerk blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (at τ = ½).
inline constexpr double kQuinticPeakVelocity = 15.0 / 8.0;
/// Peak |s̈| of the same blend (at τ = ½ ∓ √3/6): 10/√3.
inline constexpr double kQuinticPeakAcceleration = 5.773502691896258;

/// Duration [s] of the synchronized quintic from q0 to q1 that respects every joint's velocity
/// and acceleration limit: T = max_j max(15/8·|Δq_j|/v_max_j, sqrt(10/√3·|Δq_j|/a_max_j)),
/// never below `min_duration`.
[[nodiscard]] ARMPLAN_API double quinticDuration(const RobotModel& model,
                                                 const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                 const Eigen::Ref<const Eigen::VectorXd>& q1,
                                                 double min_duration);

/// Rest-to-rest quintic q(t) = q0 + s(t/T)·(q1 − q0); holds q1 for t >= T and q0 for t <= 0.
/// Evaluation allocates nothing.
class ARMPLAN_API QuinticProfile final : public JointReference {
 public:
  QuinticProfile() = default;
  /// Throws armplan::Error if sizes differ or T is not finite and > 0.
  QuinticProfile(const Eigen::Ref<const Eigen::VectorXd>& q0,
                 const Eigen::Ref<const Eigen::VectorXd>& q1, double duration);

  /// Re-targets the profile in place (no allocation once sized).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
             const Eigen::Ref<const Eigen::VectorXd>& q1, double duration);

  /// Position [rad|m], velocity and acceleration of the reference at time t [s].
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const override;
  /// Joint j's velocity and acceleration at t, in closed form.
  void evaluateJoint(int j, double t, double& qd, double& qdd) const override;
  void evaluateJointBatch(int j, const double* t, int count, double* qd,
                          double* qdd) const override;

  [[nodiscard]] int dof() const override { return static_cast<int>(q0_.size()); }
  [[nodiscard]] double duration() const override { return duration_; }
  [[nodiscard]] const Eigen::VectorXd& start() const { return q0_; }
  [[nodiscard]] const Eigen::VectorXd& goal() const { return goal_; }

 private:
  Eigen::VectorXd q0_, dq_, goal_;
  double duration_ = 1.0;
  double inv_duration_ = 1.0, velocity_scale_ = 30.0,
         acceleration_scale_ = 60.0;  // 1/T, 30/T, 60/T²
};

}  // namespace armplan
