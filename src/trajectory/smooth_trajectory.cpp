// Piecewise-quintic C² trajectories through waypoints (smooth_trajectory.hpp).
#include "armplan/trajectory/smooth_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"

namespace armplan {

SmoothTrajectory::SmoothTrajectory(Eigen::MatrixXd q, Eigen::MatrixXd qd, Eigen::MatrixXd qdd,
                                   std::vector<double> times)
    : q_(std::move(q)), qd_(std::move(qd)), qdd_(std::move(qdd)), times_(std::move(times)) {
  const auto m = static_cast<Eigen::Index>(times_.size());
  if (m < 2)
    throw Error("SmoothTrajectory: at least 2 waypoints expected, got " + std::to_string(m));
  if (q_.cols() != m || qd_.cols() != m || qdd_.cols() != m || qd_.rows() != q_.rows() ||
      qdd_.rows() != q_.rows() || q_.rows() < 1)
    throw Error("SmoothTrajectory: q, qd and qdd must be dof × " + std::to_string(m) +
                " (one column per time)");
  if (!q_.allFinite() || !qd_.allFinite() || !qdd_.allFinite())
    throw Error("SmoothTrajectory: waypoints, velocities and accelerations must be finite");
  if (times_.front() != 0.0) throw Error("SmoothTrajectory: the first time must be 0");
  for (size_t k = 1; k < times_.size(); ++k)
    if (!(std::isfinite(times_[k]) && times_[k] > times_[k - 1]))
      throw Error("SmoothTrajectory: times must increase strictly, got " +
                  std::to_string(times_[k - 1]) + " then " + std::to_string(times_[k]));
  const int n = dof();
  coef_.resize(static_cast<size_t>(segments()) * static_cast<size_t>(n) * 6);
  for (int k = 0; k < segments(); ++k) {
    const double h = times_[static_cast<size_t>(k) + 1] - times_[static_cast<size_t>(k)];
    for (int j = 0; j < n; ++j) {
      const double p0 = q_(j, k), v0 = qd_(j, k) * h, a0 = qdd_(j, k) * h * h;
      const double p1 = q_(j, k + 1), v1 = qd_(j, k + 1) * h, a1 = qdd_(j, k + 1) * h * h;
      const double d = p1 - p0;
      double* c =
          &coef_[(static_cast<size_t>(k) * static_cast<size_t>(n) + static_cast<size_t>(j)) * 6];
      c[0] = p0;
      c[1] = v0;
      c[2] = 0.5 * a0;
      c[3] = 10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
      c[4] = -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
      c[5] = 6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
    }
  }
}

SmoothTrajectory SmoothTrajectory::restToRest(const RobotModel& model,
                                              const Eigen::MatrixXd& waypoints,
                                              double min_duration) {
  const auto m = waypoints.cols();
  std::vector<double> times(static_cast<size_t>(m), 0.0);
  for (Eigen::Index k = 1; k < m; ++k)
    times[static_cast<size_t>(k)] =
        times[static_cast<size_t>(k) - 1] +
        quinticDuration(model, waypoints.col(k - 1), waypoints.col(k), min_duration);
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(waypoints.rows(), m);
  return {waypoints, zero, zero, std::move(times)};
}

int SmoothTrajectory::locate(double t, double& s) const {
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  int k = static_cast<int>(it - times_.begin()) - 1;
  k = std::clamp(k, 0, segments() - 1);
  const double t0 = times_[static_cast<size_t>(k)], t1 = times_[static_cast<size_t>(k) + 1];
  s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return k;
}

void SmoothTrajectory::sample(double t, Eigen::Ref<Eigen::VectorXd> q,
                              Eigen::Ref<Eigen::VectorXd> qd,
                              Eigen::Ref<Eigen::VectorXd> qdd) const {
  const int n = dof();
  if (t <= 0.0 || t >= duration()) {  // held ends
    const Eigen::Index end = t <= 0.0 ? 0 : q_.cols() - 1;
    q = q_.col(end);
    qd = t <= 0.0 ? qd_.col(0) : qd_.col(end);
    qdd = t <= 0.0 ? qdd_.col(0) : qdd_.col(end);
    if (t < 0.0 || t > duration()) qd.setZero(), qdd.setZero();
    return;
  }
  double s = 0.0;
  const int k = locate(t, s);
  const double h = times_[static_cast<size_t>(k) + 1] - times_[static_cast<size_t>(k)];
  for (int j = 0; j < n; ++j) {
    const double* c =
        &coef_[(static_cast<size_t>(k) * static_cast<size_t>(n) + static_cast<size_t>(j)) * 6];
    q[j] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    qd[j] = (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) / h;
    qdd[j] = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) / (h * h);
  }
}

void SmoothTrajectory::evaluateJoint(int j, double t, double& qd, double& qdd) const {
  if (t < 0.0 || t > duration()) {
    qd = qdd = 0.0;
    return;
  }
  double s = 0.0;
  const int k = locate(t, s);
  const double h = times_[static_cast<size_t>(k) + 1] - times_[static_cast<size_t>(k)];
  const double* c =
      &coef_[(static_cast<size_t>(k) * static_cast<size_t>(dof()) + static_cast<size_t>(j)) * 6];
  qd = (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) / h;
  qdd = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) / (h * h);
}

double SmoothTrajectory::velocityBound(int k, int j) const {
  const double h = times_[static_cast<size_t>(k) + 1] - times_[static_cast<size_t>(k)];
  const double* c =
      &coef_[(static_cast<size_t>(k) * static_cast<size_t>(dof()) + static_cast<size_t>(j)) * 6];
  // |Σ m·c_m·s^(m−1)| <= Σ m·|c_m| on s in [0, 1].
  double b = 0.0;
  for (int m = 1; m < 6; ++m) b += m * std::abs(c[m]);
  return b / h;
}

std::span<const double> SmoothTrajectory::breakpoints() const {
  if (times_.size() < 3) return {};
  return {times_.data() + 1, times_.size() - 2};
}

}  // namespace armplan
