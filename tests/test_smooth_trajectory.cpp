// Smooth trajectories: the piecewise quintic through waypoints (interpolation, C² continuity,
// derivatives by finite differences), the rest-to-rest chain as one reference equal to the
// roadmap's edges, and the simulation and nominal energy of any reference: the nominal energy
// equals the RK4 simulation tracking it, and a chain's energy is the sum of its edges'.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "armplan/error.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/smooth_trajectory.hpp"
#include "random_robot.hpp"
#include "sim_fixtures.hpp"

using namespace armplan;
using namespace armplan::test;

namespace {

/// A random trajectory: m waypoints, random via velocities and accelerations, rest at the ends.
SmoothTrajectory randomTrajectory(std::mt19937_64& rng, int n, int m, double scale) {
  std::uniform_real_distribution<double> u(0.3, 1.0);
  Eigen::MatrixXd q(n, m), qd(n, m), qdd(n, m);
  std::vector<double> t{0.0};
  for (int k = 0; k < m; ++k) {
    q.col(k) = randomVector(rng, n, scale);
    qd.col(k) = randomVector(rng, n, 0.5 * scale);
    qdd.col(k) = randomVector(rng, n, scale);
    if (k) t.push_back(t.back() + u(rng));
  }
  qd.col(0).setZero();
  qdd.col(0).setZero();
  qd.col(m - 1).setZero();
  qdd.col(m - 1).setZero();
  return {q, qd, qdd, t};
}

}  // namespace

TEST(SmoothTrajectory, PassesItsWaypointsC2ContinuouslyWithConsistentDerivatives) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial % 7, m = 2 + trial % 9;
    const SmoothTrajectory tr = randomTrajectory(rng, n, m, 1.5);
    Eigen::VectorXd q(n), qd(n), qdd(n), qa(n), qda(n), qdda(n), qb(n), qdb(n), qddb(n);
    for (int k = 0; k < m; ++k) {
      const double tk = tr.times()[static_cast<size_t>(k)];
      tr.sample(tk, q, qd, qdd);
      EXPECT_LT((q - tr.waypoints().col(k)).norm(), 1e-12) << trial << " " << k;
      EXPECT_LT((qd - tr.velocities().col(k)).norm(), 1e-10) << trial << " " << k;
      EXPECT_LT((qdd - tr.accelerations().col(k)).norm(), 1e-9) << trial << " " << k;
      if (k == 0 || k == m - 1) continue;
      // Both sides of an interior waypoint meet in q, q̇ and q̈.
      const double d = 1e-7;
      tr.sample(tk - d, qa, qda, qdda);
      tr.sample(tk + d, qb, qdb, qddb);
      EXPECT_LT((qa - qb).norm(), 1e-5);
      EXPECT_LT((qda - qdb).norm(), 1e-4);
      EXPECT_LT((qdda - qddb).norm(), 1e-3);
    }
    // Central differences of q and q̇ inside the pieces.
    std::uniform_real_distribution<double> ut(0.0, tr.duration());
    for (int s = 0; s < 40; ++s) {
      const double t = ut(rng), h = 1e-6;
      tr.sample(t, q, qd, qdd);
      tr.sample(t - h, qa, qda, qdda);
      tr.sample(t + h, qb, qdb, qddb);
      EXPECT_LT(((qb - qa) / (2 * h) - qd).norm(), 1e-5 * (1 + qd.norm()));
      EXPECT_LT(((qdb - qda) / (2 * h) - qdd).norm(), 1e-4 * (1 + qdd.norm()));
      for (int j = 0; j < n; ++j) {
        double vj = 0.0, aj = 0.0;
        tr.evaluateJoint(j, t, vj, aj);
        EXPECT_DOUBLE_EQ(vj, qd[j]);
        EXPECT_DOUBLE_EQ(aj, qdd[j]);
      }
    }
    // The ends are held.
    tr.sample(tr.duration() + 1.0, q, qd, qdd);
    EXPECT_EQ(q, tr.waypoints().col(m - 1));
    EXPECT_EQ(qd.norm() + qdd.norm(), 0.0);
  }
}

TEST(SmoothTrajectory, TailIsTheSameMotionFromItsTime) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 7, m = 2 + trial % 9;
    const SmoothTrajectory tr = randomTrajectory(rng, n, m, 1.5);
    // Inside a segment, and exactly at a waypoint.
    const double t = trial % 4 == 0 && m > 2 ? tr.times()[1] : 0.98 * u(rng) * tr.duration();
    const SmoothTrajectory rest = tr.tail(t);
    EXPECT_NEAR(rest.duration(), tr.duration() - t, 1e-12);
    Eigen::VectorXd q(n), qd(n), qdd(n), q2(n), qd2(n), qdd2(n);
    for (int i = 0; i <= 200; ++i) {
      const double tau = rest.duration() * i / 200.0;
      rest.sample(tau, q, qd, qdd);
      tr.sample(t + tau, q2, qd2, qdd2);
      ASSERT_LT((q - q2).norm(), 1e-9) << trial << " tau " << tau;
      ASSERT_LT((qd - qd2).norm(), 1e-8) << trial << " tau " << tau;
      ASSERT_LT((qdd - qdd2).norm(), 1e-6 * (1.0 + qdd2.norm())) << trial << " tau " << tau;
    }
  }
  const SmoothTrajectory tr = randomTrajectory(rng, 2, 3, 1.0);
  EXPECT_THROW((void)tr.tail(tr.duration()), Error);
  EXPECT_THROW((void)tr.tail(-0.1), Error);
}

