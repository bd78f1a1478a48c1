#pragma once
// The identities every chain's dynamics satisfy, checked on random states (gtest assertions).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "random_robot.hpp"

namespace armplan::test {

inline Eigen::MatrixXd massMatrixOf(const RobotModel& model, Workspace& ws,
                                    const Eigen::VectorXd& q, bool armature = true) {
  Eigen::MatrixXd M(model.dof(), model.dof());
  massMatrix(model, ws, q, M, armature);
  return M;
}

// The identities every chain's dynamics satisfy, on 4 random states of `model`.
inline void checkChainProperties(const RobotModel& model, std::mt19937_64& rng, int& states) {
  const int n = model.dof();
  {
    Workspace ws(model);
    for (int s = 0; s < 4; ++s, ++states) {
      const Eigen::VectorXd q = randomVector(rng, n, 3.0), qd = randomVector(rng, n, 2.0),
                            qdd = randomVector(rng, n, 5.0);
      const Eigen::MatrixXd D = massMatrixOf(model, ws, q);
      const Eigen::MatrixXd D0 = massMatrixOf(model, ws, q, false);
      // Symmetric positive definite.
      EXPECT_LT((D - D.transpose()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(D).info(), Eigen::Success);
      // RNEA(q, q̇, q̈) = D q̈ + C q̇ + G + friction.
      Eigen::VectorXd tau(n), G(n), Cqd(n);
      inverseDynamics(model, ws, q, qd, qdd, tau);
      gravityTorques(model, ws, q, G);
      Eigen::MatrixXd C(n, n);
      coriolisMatrix(model, ws, q, qd, C);
      coriolisTorques(model, ws, q, qd, Cqd);
      Eigen::VectorXd fr(n);
      for (int i = 0; i < n; ++i)
        fr[i] = model.joint(i).viscous_friction * qd[i] +
                model.joint(i).coulomb_friction * std::tanh(qd[i] / model.spec().coulomb_epsilon);
      const double scale = 1.0 + tau.cwiseAbs().maxCoeff();
      EXPECT_LT((tau - (D * qdd + C * qd + G + fr)).cwiseAbs().maxCoeff(), 1e-10 * scale);
      EXPECT_LT((C * qd - Cqd).cwiseAbs().maxCoeff(), 1e-10 * scale);
      // Ḋ − 2C skew-symmetric, Ḋ by central differences along q̇.
      const double h = 1e-6;
      const Eigen::MatrixXd Ddot = (massMatrixOf(model, ws, q + h * qd, false) -
                                    massMatrixOf(model, ws, q - h * qd, false)) /
                                   (2 * h);
      const Eigen::MatrixXd N = Ddot - 2 * C;
      EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + D0.cwiseAbs().maxCoeff()));
      // Forward(inverse(q̈)) = q̈, by CRBA+Cholesky and by ABA.
      Eigen::VectorXd a1(n), a2(n);
      forwardDynamicsCRBA(model, ws, q, qd, tau, a1);
      forwardDynamicsABA(model, ws, q, qd, tau, a2);
      EXPECT_LT((a1 - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + qdd.cwiseAbs().maxCoeff()));
      EXPECT_LT((a2 - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + qdd.cwiseAbs().maxCoeff()));
      // Kinetic energy from link velocities = ½ q̇ᵀ D q̇ (D with armature).
      EXPECT_NEAR(kineticEnergy(model, ws, q, qd), 0.5 * qd.dot(D * qd),
                  1e-10 * (1.0 + qd.dot(D * qd)));
      // G = ∂PE/∂q (central differences of the potential energy).
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const double dpe =
            (potentialEnergy(model, ws, qp) - potentialEnergy(model, ws, qm)) / (2 * h);
        EXPECT_NEAR(G[j], dpe, 1e-6 * (1.0 + std::abs(G[j])));
      }
    }
  }
}

}  // namespace armplan::test
