// The synchronized rest-to-rest quintic reference of a roadmap edge and its duration.
#include "armplan/actuation/reference_profile.hpp"

#include <algorithm>
#include <cmath>

#include "../util/lane_kernel.hpp"
#include "armplan/error.hpp"

namespace armplan {

double quinticDuration(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
                       const Eigen::Ref<const Eigen::VectorXd>& q1, double min_duration) {
  checkSize(model, q0.size(), "quinticDuration: q0");
  checkSize(model, q1.size(), "quinticDuration: q1");
  double T = min_duration;
  for (int j = 0; j < model.dof(); ++j) {
    const JointLimits& lim = model.joint(j).limits;
    const double dq = std::abs(q1[j] - q0[j]);
    T = std::max(T, kQuinticPeakVelocity * dq / lim.velocity);
    T = std::max(T, std::sqrt(kQuinticPeakAcceleration * dq / lim.acceleration));
  }
  return T;
}

QuinticProfile::QuinticProfile(const Eigen::Ref<const Eigen::VectorXd>& q0,
                               const Eigen::Ref<const Eigen::VectorXd>& q1, double duration) {
  reset(q0, q1, duration);
}

void QuinticProfile::reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                           const Eigen::Ref<const Eigen::VectorXd>& q1, double duration) {
  if (q0.size() != q1.size())
    throw Error("QuinticProfile: expected q1 of size " + std::to_string(q0.size()) + ", got " +
                std::to_string(q1.size()));
  if (!std::isfinite(duration) || duration <= 0.0)
    throw Error("QuinticProfile: duration must be finite and > 0, got " + std::to_string(duration));
  q0_ = q0;
  goal_ = q1;
  dq_ = q1 - q0;
  duration_ = duration;
  inv_duration_ = 1.0 / duration;
  velocity_scale_ = 30.0 * inv_duration_;
  acceleration_scale_ = 60.0 * inv_duration_ * inv_duration_;
}

void QuinticProfile::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                              Eigen::Ref<Eigen::VectorXd> qd,
                              Eigen::Ref<Eigen::VectorXd> qdd) const {
  if (t >= duration_) {  // the goal exactly (q0 + (q1 − q0) may differ from q1 in the last bit)
    q = goal_;
    qd.setZero();
    qdd.setZero();
    return;
  }
  const double tau = std::clamp(t / duration_, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  const double s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  double sd = 0.0, sdd = 0.0;
  if (t > 0.0 && t < duration_) {
    sd = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / duration_;
    sdd = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (duration_ * duration_);
  }
  q = q0_ + s * dq_;
  qd = sd * dq_;
  qdd = sdd * dq_;
}

void QuinticProfile::evaluateJoint(int j, double t, double& qd, double& qdd) const {
  // q̇ = Δq/T·30s²(1−s)², q̈ = Δq/T²·60s(1−s)(1−2s), s = t/T.
  evaluateJointBatch(j, &t, 1, &qd, &qdd);
}

namespace {

/// q̇ = v·s²(1−s)² and q̈ = a·s(1−s)(1−2s) at s = clamp(t/T) for `count` times.
ARMPLAN_LANE_KERNEL void quinticRates(double v, double a, double inv_duration,
                                      const double* __restrict t, int count, double* __restrict qd,
                                      double* __restrict qdd) {
  for (int k = 0; k < count; ++k) {
    const double sn = std::clamp(t[k] * inv_duration, 0.0, 1.0), rest = 1.0 - sn;
    qd[k] = v * sn * sn * rest * rest;
    qdd[k] = a * sn * rest * (1.0 - 2.0 * sn);
  }
}

}  // namespace

void QuinticProfile::evaluateJointBatch(int j, const double* t, int count, double* qd,
                                        double* qdd) const {
  quinticRates(dq_[j] * velocity_scale_, dq_[j] * acceleration_scale_, inv_duration_, t, count, qd,
               qdd);
}

}  // namespace armplan
