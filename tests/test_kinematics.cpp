// Forward kinematics and Jacobians against closed forms and finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/sincos.hpp"
#include "random_robot.hpp"

using namespace armplan;

// The inlined sin/cos of forward kinematics against the C library: within 2.3e-16 absolute,
// and 2 ulp plus the range reduction's 1e-30·|x| (visible only next to the zeros), on seeded
// sweeps over growing ranges that start at the multiples of π/4; the library's own values
// (NaN included) outside the fast range.
TEST(SinCos, MatchesTheCLibrary) {
  std::mt19937_64 rng(11);
  auto ulp = [](double v) { return std::abs(std::nextafter(v, 2.0 * v + 1.0) - v); };
  for (double range : {0.5, 4.0, 50.0, 9.9e4}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int k = 0; k < 200000; ++k) {
      const double x = k < 64 ? (k - 32) * M_PI_4 : u(rng);  // multiples of π/4 first
      const SinCos sc = sinCos(x);
      const double s = std::sin(x), c = std::cos(x);
      const double reduction = 1e-30 * (1.0 + std::abs(x));
      ASSERT_LE(std::abs(sc.s - s), std::min(2.0 * ulp(s) + reduction, 2.3e-16)) << "x = " << x;
      ASSERT_LE(std::abs(sc.c - c), std::min(2.0 * ulp(c) + reduction, 2.3e-16)) << "x = " << x;
    }
  }
  for (double x : {1e5, -3e7, 1e300}) {
    EXPECT_EQ(sinCos(x).s, std::sin(x));
    EXPECT_EQ(sinCos(x).c, std::cos(x));
  }
  EXPECT_TRUE(std::isnan(sinCos(std::nan("")).s));
  EXPECT_TRUE(std::isnan(sinCos(INFINITY).c));
  EXPECT_EQ(sinCos(0.0).s, 0.0);
  EXPECT_EQ(sinCos(0.0).c, 1.0);
}

TEST(Kinematics, PlanarClosedForm) {
  const RobotModel model(planarArm({0.4, 0.3, 0.2}, {1.0, 2.0, 3.0}));
  Workspace ws(model);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = test::randomVector(rng, 3, 3.0);
    const double t1 = q[0], t12 = q[0] + q[1], t123 = t12 + q[2];
    const Eigen::Isometry3d T = tipPose(model, ws, q);
    EXPECT_NEAR(T.translation().x(),
                0.4 * std::cos(t1) + 0.3 * std::cos(t12) + 0.2 * std::cos(t123), 1e-14);
    EXPECT_NEAR(T.translation().y(),
                0.4 * std::sin(t1) + 0.3 * std::sin(t12) + 0.2 * std::sin(t123), 1e-14);
    EXPECT_NEAR(T.translation().z(), 0.0, 1e-14);
    EXPECT_NEAR(Eigen::AngleAxisd(T.linear()).angle(), std::abs(std::remainder(t123, 2 * M_PI)),
                1e-12);
    // PE = Σ m g y_c with COMs at mid-link (thesis eqs. B-6..B-8).
    const double y1 = 0.2 * std::sin(t1), y2 = 0.4 * std::sin(t1) + 0.15 * std::sin(t12),
                 y3 = 0.4 * std::sin(t1) + 0.3 * std::sin(t12) + 0.1 * std::sin(t123);
    EXPECT_NEAR(potentialEnergy(model, ws), 9.81 * (1.0 * y1 + 2.0 * y2 + 3.0 * y3), 1e-12);
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(7);
  int prismatic = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 7;
    const RobotModel model(trial % 2 ? test::randomPlacementChain(rng, n)
                                     : test::randomChain(rng, n));
    for (int i = 0; i < n; ++i) prismatic += model.joint(i).type == JointType::Prismatic;
    Workspace ws(model);
    const Eigen::VectorXd q = test::randomVector(rng, n, 3.0);
    const int frame = static_cast<int>(rng() % static_cast<unsigned>(n + 1));
    const Eigen::Vector3d point = test::randomMatrix<3, 1>(rng) * 0.3;
    forwardKinematics(model, ws, q);
    Matrix6Xd J(6, n);
    pointJacobian(model, ws, frame, point, J);
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      forwardKinematics(model, ws, qp);
      const Eigen::Isometry3d Tp = framePose(ws, frame);
      forwardKinematics(model, ws, qm);
      const Eigen::Isometry3d Tm = framePose(ws, frame);
      const Eigen::Vector3d dv = (Tp * point - Tm * point) / (2 * h);
      // Angular velocity from dR·Rᵀ (skew part).
      const Eigen::Matrix3d W = (Tp.linear() - Tm.linear()) / (2 * h) * Tp.linear().transpose();
      const Eigen::Vector3d dw(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.col(j).head<3>() - dv).norm(), 1e-7) << "trial " << trial << " joint " << j;
      EXPECT_LT((J.col(j).tail<3>() - dw).norm(), 1e-6) << "trial " << trial << " joint " << j;
    }
  }
  EXPECT_GT(prismatic, 20);  // the sweep really covered prismatic joints
}

