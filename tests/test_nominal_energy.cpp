// The nominal energy of an edge (the exact integral over its quintic reference) against the RK4
// simulation: equal on random edges, and RK4 converging to it at fourth order.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../src/util/gauss_legendre.hpp"
#include "../src/util/tanh.hpp"
#include "armplan/actuation/dc_motor.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "random_robot.hpp"
#include "sim_fixtures.hpp"

using namespace armplan;
using namespace armplan::test;

// The friction loops' exp: within 2 ulp of std::exp over its whole range, at random points and
// at the ends and the joins of its range reduction (x = k·ln 2 ± ln 2 / 2).
TEST(EdgeSimulator, FrictionExpEqualsStdExp) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-40.1, 0.0);
  std::vector<double> xs = {0.0, -0.0, -40.1, -40.0, -1e-300, -5e-324};
  for (int k = 0; k <= 58; ++k)
    for (double d : {-0.5, 0.5}) xs.push_back(std::min(0.0, -(k + d) * std::log(2.0)));
  for (int s = 0; s < 200000; ++s) xs.push_back(u(rng));
  double worst = 0.0;
  for (double x : xs) {
    if (x < -40.1) continue;
    const double want = std::exp(x), got = detail::expNonPositive(x);
    const double ulps = std::abs(got - want) / (std::nextafter(want, 2.0 * want + 1.0) - want);
    worst = std::max(worst, ulps);
    ASSERT_LE(ulps, 2.0) << "x " << x << " exp " << want << " got " << got;
  }
  std::printf("friction exp: worst %.2f ulp over %zu points\n", worst, xs.size());
}

TEST(EdgeSimulator, NominalEnergyEqualsTheRk4SimulationOnRandomEdges) {
  // Seeded random edges of 3-, 6- and 7-DoF chains, thesis and geared motors, quasi-static and
  // dynamic current, regeneration on and off: the nominal integral equals the RK4 simulation
  // to the simulation's own error, with at least 100× fewer dynamics calls.
  std::mt19937_64 rng(11);
  std::vector<double> rel;
  double worst_ratio = 1e300;
  for (int trial = 0; trial < 48; ++trial) {
    const RandomEdgeSetup setup = randomEdgeSetup(rng, trial);
    const RobotModel& arm = setup.arm;
    const int n = arm.dof();
    const EdgeSimulator sim(arm, motors(n, setup.motor), {}, setup.sim);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const EdgeResult r = sim.simulate(ws, q0, q1);
    if (!r.ok()) continue;
    const NominalEnergy e = sim.nominalEnergy(ws, q0, q1);
    ASSERT_TRUE(e.ok()) << "trial " << trial;
    EXPECT_TRUE(e.exact) << "trial " << trial;
    EXPECT_EQ(e.duration, r.motion_duration);
    // Relative to the energy turned over (with regeneration a joint's net energy can be ~0).
    const double scale = r.joint_energy.cwiseAbs().sum();
    const double d = std::abs(e.energy - r.energy) / scale;
    rel.push_back(d);
    EXPECT_LT(d, 1e-5) << "trial " << trial << " n " << n << " nominal " << e.energy << " rk4 "
                       << r.energy;
    for (int j = 0; j < n; ++j)
      EXPECT_NEAR(e.joint_energy[j], r.joint_energy[j], 1e-5 * scale) << "trial " << trial;
    worst_ratio = std::min(worst_ratio, 6.0 * r.steps / e.dynamics_calls);
  }
  ASSERT_GE(rel.size(), 40u);
  std::sort(rel.begin(), rel.end());
  std::printf(
      "nominal vs RK4 (dt = 0.5 ms), %zu edges: relative difference median %.2e, 90%% %.2e, "
      "max %.2e; fewest RK4 dynamics calls per nominal call: %.0f\n",
      rel.size(), rel[rel.size() / 2], rel[rel.size() * 9 / 10], rel.back(), worst_ratio);
  EXPECT_GE(worst_ratio, 100.0);
}

