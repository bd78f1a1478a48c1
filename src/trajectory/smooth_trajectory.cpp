// Piecewise-quintic C² trajectories through waypoints (smooth_trajectory.hpp).
#include "armplan/trajectory/smooth_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "quintic_hermite.hpp"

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
    for (int j = 0; j < n; ++j)
      detail::quinticHermite(
          q_(j, k), qd_(j, k), qdd_(j, k), q_(j, k + 1), qd_(j, k + 1), qdd_(j, k + 1), h,
          &coef_[(static_cast<size_t>(k) * static_cast<size_t>(n) + static_cast<size_t>(j)) * 6]);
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

SmoothTrajectory SmoothTrajectory::tail(double t) const {
  if (!(t >= 0.0 && t < duration()))
    throw Error("SmoothTrajectory::tail: t = " + std::to_string(t) + " s is outside [0, " +
                std::to_string(duration()) + ")");
  double s = 0.0;
  const int k = locate(t, s);
  const int first = s < 1.0 ? k : k + 1;  // the segment that holds t
  const auto m = static_cast<Eigen::Index>(segments() - first + 1);
  Eigen::MatrixXd q(dof(), m), qd(dof(), m), qdd(dof(), m);
  std::vector<double> times{0.0};
  Eigen::VectorXd a(dof()), b(dof()), c(dof());
  sample(t, a, b, c);
  q.col(0) = a, qd.col(0) = b, qdd.col(0) = c;
  for (Eigen::Index i = 1; i < m; ++i) {
    const auto w = static_cast<Eigen::Index>(first) + i;
    q.col(i) = q_.col(w), qd.col(i) = qd_.col(w), qdd.col(i) = qdd_.col(w);
    times.push_back(times_[static_cast<size_t>(w)] - t);
  }
  return {std::move(q), std::move(qd), std::move(qdd), std::move(times)};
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
  for (int j = 0; j < n; ++j)
    detail::quinticAt(
        &coef_[(static_cast<size_t>(k) * static_cast<size_t>(n) + static_cast<size_t>(j)) * 6], s,
        h, q[j], qd[j], qdd[j]);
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
  double q = 0.0;
  detail::quinticAt(c, s, h, q, qd, qdd);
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