TEST(Kinematics, TipJacobianIncludesTool) {
  RobotSpec s = planarArm({0.5, 0.5}, {1.0, 1.0});
  s.tool = Eigen::Translation3d(0.1, 0.0, 0.0) * Eigen::Isometry3d::Identity();
  const RobotModel model(s);
  Workspace ws(model);
  Eigen::VectorXd q(2);
  q << 0.0, 0.0;
  forwardKinematics(model, ws, q);
  Matrix6Xd J(6, 2);
  tipJacobian(model, ws, J);
  EXPECT_NEAR(J(1, 0), 1.1, 1e-14);  // dy/dq1 = full reach
  EXPECT_NEAR(J(1, 1), 0.6, 1e-14);
  EXPECT_NEAR(tipPose(model, ws).translation().x(), 1.1, 1e-14);
}

TEST(Kinematics, PotentialEnergyGradientIsGravityDirection) {
  // Lifting the whole planar arm by a prismatic base joint along +y raises PE by m_total·g·Δy.
  RobotSpec s;
  JointSpec lift;
  lift.type = JointType::Prismatic;
  s.base = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()) * Eigen::Isometry3d::Identity();
  lift.mass = 2.0;
  lift.limits.lower = -1;
  lift.limits.upper = 1;
  s.joints.push_back(lift);
  JointSpec arm;
  arm.a = 0.5;
  arm.mass = 1.5;
  s.joints.push_back(arm);
  const RobotModel model(s);
  Workspace ws(model);
  Eigen::VectorXd q0(2), q1(2);
  q0 << 0.0, 0.4;
  q1 << 0.25, 0.4;
  const double dpe = potentialEnergy(model, ws, q1) - potentialEnergy(model, ws, q0);
  EXPECT_NEAR(dpe, 3.5 * 9.81 * 0.25, 1e-12);
}

// forwardFrames: frames 0..k bit for bit those of forwardKinematics, the rest (and the COMs)
// untouched, on random chains with prismatic joints and placements; a count outside 0..n throws.
TEST(Kinematics, ForwardFramesEqualTheFullKinematicsUpToTheirCount) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 7;
    const RobotModel model(trial % 2 ? test::randomPlacementChain(rng, n)
                                     : test::randomChain(rng, n));
    const Eigen::VectorXd q = test::randomVector(rng, n, 3.0);
    Workspace full(model), part(model);
    forwardKinematics(model, full, q);
    // Stale values the partial pass must leave alone.
    forwardKinematics(model, part, test::randomVector(rng, n, 3.0));
    const Workspace stale = part;
    const int k = static_cast<int>(rng() % static_cast<unsigned>(n + 1));
    forwardFrames(model, part, q, k);
    for (int i = 0; i <= n; ++i) {
      const auto ui = static_cast<size_t>(i);
      const Workspace& want = i <= k ? full : stale;
      EXPECT_EQ(part.R[ui], want.R[ui]) << "trial " << trial << " frame " << i;
      EXPECT_EQ(part.o[ui], want.o[ui]) << "trial " << trial << " frame " << i;
    }
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(part.com[static_cast<size_t>(i)], stale.com[static_cast<size_t>(i)]);
    EXPECT_THROW(forwardFrames(model, part, q, n + 1), Error);
    EXPECT_THROW(forwardFrames(model, part, q, -1), Error);
  }
}