TEST(SmoothTrajectory, BadInputIsRefused) {
  const Eigen::MatrixXd q = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(SmoothTrajectory(q, q, q, {0.0, 1.0}), Error);       // sizes
  EXPECT_THROW(SmoothTrajectory(q, q, q, {0.0, 1.0, 1.0}), Error);  // not increasing
  EXPECT_THROW(SmoothTrajectory(q, q, q, {0.5, 1.0, 2.0}), Error);  // not from 0
  Eigen::MatrixXd bad = q;
  bad(1, 1) = std::nan("");
  EXPECT_THROW(SmoothTrajectory(bad, q, q, {0.0, 1.0, 2.0}), Error);
  EXPECT_THROW(SmoothTrajectory(q.leftCols(1), q.leftCols(1), q.leftCols(1), {0.0}), Error);
}

TEST(SmoothTrajectory, RestToRestChainIsTheRoadmapsEdges) {
  // The chain of quintics as one reference: each piece equals the edge's QuinticProfile, and
  // its nominal energy and RK4 energy are the sums over the edges (motors energized once).
  const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03));
  SimulationParams sp;
  sp.dt = 1e-3;
  const EdgeSimulator sim(arm, motors(3, consistentMotor()), {}, sp);
  EdgeWorkspace ws(sim);
  std::mt19937_64 rng(8);
  Eigen::MatrixXd w(3, 5);
  for (int k = 0; k < 5; ++k) w.col(k) = randomConfig(rng, sim.model(), 2.0);
  const double min_duration = sim.controller().min_duration;
  const SmoothTrajectory chain = SmoothTrajectory::restToRest(sim.model(), w, min_duration);
  ASSERT_EQ(chain.segments(), 4);
  double nominal_sum = 0.0, rk4_sum = 0.0;
  Eigen::VectorXd q(3), qd(3), qdd(3), p(3), pd(3), pdd(3);
  for (int k = 0; k < 4; ++k) {
    const QuinticProfile edge(w.col(k), w.col(k + 1),
                              quinticDuration(sim.model(), w.col(k), w.col(k + 1), min_duration));
    EXPECT_NEAR(chain.times()[static_cast<size_t>(k) + 1] - chain.times()[static_cast<size_t>(k)],
                edge.duration(), 1e-12);
    for (double f : {0.1, 0.37, 0.5, 0.83}) {
      chain.sample(chain.times()[static_cast<size_t>(k)] + f * edge.duration(), q, qd, qdd);
      edge.evaluate(f * edge.duration(), p, pd, pdd);
      EXPECT_LT((q - p).norm(), 1e-12);
      EXPECT_LT((qd - pd).norm(), 1e-11);
      EXPECT_LT((qdd - pdd).norm(), 1e-10);
    }
    const NominalEnergy e = sim.nominalEnergy(ws, w.col(k), w.col(k + 1));
    ASSERT_TRUE(e.ok());
    nominal_sum += e.energy;
    const EdgeResult r = sim.simulate(ws, w.col(k), w.col(k + 1));
    ASSERT_TRUE(r.ok());
    rk4_sum += r.energy;
  }
  const NominalEnergy whole = sim.nominalEnergy(ws, chain);
  ASSERT_TRUE(whole.ok());
  EXPECT_TRUE(whole.exact);
  EXPECT_NEAR(whole.energy, nominal_sum, 1e-7 * std::abs(nominal_sum));
  const EdgeResult run = sim.simulate(ws, chain);
  ASSERT_TRUE(run.ok()) << toString(run.status);
  EXPECT_NEAR(run.energy, rk4_sum, 1e-4 * std::abs(rk4_sum));
  EXPECT_NEAR(run.motion_duration, chain.duration(), 1e-12);
}

