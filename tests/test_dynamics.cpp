// Dynamics against closed forms, finite differences and identities (RNEA, CRBA, forward dynamics).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../src/robot/dynamics_batch.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "chain_properties.hpp"
#include "random_robot.hpp"

using namespace armplan;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

double cylI(double m, double r, double L) {
  return m * (3 * r * r + L * L) / 12.0;
}

MatrixXd massOf(const RobotModel& model, Workspace& ws, const VectorXd& q, bool armature = true) {
  MatrixXd M(model.dof(), model.dof());
  massMatrix(model, ws, q, M, armature);
  return M;
}

}  // namespace

// Textbook (Spong) two-link planar arm, COMs at mid-link, gravity along -y.
TEST(Dynamics, TwoLinkClosedForm) {
  const double l1 = 0.7, l2 = 0.5, m1 = 1.3, m2 = 0.9, r = 0.03, g = 9.81;
  const RobotModel model(planarArm({l1, l2}, {m1, m2}, r));
  Workspace ws(model);
  const double c1 = l1 / 2, c2 = l2 / 2, I1 = cylI(m1, r, l1), I2 = cylI(m2, r, l2);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 200; ++k) {
    const VectorXd q = test::randomVector(rng, 2, 3.0), qd = test::randomVector(rng, 2, 2.0);
    const double cs2 = std::cos(q[1]);
    MatrixXd D(2, 2);
    D(0, 0) = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * cs2) + I1 + I2;
    D(0, 1) = D(1, 0) = m2 * (c2 * c2 + l1 * c2 * cs2) + I2;
    D(1, 1) = m2 * c2 * c2 + I2;
    const double h = -m2 * l1 * c2 * std::sin(q[1]);
    MatrixXd C(2, 2);
    C << h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0;
    VectorXd G(2);
    G << (m1 * c1 + m2 * l1) * g * std::cos(q[0]) + m2 * c2 * g * std::cos(q[0] + q[1]),
        m2 * c2 * g * std::cos(q[0] + q[1]);
    EXPECT_LT((massOf(model, ws, q) - D).cwiseAbs().maxCoeff(), 1e-12);
    VectorXd v(2);
    gravityTorques(model, ws, q, v);
    EXPECT_LT((v - G).cwiseAbs().maxCoeff(), 1e-12);
    coriolisTorques(model, ws, q, qd, v);
    EXPECT_LT((v - C * qd).cwiseAbs().maxCoeff(), 1e-12);
    MatrixXd Cm(2, 2);
    coriolisMatrix(model, ws, q, qd, Cm);
    EXPECT_LT((Cm - C).cwiseAbs().maxCoeff(), 1e-12);  // Spong's C is the Christoffel one
  }
}