TEST(EdgeSimulator, Rk4ConvergesToTheNominalEnergyAtFourthOrder) {
  // With the step dividing each edge's duration, the simulated energy converges to the nominal
  // integral at RK4's order: halving dt divides the error by about 16. (Clipping negative power
  // to 0 puts kinks in the integrand, where RK4 drops to second order; the nominal quadrature
  // splits at them, so this runs with linear regeneration.)
  std::mt19937_64 rng(5);
  std::vector<double> ratios;
  for (int trial = 0; trial < 12; ++trial) {
    const int n = trial % 2 == 0 ? 3 : 6;
    const RobotModel arm(test::randomChain(rng, n, false, false));
    const MotorParams m = unlimitedMotor();
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    double prev = 0.0;
    SimulationParams probe;
    probe.dt = 1e-6;
    probe.electrical = ElectricalModel::QuasiStatic;
    const double coarsest =
        std::min(2e-3, 0.5 * EdgeSimulator(arm, motors(n, m), {}, probe).mechanicalStepLimit());
    for (const double dt : {coarsest, coarsest / 2, coarsest / 4}) {
      SimulationParams sp;
      sp.dt = dt;
      sp.electrical = ElectricalModel::QuasiStatic;
      sp.regeneration = true;  // p counted linearly: no kink where a joint's power turns negative
      sp.regeneration_efficiency = 1.0;
      const EdgeSimulator sim(arm, motors(n, m), {}, sp);
      EdgeWorkspace ws(sim);
      const EdgeResult r = sim.simulate(ws, q0, q1);
      const NominalEnergy e = sim.nominalEnergy(ws, q0, q1);
      ASSERT_TRUE(r.ok() && e.ok())
          << "trial " << trial << " dt " << dt << ": " << toString(r.status);
      const double err = std::abs(r.energy - e.energy);
      if (prev > 0.0 && err > 1e-12 * e.energy) ratios.push_back(prev / err);
      prev = err;
    }
  }
  ASSERT_GE(ratios.size(), 10u);  // pairs whose error is at round-off are skipped
  std::sort(ratios.begin(), ratios.end());
  std::printf("RK4 energy error ratio per halving of dt: median %.1f, range %.1f to %.1f\n",
              ratios[ratios.size() / 2], ratios.front(), ratios.back());
  EXPECT_GT(ratios.front(), 12.0);
}

TEST(EdgeSimulator, Rk4ConvergesToTheNominalEnergyOnThePuma560) {
  // PUMA 560 with geared motors and its Coulomb friction: at dt = 1 ms RK4 is off by up to
  // ~1e-4 (the friction term is stiff where a joint starts or stops), at 0.25 ms it agrees with
  // the nominal integral to 1e-7.
  const RobotModel arm(puma560());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  SimulationParams sp;
  sp.dt = 2.5e-4;
  sp.electrical = ElectricalModel::QuasiStatic;
  const EdgeSimulator sim(arm, motors(6, motorPreset(MotorPreset::Geared)), {}, sp);
  EdgeWorkspace ws(sim);
  for (int t = 0; t < 6; ++t) {
    Eigen::VectorXd q0(6), q1(6);
    for (int j = 0; j < 6; ++j) {
      q0[j] = u(rng);
      q1[j] = u(rng);
    }
    const EdgeResult r = sim.simulate(ws, q0, q1);
    const NominalEnergy e = sim.nominalEnergy(ws, q0, q1);
    ASSERT_TRUE(r.ok() && e.ok() && e.exact);
    EXPECT_NEAR(e.energy, r.energy, 1e-7 * r.energy) << "edge " << t;
    EXPECT_LE(e.dynamics_calls, 128);
  }
}