TEST(SmoothTrajectory, NominalEnergyEqualsTheRk4SimulationTrackingIt) {
  // Seeded random smooth trajectories (via velocities and accelerations) on 3-, 6- and 7-DoF
  // chains, quasi-static and dynamic current, regeneration on and off: the nominal integral
  // over the reference equals the closed loop's energy to RK4's error, and the arm tracks it.
  // RK4 runs at a quarter of the population's step: across the joins, where the jerk jumps, its
  // error on arms whose motors are far too weak (energies of megajoules) exceeds 1e-5 at the
  // population's step and falls as the step shrinks.
  std::mt19937_64 rng(21);
  int compared = 0;
  for (int trial = 0; trial < 24; ++trial) {
    RandomEdgeSetup setup = randomEdgeSetup(rng, trial);
    setup.sim.dt /= 4;
    const RobotModel& arm = setup.arm;
    const int n = arm.dof();
    const EdgeSimulator sim(arm, motors(n, setup.motor), {}, setup.sim);
    EdgeWorkspace ws(sim);
    // Waypoints 0.4 rad apart at most, 1–2 s per segment, Catmull–Rom via velocities.
    const int pts = 4;
    Eigen::MatrixXd q(n, pts), qd = Eigen::MatrixXd::Zero(n, pts), qdd = qd;
    std::vector<double> t{0.0};
    q.col(0) = randomConfig(rng, sim.model(), 1.0);
    std::uniform_real_distribution<double> u(1.0, 2.0);
    for (int k = 1; k < pts; ++k) {
      q.col(k) = (q.col(k - 1) + randomVector(rng, n, 0.4))
                     .cwiseMax(sim.model().lowerLimits())
                     .cwiseMin(sim.model().upperLimits());
      t.push_back(t.back() + u(rng));
    }
    for (int k = 1; k + 1 < pts; ++k) {
      qd.col(k) = (q.col(k + 1) - q.col(k - 1)) /
                  (t[static_cast<size_t>(k) + 1] - t[static_cast<size_t>(k) - 1]);
      qdd.col(k) = randomVector(rng, n, 0.05);
    }
    const SmoothTrajectory tr(q, qd, qdd, t);
    const EdgeResult r = sim.simulate(ws, tr);
    if (!r.ok()) continue;
    const NominalEnergy e = sim.nominalEnergy(ws, tr);
    ASSERT_TRUE(e.ok()) << trial;
    EXPECT_TRUE(e.exact) << trial;
    ++compared;
    // Relative to the energy turned over (with regeneration a joint's net energy can be ~0).
    const double scale = r.joint_energy.cwiseAbs().sum();
    EXPECT_LT(std::abs(e.energy - r.energy) / scale, 1e-5)
        << "trial " << trial << " n " << n << " nominal " << e.energy << " rk4 " << r.energy;
    EXPECT_LT(r.max_tracking_error, 1e-3) << trial;
    EXPECT_LT(r.duration - tr.duration(), 0.2) << trial;  // locks soon after the end
  }
  EXPECT_GE(compared, 16);
}

TEST(SmoothTrajectory, MotorCommandsIntegrateToTheNominalEnergy) {
  // The feedforward currents and voltages a loop reads with sample(t): on seeded random smooth
  // trajectories of 3-, 6- and 7-DoF chains (quasi-static current, regeneration on and off),
  // the clipped power u·i summed on a 0.1 ms trapezoid grid equals the nominal energy
  // integral (Legendre interpolation and closed-form friction, computed independently).
  std::mt19937_64 rng(29);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = trial % 3 == 0 ? 3 : trial % 3 == 1 ? 6 : 7;
    const RobotModel arm(test::randomChain(rng, n, false, true));
    const MotorParams m = test::unlimitedMotor();
    SimulationParams sp;
    sp.electrical = ElectricalModel::QuasiStatic;
    sp.regeneration = trial % 2 == 1;
    const EdgeSimulator sim(arm, motors(n, m), {}, sp);
    EdgeWorkspace ews(sim);
    const int pts = 3;
    Eigen::MatrixXd q(n, pts), qd = Eigen::MatrixXd::Zero(n, pts), qdd = qd;
    q.col(0) = randomConfig(rng, sim.model(), 1.0);
    for (int k = 1; k < pts; ++k)
      q.col(k) = (q.col(k - 1) + randomVector(rng, n, 0.4))
                     .cwiseMax(sim.model().lowerLimits())
                     .cwiseMin(sim.model().upperLimits());
    qd.col(1) = 0.5 * (q.col(2) - q.col(0)) / 1.5;
    const SmoothTrajectory tr(q, qd, qdd, {0.0, 1.5, 3.0});
    const NominalEnergy e = sim.nominalEnergy(ews, tr);
    ASSERT_TRUE(e.ok()) << trial;
    Workspace dyn(sim.model());
    Eigen::VectorXd x(n), v(n), a(n), i(n), u(n);
    const double eta = sp.regeneration ? sp.regeneration_efficiency : 0.0;
    auto power = [&](double t) {
      tr.sample(t, x, v, a);
      sim.motorCommands(dyn, x, v, a, i, u);
      double p = 0.0;
      for (int j = 0; j < n; ++j) p += u[j] * i[j] >= 0.0 ? u[j] * i[j] : eta * u[j] * i[j];
      return p;
    };
    const int steps = 30000;
    const double h = tr.duration() / steps;
    double sum = 0.5 * (power(0.0) + power(tr.duration())), turned = 0.0;
    for (int k = 1; k < steps; ++k) sum += power(k * h);
    for (int k = 0; k <= steps; k += 10) {
      (void)power(k * h);
      turned += (u.cwiseProduct(i)).cwiseAbs().sum() * 10 * h;
    }
    EXPECT_LT(std::abs(sum * h - e.energy) / turned, 1e-5)
        << "trial " << trial << " n " << n << " commands " << sum * h << " nominal " << e.energy;
  }
}