// Three-link planar D(θ), derived by hand from D = Σ m_i J_vciᵀJ_vci + I_i J_ωiᵀJ_ωi with the
// link COMs at ℓ_i/2 (thesis eqs. B-6..B-16, with J3's cosines and link 3's own terms).
TEST(Dynamics, ThreeLinkClosedFormMassMatrix) {
  const double l1 = 0.4, l2 = 0.3, l3 = 0.25, m1 = 1.1, m2 = 0.8, m3 = 0.6, r = 0.02;
  const RobotModel model(planarArm({l1, l2, l3}, {m1, m2, m3}, r));
  Workspace ws(model);
  const double c1 = l1 / 2, c2 = l2 / 2, c3 = l3 / 2;
  const double I1 = cylI(m1, r, l1), I2 = cylI(m2, r, l2), I3 = cylI(m3, r, l3);
  std::mt19937_64 rng(11);
  for (int k = 0; k < 200; ++k) {
    const VectorXd q = test::randomVector(rng, 3, 3.0);
    const double k2 = std::cos(q[1]), k3 = std::cos(q[2]), k23 = std::cos(q[1] + q[2]);
    MatrixXd D(3, 3);
    D(0, 0) = I1 + I2 + I3 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * k2) +
              m3 * (l1 * l1 + l2 * l2 + c3 * c3 + 2 * l1 * l2 * k2 + 2 * l1 * c3 * k23 +
                    2 * l2 * c3 * k3);
    D(0, 1) = I2 + I3 + m2 * (c2 * c2 + l1 * c2 * k2) +
              m3 * (l2 * l2 + c3 * c3 + l1 * l2 * k2 + l1 * c3 * k23 + 2 * l2 * c3 * k3);
    D(0, 2) = I3 + m3 * (c3 * c3 + l1 * c3 * k23 + l2 * c3 * k3);
    D(1, 1) = I2 + I3 + m2 * c2 * c2 + m3 * (l2 * l2 + c3 * c3 + 2 * l2 * c3 * k3);
    D(1, 2) = I3 + m3 * (c3 * c3 + l2 * c3 * k3);
    D(2, 2) = I3 + m3 * c3 * c3;
    D(1, 0) = D(0, 1);
    D(2, 0) = D(0, 2);
    D(2, 1) = D(1, 2);
    EXPECT_LT((massOf(model, ws, q) - D).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Properties on seeded random chains (revolute and prismatic, friction, armature, payloads).
// 300 random chains of 1 to 7 joints from `make`, 4 states each.
template <class Make>
void sweepChains(std::uint64_t seed, Make make) {
  std::mt19937_64 rng(seed);
  int states = 0;
  for (int trial = 0; trial < 300; ++trial)
    test::checkChainProperties(RobotModel(make(rng, 1 + trial % 7)), rng, states);
  EXPECT_GE(states, 1000);
}

TEST(Dynamics, RandomChainProperties) {
  sweepChains(2024, [](std::mt19937_64& rng, int n) { return test::randomChain(rng, n); });
}

// Joints given by placements with arbitrary axes and origins (the URDF convention).
TEST(Dynamics, RandomPlacementChainProperties) {
  sweepChains(2025, [](std::mt19937_64& rng, int n) { return test::randomPlacementChain(rng, n); });
}

// A DH chain and the same chain given by placements: every quantity equal to rounding.
TEST(Dynamics, PlacementsEqualTheirDhRows) {
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 1 + trial % 7;
    const RobotSpec dh = test::randomChain(rng, n);
    const RobotModel a(dh), b(test::asPlacements(dh));
    ASSERT_TRUE(b.hasPlacements());
    Workspace wa(a), wb(b);
    for (int s = 0; s < 3; ++s) {
      const VectorXd q = test::randomVector(rng, n, 3.0), qd = test::randomVector(rng, n, 2.0),
                     qdd = test::randomVector(rng, n, 5.0);
      const Eigen::Isometry3d ta = tipPose(a, wa, q), tb = tipPose(b, wb, q);
      EXPECT_LT((ta.matrix() - tb.matrix()).cwiseAbs().maxCoeff(), 1e-12) << trial;
      for (int i = 0; i < n; ++i) {
        EXPECT_LT((wa.com[static_cast<size_t>(i)] - wb.com[static_cast<size_t>(i)]).norm(), 1e-12);
        // The same joint axes through the same points (the frames may turn about them).
        EXPECT_LT((framePose(wa, i).translation() - framePose(wb, i).translation()).norm(), 1e-12);
        EXPECT_LT((framePose(wa, i).linear().col(2) - framePose(wb, i).linear().col(2)).norm(),
                  1e-12);
      }
      Matrix6Xd Ja(6, n), Jb(6, n);
      tipJacobian(a, wa, Ja);
      tipJacobian(b, wb, Jb);
      EXPECT_LT((Ja - Jb).cwiseAbs().maxCoeff(), 1e-12);
      VectorXd ta_(n), tb_(n);
      inverseDynamics(a, wa, q, qd, qdd, ta_);
      inverseDynamics(b, wb, q, qd, qdd, tb_);
      EXPECT_LT((ta_ - tb_).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + ta_.cwiseAbs().maxCoeff()));
      const MatrixXd Ma = massOf(a, wa, q), Mb = massOf(b, wb, q);
      EXPECT_LT((Ma - Mb).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Ma.cwiseAbs().maxCoeff()));
      EXPECT_NEAR(potentialEnergy(a, wa, q), potentialEnergy(b, wb, q),
                  1e-12 * (1.0 + std::abs(potentialEnergy(a, wa, q))));
    }
  }
}

// The batched RNEA equals inverseDynamics lane by lane, on random DH and placement chains with
// prismatic joints, every combination of terms, and angles beyond the fast sine's range.
TEST(Dynamics, BatchEqualsInverseDynamicsLaneByLane) {
  using detail::kLanes;
  std::mt19937_64 rng(4242);
  for (int trial = 0; trial < 80; ++trial) {
    const int n = 1 + trial % 7;
    const RobotModel model(trial % 2 ? test::randomPlacementChain(rng, n)
                                     : test::randomChain(rng, n));
    Workspace ws(model);
    std::vector<double> storage;
    detail::DynamicsBatch batch(storage, n);
    const DynamicsTerms terms{
        .gravity = trial % 3 != 0, .friction = trial % 4 == 0, .armature = trial % 5 != 0};
    std::vector<double> q(static_cast<size_t>(n * kLanes)), qd(q.size()), qdd(q.size()),
        tau(q.size());
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < kLanes; ++l) {
        const size_t k = static_cast<size_t>(j * kLanes + l);
        const VectorXd r = test::randomVector(rng, 3, 1.0);
        q[k] = 3.0 * r[0] + (trial == 7 && l == 3 ? 2e5 : 0.0);
        qd[k] = 2.0 * r[1];
        qdd[k] = 5.0 * r[2];
      }
    detail::batchInverseDynamics(model, batch, q.data(), qd.data(), qdd.data(), tau.data(), terms);
    VectorXd ql(n), qdl(n), qddl(n), expected(n);
    for (int l = 0; l < kLanes; ++l) {
      for (int j = 0; j < n; ++j) {
        const size_t k = static_cast<size_t>(j * kLanes + l);
        ql[j] = q[k], qdl[j] = qd[k], qddl[j] = qdd[k];
      }
      inverseDynamics(model, ws, ql, qdl, qddl, expected, terms);
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(tau[static_cast<size_t>(j * kLanes + l)], expected[j],
                    1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()))
            << "trial " << trial << " lane " << l << " joint " << j;
    }
  }
}