namespace {

/// ∫ clipped(Σ_j V_j·i_j) over the edge by composite Simpson on `panels` panels, every point
/// from the full inverse dynamics (friction included): the oracle of nominalEnergy's panel
/// interpolation, root finding and piecewise quadrature. Dynamic current adds L·di/dt by a
/// central difference of the currents.
Eigen::VectorXd bruteForceEnergy(const EdgeSimulator& sim, const JointReference& ref, int panels) {
  const RobotModel& model = sim.model();
  const int n = model.dof();
  Workspace dyn(model);
  Eigen::VectorXd q(n), qd(n), qdd(n), cur(n), volt(n), c_lo(n), c_hi(n), v_tmp(n);
  const bool dynamic = sim.electricalModel() == ElectricalModel::Dynamic;
  const double eta = sim.simulation().regeneration ? sim.simulation().regeneration_efficiency : 0.0;
  const double T = ref.duration(), h = T / panels, d = 1e-6;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  for (int k = 0; k <= 2 * panels; ++k) {
    const double t = 0.5 * h * k;
    const double w = (k == 0 || k == 2 * panels) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    ref.evaluate(t, q, qd, qdd);
    sim.motorCommands(dyn, q, qd, qdd, cur, volt);
    if (dynamic) {
      ref.evaluate(t - d, q, qd, qdd);
      sim.motorCommands(dyn, q, qd, qdd, c_lo, v_tmp);
      ref.evaluate(t + d, q, qd, qdd);
      sim.motorCommands(dyn, q, qd, qdd, c_hi, v_tmp);
      for (int j = 0; j < n; ++j)
        volt[j] += sim.motors()[static_cast<size_t>(j)].inductance * (c_hi[j] - c_lo[j]) / (2 * d);
    }
    for (int j = 0; j < n; ++j) {
      const double p = volt[j] * cur[j];
      e[j] += w * h / 6.0 * (p >= 0.0 ? p : eta * p);
    }
  }
  return e;
}

/// Per joint, the nominal energy `e` of the edge q0 → q1 equals the 40 000-panel brute-force
/// quadrature to 3e-9 of the energy turned over.
void expectBruteForceEnergy(const EdgeSimulator& sim, const NominalEnergy& e,
                            const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                            const std::string& what) {
  const Eigen::VectorXd oracle = bruteForceEnergy(sim, QuinticProfile(q0, q1, e.duration), 40000);
  const double scale = oracle.cwiseAbs().sum();
  for (int j = 0; j < sim.model().dof(); ++j)
    EXPECT_NEAR(e.joint_energy[j], oracle[j], 3e-9 * scale) << what << " joint " << j;
}

}  // namespace

TEST(EdgeSimulator, NominalEnergyEqualsABruteForceQuadratureOfTheMotorPower) {
  // Seeded random edges of 3-, 6- and 7-DoF chains with Coulomb friction, quasi-static and
  // dynamic current, regeneration off, partial and full: per joint, the nominal energy equals a
  // 40 000-panel Simpson rule on the exact power to 3e-9 of the energy turned over (the
  // oracle's own error is below 1e-9 there, halving with the panels' width: the clipping puts
  // kinks in the integrand; a missed sign change or friction term costs far more).
  std::mt19937_64 rng(29);
  int compared = 0;
  for (int trial = 0; trial < 18; ++trial) {
    const int n = trial % 3 == 0 ? 3 : (trial % 3 == 1 ? 6 : 7);
    const RobotModel arm(test::randomChain(rng, n, false, true));
    SimulationParams sp;
    sp.regeneration = trial % 3 != 0;
    sp.regeneration_efficiency = trial % 3 == 1 ? 0.6 : 1.0;
    sp.dt = 2e-4;  // RK4 is not run; the dynamic current only needs a stable step
    sp.electrical = trial % 2 == 0 ? ElectricalModel::QuasiStatic : ElectricalModel::Dynamic;
    const MotorParams m = unlimitedMotor();
    const EdgeSimulator sim(arm, motors(n, m), {}, sp);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const NominalEnergy e = sim.nominalEnergy(ws, q0, q1);
    if (!e.ok()) continue;
    ++compared;
    expectBruteForceEnergy(sim, e, q0, q1,
                           "trial " + std::to_string(trial) + " n " + std::to_string(n));
  }
  EXPECT_GE(compared, 15);
}

