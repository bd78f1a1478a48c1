// Inverse kinematics of a tip position by damped least squares with restarts.
#include "armplan/robot/inverse_kinematics.hpp"

#include <Eigen/Cholesky>
#include <limits>
#include <random>

#include "armplan/robot/kinematics.hpp"

namespace armplan {

std::optional<Eigen::VectorXd> inverseKinematics(const CollisionChecker& checker,
                                                 const Eigen::Vector3d& target,
                                                 const Eigen::Ref<const Eigen::VectorXd>& reference,
                                                 const IkOptions& o) {
  const RobotModel& model = checker.model();
  const int n = model.dof();
  checkSize(model, reference.size(), "inverseKinematics: reference");
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  CollisionWorkspace cws(checker);
  Workspace& ws = cws.robot;
  Matrix6Xd J(6, n);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::optional<Eigen::VectorXd> best;
  double best_dist = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= o.seeds; ++s) {
    Eigen::VectorXd q = reference.cwiseMax(lo).cwiseMin(hi);
    if (s > 0)
      for (int j = 0; j < n; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
    bool converged = false;
    for (int it = 0; it < o.iterations; ++it) {
      forwardKinematics(model, ws, q);
      const Eigen::Vector3d err = target - tipPose(model, ws).translation();
      if (err.norm() < o.tolerance) {
        converged = true;
        break;
      }
      tipJacobian(model, ws, J);
      const Eigen::Matrix<double, 3, Eigen::Dynamic> Jv = J.topRows<3>();
      const Eigen::Matrix3d A =
          Jv * Jv.transpose() + o.damping * o.damping * Eigen::Matrix3d::Identity();
      Eigen::VectorXd dq = Jv.transpose() * A.ldlt().solve(err);
      const double step = dq.norm();
      if (step > 0.3) dq *= 0.3 / step;
      q = (q + dq).cwiseMax(lo).cwiseMin(hi);
    }
    if (!converged || !checker.isValid(cws, q)) continue;
    const double d = (q - reference).norm();
    if (d < best_dist) {
      best_dist = d;
      best = q;
    }
  }
  return best;
}

}  // namespace armplan