// A frictionless arm falling freely: KE + PE conserved by a plain RK4 written here.
TEST(Dynamics, FreeFallConservesEnergy) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 3 + trial;
    const RobotModel model(trial % 2 ? test::randomPlacementChain(rng, n, false, false)
                                     : test::randomChain(rng, n, false, false));
    Workspace ws(model);
    const VectorXd zero = VectorXd::Zero(n);
    VectorXd q = test::randomVector(rng, n, 2.0), qd = VectorXd::Zero(n);
    auto accel = [&](const VectorXd& qq, const VectorXd& vv) {
      VectorXd a(n);
      forwardDynamicsCRBA(model, ws, qq, vv, zero, a);
      return a;
    };
    auto energy = [&] { return kineticEnergy(model, ws, q, qd) + potentialEnergy(model, ws, q); };
    const double e0 = energy();
    double scale = 0.0, worst = 0.0;
    const double dt = 1e-4;
    for (int step = 0; step < 20000; ++step) {
      const VectorXd k1q = qd, k1v = accel(q, qd);
      const VectorXd k2q = qd + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
      const VectorXd k3q = qd + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
      const VectorXd k4q = qd + dt * k3v, k4v = accel(q + dt * k3q, k4q);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (step % 100 == 99) {
        scale = std::max(scale, kineticEnergy(model, ws, q, qd));
        worst = std::max(worst, std::abs(energy() - e0));
      }
    }
    ASSERT_GT(scale, 0.1) << "the arm should really fall";
    EXPECT_LT(worst / scale, 1e-6) << "relative drift of KE+PE, trial " << trial;
  }
}

TEST(Dynamics, Puma560) {
  const RobotModel model(puma560());
  Workspace ws(model);
  VectorXd g(6);
  for (const VectorXd& q :
       {Puma560Poses::qz(), Puma560Poses::qr(), Puma560Poses::qs(), Puma560Poses::qn()}) {
    gravityTorques(model, ws, q, g);
    EXPECT_NEAR(g[0], 0.0, 1e-12) << "joint 1 axis is vertical";
    EXPECT_NEAR(g[5], 0.0, 1e-9) << "link 6 COM is on the joint 6 axis";
  }
  // Robotics Toolbox reference values: gravload(qz), gravload(qs).
  gravityTorques(model, ws, Puma560Poses::qz(), g);
  EXPECT_NEAR(g[1], 37.4837, 1e-3);
  EXPECT_NEAR(g[2], 0.2489, 1e-3);
  gravityTorques(model, ws, Puma560Poses::qs(), g);
  EXPECT_NEAR(g[1], 46.0069, 1e-3);
  EXPECT_NEAR(g[2], 8.7722, 1e-3);
  // At qr (arm straight up) link 2 and 3 hang over joint 2 only by their small COM offsets.
  gravityTorques(model, ws, Puma560Poses::qr(), g);
  EXPECT_LT(std::abs(g[1]), std::abs(37.4837));
  // Mass matrix includes the reflected rotor inertia G²·Jm.
  const VectorXd q = Puma560Poses::qn();
  const MatrixXd D = massOf(model, ws, q), D0 = massOf(model, ws, q, false);
  const double G[6] = {-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686};
  const double Jm[6] = {2e-4, 2e-4, 2e-4, 3.3e-5, 3.3e-5, 3.3e-5};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(D(i, i) - D0(i, i), G[i] * G[i] * Jm[i], 1e-12);
  EXPECT_NEAR(D(0, 0) - D0(0, 0), 0.78, 0.01);
  EXPECT_NEAR(D(1, 1) - D0(1, 1), 2.32, 0.01);
  EXPECT_EQ(Eigen::LLT<MatrixXd>(D).info(), Eigen::Success);
}