TEST(EdgeSimulator, NominalEnergyBothWaysEqualsTwoCallsFromOneSetOfDynamics) {
  // Seeded random edges (the population of the RK4 comparison, current and effort limits
  // included): both directions at once equal the two single calls bit for bit (status,
  // exactness, per-joint energies, error estimate), with the dynamics calls of one; the two
  // directions' energies differ (friction and the motors' power are odd in q̇).
  std::mt19937_64 rng(17);
  int differ = 0, trials = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const RandomEdgeSetup setup = randomEdgeSetup(rng, trial);
    const RobotModel& arm = setup.arm;
    const int n = arm.dof();
    const EdgeSimulator sim(arm, motors(n, setup.motor), {}, setup.sim);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const std::array<NominalEnergy, 2> both = sim.nominalEnergyBothWays(ws, q0, q1);
    const NominalEnergy there = sim.nominalEnergy(ws, q0, q1), back = sim.nominalEnergy(ws, q1, q0);
    for (const auto& [pair, single] : {std::pair{&both[0], &there}, std::pair{&both[1], &back}}) {
      EXPECT_EQ(pair->status, single->status) << "trial " << trial;
      EXPECT_EQ(pair->exact, single->exact) << "trial " << trial;
      EXPECT_EQ(pair->energy, single->energy) << "trial " << trial;
      EXPECT_EQ(pair->joint_energy, single->joint_energy) << "trial " << trial;
      EXPECT_EQ(pair->error_estimate, single->error_estimate) << "trial " << trial;
      EXPECT_EQ(pair->duration, single->duration) << "trial " << trial;
      EXPECT_EQ(pair->dynamics_calls, single->dynamics_calls) << "trial " << trial;
    }
    ++trials;
    if (there.ok() && back.ok() &&
        std::abs(there.energy - back.energy) > 1e-6 * (there.energy + back.energy))
      ++differ;
  }
  EXPECT_GE(differ, trials / 2);
}

