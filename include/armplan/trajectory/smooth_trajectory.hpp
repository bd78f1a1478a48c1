#pragma once
/// \file
/// A C²-smooth joint trajectory through waypoints: one quintic (Hermite) piece per segment,
/// given the position, velocity and acceleration at every waypoint and the time of each. With
/// zero velocity and acceleration at every waypoint and each segment lasting its quintic
/// duration, it is exactly the chain of rest-to-rest roadmap edges through those waypoints.
/// Thread safety: immutable once built; sample() from many threads.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "armplan/actuation/joint_reference.hpp"
#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

class ARMPLAN_API SmoothTrajectory final : public JointReference {
 public:
  SmoothTrajectory() = default;
  /// Pieces through the columns of `q` (dof × m, m >= 2) at `times` (m values, the first 0,
  /// strictly increasing [s]), with velocities `qd` and accelerations `qdd` there (dof × m).
  /// Throws armplan::Error for sizes that do not match, non-finite values or times that do not
  /// increase.
  SmoothTrajectory(Eigen::MatrixXd q, Eigen::MatrixXd qd, Eigen::MatrixXd qdd,
                   std::vector<double> times);

  /// The chain of rest-to-rest quintics through the columns of `waypoints`, each segment
  /// lasting quinticDuration(model, ·, ·, min_duration): the roadmap's edges as one reference.
  [[nodiscard]] static SmoothTrajectory restToRest(const RobotModel& model,
                                                   const Eigen::MatrixXd& waypoints,
                                                   double min_duration);

  /// The rest of this trajectory from t [s] (0 <= t < duration()), re-timed to start at 0:
  /// the same motion exactly (a quintic piece restricted to a sub-interval is the quintic of
  /// its end states there).
  [[nodiscard]] SmoothTrajectory tail(double t) const;

  [[nodiscard]] int dof() const override { return static_cast<int>(q_.rows()); }
  [[nodiscard]] double duration() const override { return times_.empty() ? 0.0 : times_.back(); }
  /// q [rad|m], q̇, q̈ at t [s] (the ends held outside [0, duration]). Allocates nothing.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
              Eigen::Ref<Eigen::VectorXd> qdd) const;
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const override {
    sample(t, q, qd, qdd);
  }
  void evaluateJoint(int j, double t, double& qd, double& qdd) const override;
  /// The interior waypoint times.
  [[nodiscard]] std::span<const double> breakpoints() const override;

  /// A bound on |q̇_j| over segment k from its coefficients [rad/s|m/s].
  [[nodiscard]] double velocityBound(int k, int j) const;
  [[nodiscard]] int segments() const { return static_cast<int>(times_.size()) - 1; }
  [[nodiscard]] const std::vector<double>& times() const { return times_; }  ///< [s]
  [[nodiscard]] const Eigen::MatrixXd& waypoints() const { return q_; }      ///< dof × m
  [[nodiscard]] const Eigen::MatrixXd& velocities() const { return qd_; }
  [[nodiscard]] const Eigen::MatrixXd& accelerations() const { return qdd_; }

 private:
  /// Segment of t and s = (t − t_k)/h_k in [0, 1].
  int locate(double t, double& s) const;
  Eigen::MatrixXd q_, qd_, qdd_;
  std::vector<double> times_;
  std::vector<double> coef_;  ///< segment k, joint j: 6 coefficients in s at (k·dof + j)·6
};

}  // namespace armplan