TEST(EdgeSimulator, NominalEnergyLocatesSignChangesCloserThanItsSearchGrid) {
  // A joint's power can dip through 0 and back within a few milliseconds (a short braking
  // against a small load): a pair of sign changes closer than the sign-change grid's cells,
  // which no sign change on the grid shows. Seeded random edges (the population of the RK4
  // comparison above), regeneration off and partial: per joint, the nominal energy equals the
  // brute-force quadrature, and the oracle's own samples show at least one such pair (missed, it
  // costs ~1e-7 of the energy, far above the tolerance here).
  std::mt19937_64 rng(11);
  int narrow = 0, compared = 0;
  for (int trial = 0; trial < 48; ++trial) {
    const RandomEdgeSetup setup = randomEdgeSetup(rng, trial);
    const RobotModel& arm = setup.arm;
    const int n = arm.dof();
    SimulationParams sp = setup.sim;
    sp.electrical = ElectricalModel::QuasiStatic;
    const EdgeSimulator sim(arm, motors(n, setup.motor), {}, sp);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    if (trial % 4 >= 2) continue;  // quasi-static current only (the oracle's cheap case)
    const NominalEnergy e = sim.nominalEnergy(ws, q0, q1);
    if (!e.ok()) continue;
    ++compared;
    expectBruteForceEnergy(sim, e, q0, q1,
                           "trial " + std::to_string(trial) + " n " + std::to_string(n));
    const QuinticProfile ref(q0, q1, e.duration);
    // Sign changes of each joint's power closer than a sixteenth of a third of the edge (the
    // grid's cell on an unrefined panel), sampled every T/20000.
    Workspace dyn(arm);
    Eigen::VectorXd q(n), qd(n), qdd(n), cur(n), volt(n);
    std::vector<double> last(static_cast<size_t>(n), -1.0), prev_p(static_cast<size_t>(n), 0.0);
    for (int k = 0; k <= 20000; ++k) {
      const double t = e.duration * k / 20000.0;
      ref.evaluate(t, q, qd, qdd);
      sim.motorCommands(dyn, q, qd, qdd, cur, volt);
      for (int j = 0; j < n; ++j) {
        const auto uj = static_cast<size_t>(j);
        const double p = volt[j] * cur[j];
        if (k > 0 && (p > 0.0) != (prev_p[uj] > 0.0)) {
          if (last[uj] >= 0.0 && t - last[uj] < e.duration / 48.0 && t - last[uj] > 0.0 &&
              std::abs(prev_p[uj]) > 0.0)
            ++narrow;
          last[uj] = t;
        }
        prev_p[uj] = p;
      }
    }
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(narrow, 1) << "no pair of sign changes inside one grid cell in the population";
}

TEST(EdgeSimulator, NominalEnergyChecksTheLimitsAtItsNodesAndGrid) {
  // The current, voltage and torque limits are checked at every panel's 16 nodes and 17 grid
  // points. Seeded random 3-panel edges (48 dynamics calls: the panels are the thirds of the
  // motion), quasi-static current: the oracle computes each joint's |i|, |V| and |τ| at those
  // points with motorCommands, and a limit set between the largest value at the nodes and the
  // largest on the grid, where the nodes' is larger, must be reported; one just above both must
  // not. Catches a node check skipped where it was needed.
  const detail::GaussLegendre& gl = detail::gaussLegendre();
  std::mt19937_64 rng(404);
  int node_only = 0, trials = 0;
  for (int trial = 0; trial < 200 && (node_only < 24 || trials < 12); ++trial) {
    const int n = trial % 2 == 0 ? 3 : 6;
    const RobotModel arm(test::randomChain(rng, n, false, true));
    SimulationParams sp;
    sp.electrical = ElectricalModel::QuasiStatic;
    const MotorParams m = unlimitedMotor();
    const EdgeSimulator free_sim(arm, motors(n, m), {}, sp);
    EdgeWorkspace ws(free_sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.0), q1 = randomConfig(rng, arm, 1.0);
    const NominalEnergy e = free_sim.nominalEnergy(ws, q0, q1);
    if (!e.ok() || e.dynamics_calls != 48) continue;
    ++trials;
    // Per joint and quantity (current, voltage, torque): the largest magnitude at the nodes and
    // on the grid.
    const QuinticProfile ref(q0, q1, e.duration);
    Workspace dyn(arm);
    Eigen::VectorXd q(n), qd(n), qdd(n), cur(n), volt(n);
    Eigen::MatrixXd at_nodes = Eigen::MatrixXd::Zero(3, n), on_grid = at_nodes;
    auto sample = [&](double t, Eigen::MatrixXd& peak) {
      ref.evaluate(t, q, qd, qdd);
      free_sim.motorCommands(dyn, q, qd, qdd, cur, volt);
      for (int j = 0; j < n; ++j) {
        const double nkt = free_sim.motors()[static_cast<size_t>(j)].torquePerAmp();
        peak(0, j) = std::max(peak(0, j), std::abs(cur[j]));
        peak(1, j) = std::max(peak(1, j), std::abs(volt[j]));
        peak(2, j) = std::max(peak(2, j), std::abs(cur[j]) * nkt);
      }
    };
    for (int p = 0; p < 3; ++p) {
      const double c = (p + 0.5) * e.duration / 3.0, h = 0.5 * e.duration / 3.0;
      for (double x : gl.x) sample(c + h * x, at_nodes);
      for (int g = 0; g <= 16; ++g) sample(c + h * (-1.0 + g / 8.0), on_grid);
    }
    for (int j = 0; j < n; ++j)
      for (int what = 0; what < 3; ++what) {
        const double nodes = at_nodes(what, j), grid = on_grid(what, j);
        auto with = [&](double limit) {
          std::vector<MotorParams> ms = motors(n, m);
          if (what == 0) ms[static_cast<size_t>(j)].current_limit = limit;
          if (what == 1) ms[static_cast<size_t>(j)].voltage_limit = limit;
          RobotSpec spec = arm.spec();
          if (what == 2) spec.joints[static_cast<size_t>(j)].limits.effort = limit;
          const RobotModel limited(spec);
          const EdgeSimulator sim(limited, ms, {}, sp);
          EdgeWorkspace w(sim);
          return sim.nominalEnergy(w, q0, q1);
        };
        const char* names[] = {"current", "voltage", "torque"};
        auto hit = [&](const NominalEnergy& r) {
          return what == 0   ? r.status == EdgeStatus::CurrentLimit
                 : what == 1 ? !r.exact
                             : r.status == EdgeStatus::TorqueLimit;
        };
        const std::string where =
            "trial " + std::to_string(trial) + " joint " + std::to_string(j) + " " + names[what];
        EXPECT_FALSE(hit(with(std::max(nodes, grid) * (1.0 + 1e-9)))) << where;
        if (nodes > grid * (1.0 + 1e-6)) {
          ++node_only;
          EXPECT_TRUE(hit(with(0.5 * (nodes + grid)))) << where;
        }
      }
  }
  EXPECT_GE(trials, 10);
  EXPECT_GE(node_only, 24);
}
