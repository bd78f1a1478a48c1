// Motor, RK4 and edge-energy tests against closed forms, the matrix exponential and the energy
// balance of the coupled arm + motor system.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "armplan/actuation/dc_motor.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/sim/edge_batch.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/sim/rk4.hpp"
#include "random_robot.hpp"
#include "sim_fixtures.hpp"

using namespace armplan;

using namespace armplan::test;

TEST(Motor, LockedRotorCurrentIsFirstOrderStep) {
  const MotorParams m = motorPreset(MotorPreset::Thesis);  // L/R = 0.5 s
  const double V = 12.0, dt = 1e-3;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  Rk4Scratch<Eigen::VectorXd> s(1);
  auto f = [&](double, const Eigen::VectorXd& xs, Eigen::VectorXd& dx) {
    dx[0] = motorCurrentRate(m, V, xs[0], 0.0);
  };
  for (int k = 1; k <= 2000; ++k) {
    rk4Step(f, (k - 1) * dt, dt, x, s);
    const double t = k * dt;
    const double exact = V / m.resistance * (1.0 - std::exp(-m.resistance * t / m.inductance));
    ASSERT_NEAR(x[0], exact, 1e-11) << "t = " << t;
  }
}

TEST(Motor, PureInertiaMatchesMatrixExponentialWithOrderFour) {
  // θ̇ = ω, J ω̇ = N K_t i − N² B_m ω, L i̇ = V − R i − K_e N ω; J = N² J_m + J_load.
  MotorParams m = motorPreset(MotorPreset::Thesis);
  m.gear_ratio = 3.0;
  m.rotor_inertia = 0.002;
  const double J = m.gear_ratio * m.gear_ratio * m.rotor_inertia + 0.05, V = 5.0, T = 2.0;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();  // augmented with the constant input V
  A(0, 1) = 1.0;
  A(1, 1) = -m.gear_ratio * m.gear_ratio * m.rotor_viscous / J;
  A(1, 2) = motorJointTorque(m, 1.0) / J;
  A(2, 1) = -m.back_emf_constant * m.gear_ratio / m.inductance;
  A(2, 2) = -m.resistance / m.inductance;
  A(2, 3) = 1.0 / m.inductance;
  Eigen::Vector4d x0(0.1, 0.0, 0.0, V);
  const Eigen::Vector4d exact = (A * T).exp() * x0;

  auto integrate = [&](double dt) {
    Eigen::VectorXd x = x0.head<3>();
    Rk4Scratch<Eigen::VectorXd> s(3);
    auto f = [&](double, const Eigen::VectorXd& xs, Eigen::VectorXd& dx) {
      dx[0] = xs[1];
      dx[1] =
          (motorJointTorque(m, xs[2]) - m.gear_ratio * m.gear_ratio * m.rotor_viscous * xs[1]) / J;
      dx[2] = motorCurrentRate(m, V, xs[2], xs[1]);
    };
    const int steps = static_cast<int>(std::lround(T / dt));
    for (int k = 0; k < steps; ++k) rk4Step(f, k * dt, dt, x, s);
    return (x - exact.head<3>()).norm();
  };
  const double e1 = integrate(0.1), e2 = integrate(0.05), e3 = integrate(0.025);
  EXPECT_LT(integrate(1e-3), 1e-9 * exact.head<3>().norm());
  EXPECT_NEAR(e1 / e2, 16.0, 4.0);
  EXPECT_NEAR(e2 / e3, 16.0, 4.0);
}

TEST(Profile, QuinticRespectsLimitsAndIsRestToRest) {
  const RobotModel model(planarArm({1.0, 0.8}, {1.0, 1.0}));
  Eigen::VectorXd q0(2), q1(2);
  q0 << 0.2, -0.5;
  q1 << 1.4, 0.1;
  const double T = quinticDuration(model, q0, q1, 0.1);
  const QuinticProfile p(q0, q1, T);
  Eigen::VectorXd q(2), qd(2), qdd(2);
  double vmax = 0.0, amax = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    p.evaluate(T * k / 2000.0, q, qd, qdd);
    vmax = std::max(vmax, qd.cwiseAbs().maxCoeff());
    amax = std::max(amax, qdd.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(vmax, 1.0 + 1e-9);
  EXPECT_LE(amax, 2.0 + 1e-9);
  EXPECT_GT(std::max(vmax / 1.0, amax / 2.0), 0.999);  // one limit is active
  p.evaluate(0.0, q, qd, qdd);
  EXPECT_EQ(q, q0);
  EXPECT_EQ(qd.norm(), 0.0);
  p.evaluate(T, q, qd, qdd);
  EXPECT_NEAR((q - q1).norm(), 0.0, 1e-15);
  EXPECT_EQ(qd.norm(), 0.0);
  // Finite differences of position give the velocity.
  Eigen::VectorXd qa(2), qb(2), tmp(2);
  const double t = 0.37 * T, h = 1e-6;
  p.evaluate(t + h, qa, tmp, tmp);
  p.evaluate(t - h, qb, tmp, tmp);
  p.evaluate(t, q, qd, qdd);
  EXPECT_NEAR(((qa - qb) / (2 * h) - qd).norm(), 0.0, 1e-7);
}

TEST(EdgeSimulator, EnergyBalanceOnRandomEdges) {
  std::mt19937_64 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int n = trial % 2 == 0 ? 3 : 6;
    const RobotModel arm(test::randomChain(rng, n, false));
    SimulationParams sp;
    sp.regeneration = true;
    sp.regeneration_efficiency = 1.0;
    const EdgeSimulator sim(arm, motors(n, consistentMotor()), {}, sp);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const EdgeResult r = sim.simulate(ws, q0, q1);
    ASSERT_TRUE(r.ok()) << toString(r.status) << " trial " << trial;
    Workspace dws(sim.model());
    const double dPE =
        potentialEnergy(sim.model(), dws, r.final_q) - potentialEnergy(sim.model(), dws, q0);
    const double KE = kineticEnergy(sim.model(), dws, r.final_q, r.final_qd);
    double magnetic = 0.0, drawn = 0.0;
    for (int j = 0; j < n; ++j) {
      const double L = sim.motors()[static_cast<size_t>(j)].inductance;
      const double m0 = 0.5 * L * r.initial_current[j] * r.initial_current[j];
      magnetic += 0.5 * L * r.final_current[j] * r.final_current[j] - m0;
      drawn += r.joint_energy[j];
    }
    const double losses = r.copper_loss.sum() + r.friction_loss.sum();
    const double rhs = losses + dPE + KE + magnetic;
    const double scale = losses + std::abs(dPE) + KE + std::abs(magnetic);
    EXPECT_NEAR(drawn, rhs, 1e-3 * scale) << "trial " << trial << " n " << n;
    EXPECT_GT(r.copper_loss.minCoeff(), 0.0);
    ++checked;
  }
  EXPECT_EQ(checked, 24);
}

TEST(EdgeSimulator, PathEnergyCountsTheEnergizingOnce) {
  // Along a path the current is continuous: each edge ends at rest with the next node's holding
  // current. The supply energy of the whole path, energizeEnergy(first node) plus the sum of the
  // edges, must then balance the path's losses, its potential rise and the final magnetic
  // energy, with no ½·L·i² counted again at interior nodes.
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 3 + trial % 2;
    const RobotModel arm(test::randomChain(rng, n, false));
    MotorParams m = consistentMotor();
    m.inductance = 50e-3;
    SimulationParams sp;
    sp.dt = 0.5e-3;
    sp.regeneration = true;
    sp.regeneration_efficiency = 1.0;
    const EdgeSimulator sim(arm, motors(n, m), {}, sp);
    ASSERT_EQ(sim.electricalModel(), ElectricalModel::Dynamic);
    EdgeWorkspace ws(sim);
    Workspace dws(sim.model());
    std::vector<Eigen::VectorXd> nodes;
    for (int k = 0; k < 5; ++k) nodes.push_back(randomConfig(rng, arm, 1.2));
    double drawn = sim.energizeEnergy(ws, nodes[0]), losses = 0.0, interior_magnetic = 0.0;
    EdgeResult last;
    for (size_t k = 1; k < nodes.size(); ++k) {
      const EdgeResult r = sim.simulate(ws, nodes[k - 1], nodes[k]);
      ASSERT_TRUE(r.ok()) << toString(r.status) << " trial " << trial;
      if (k > 1) {
        // Continuity: this edge starts with the current the previous one ended with.
        for (int j = 0; j < n; ++j)
          EXPECT_NEAR(r.initial_current[j], last.final_current[j],
                      2e-2 * std::abs(r.initial_current[j]) + 1e-3);
        interior_magnetic += sim.energizeEnergy(ws, nodes[k - 1]);
      }
      drawn += r.energy;
      losses += r.copper_loss.sum() + r.friction_loss.sum();
      last = r;
    }
    double magnetic_end = 0.0;
    for (int j = 0; j < n; ++j)
      magnetic_end += 0.5 * m.inductance * last.final_current[j] * last.final_current[j];
    const double dPE = potentialEnergy(sim.model(), dws, last.final_q) -
                       potentialEnergy(sim.model(), dws, nodes[0]);
    const double KE = kineticEnergy(sim.model(), dws, last.final_q, last.final_qd);
    const double rhs = losses + dPE + KE + magnetic_end;
    const double tol = 2e-4 * (losses + std::abs(dPE) + KE + magnetic_end);
    EXPECT_NEAR(drawn, rhs, tol) << "trial " << trial;
    // Counting ½·L·i² again at every interior node would break the balance.
    EXPECT_GT(interior_magnetic, 5.0 * tol) << "trial " << trial;
  }
}

TEST(EdgeSimulator, PlantMismatchIsIntegratedAndKeepsTheEnergyBalance) {
  // The controller inverts the model; the integrated plant carries an unmodelled payload,
  // heavier links and more friction. The plant's energy balance must close (losses, potential
  // and kinetic energy of the plant, not of the model), the nominal energy must say it is not
  // exact, and the extra load must cost energy on lifting edges. The PD law has no integral
  // action, so it settles off the goal by about k_p⁻¹·Δg: the tolerance allows for it.
  std::mt19937_64 rng(31);
  ControllerParams cp;
  cp.position_tolerance = 0.02;
  int lifting = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const int n = trial % 2 == 0 ? 3 : 6;
    const RobotModel arm(test::randomChain(rng, n, false));
    SimulationParams sp;
    sp.dt = 0.5e-3;
    sp.regeneration = true;
    sp.regeneration_efficiency = 1.0;
    const EdgeSimulator ideal(arm, motors(n, consistentMotor()), cp, sp);
    sp.plant.payload_mass = 0.3;
    sp.plant.payload_com = Eigen::Vector3d(0.05, 0.0, 0.02);
    sp.plant.mass_scale = 1.15;
    sp.plant.friction_scale = 1.5;
    const EdgeSimulator sim(arm, motors(n, consistentMotor()), cp, sp);
    double model_mass = 0.0, plant_mass = 0.0;
    for (int j = 0; j < n; ++j) {
      model_mass += sim.model().body(j).mass;
      plant_mass += sim.plant().body(j).mass;
      EXPECT_DOUBLE_EQ(sim.plant().joint(j).viscous_friction,
                       1.5 * sim.model().joint(j).viscous_friction);
    }
    EXPECT_NEAR(plant_mass,
                1.15 * (model_mass - arm.spec().payload.mass) + arm.spec().payload.mass + 0.3,
                1e-12 * plant_mass);
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.2), q1 = randomConfig(rng, arm, 1.2);
    const EdgeResult r = sim.simulate(ws, q0, q1);
    ASSERT_TRUE(r.ok()) << toString(r.status) << " trial " << trial;
    const NominalEnergy nom = sim.nominalEnergy(ws, q0, q1);
    EXPECT_FALSE(nom.exact);
    const NominalEnergy nom_ideal = ideal.nominalEnergy(ws, q0, q1);
    EXPECT_TRUE(nom_ideal.exact);
    EXPECT_NEAR(nom.energy, nom_ideal.energy,
                1e-12 * std::abs(nom.energy));  // the model is unchanged
    Workspace dws(sim.plant());
    const double dPE =
        potentialEnergy(sim.plant(), dws, r.final_q) - potentialEnergy(sim.plant(), dws, q0);
    const double KE = kineticEnergy(sim.plant(), dws, r.final_q, r.final_qd);
    double magnetic = 0.0;
    for (int j = 0; j < n; ++j) {
      const double L = sim.motors()[static_cast<size_t>(j)].inductance;
      magnetic +=
          0.5 * L *
          (r.final_current[j] * r.final_current[j] - r.initial_current[j] * r.initial_current[j]);
    }
    const double losses = r.copper_loss.sum() + r.friction_loss.sum();
    EXPECT_NEAR(r.energy, losses + dPE + KE + magnetic,
                1e-3 * (losses + std::abs(dPE) + KE + std::abs(magnetic)))
        << "trial " << trial;
    const double model_dPE =
        potentialEnergy(sim.model(), dws, q1) - potentialEnergy(sim.model(), dws, q0);
    if (model_dPE > 0.2 * nom.energy) {
      ++lifting;
      EXPECT_GT(r.energy, nom.energy) << "trial " << trial;
    }
  }
  EXPECT_GT(lifting, 0);
}

TEST(EdgeSimulator, PlantMismatchIsValidated) {
  const RobotModel arm(planarArm({0.5, 0.4}, {2.0, 1.5}));
  for (int k = 0; k < 4; ++k) {
    SimulationParams sp;
    if (k == 0) sp.plant.payload_mass = -1.0;
    if (k == 1) sp.plant.mass_scale = 0.0;
    if (k == 2) sp.plant.friction_scale = std::numeric_limits<double>::quiet_NaN();
    if (k == 3) sp.plant.payload_com.x() = std::numeric_limits<double>::infinity();
    EXPECT_THROW(EdgeSimulator(arm, motors(2, consistentMotor()), {}, sp), Error) << k;
  }
}

TEST(EdgeSimulator, ConsistentHeuristicBoundHolds) {
  std::mt19937_64 rng(11);
  for (MotorPreset preset : {MotorPreset::Thesis, MotorPreset::Geared}) {
    const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}));
    SimulationParams sp;
    sp.electrical = ElectricalModel::Auto;
    const MotorParams m = unlimitedMotor(preset);
    const EdgeSimulator sim(arm, motors(3, m), {}, sp);
    EdgeWorkspace ws(sim);
    Workspace dws(sim.model());
    const double kappa = sim.energyBoundFactor();
    EXPECT_GT(kappa, 0.0);
    for (int e = 0; e < 30; ++e) {
      const Eigen::VectorXd q0 = randomConfig(rng, arm, 2.0), q1 = randomConfig(rng, arm, 2.0);
      const EdgeResult r = sim.simulate(ws, q0, q1);
      ASSERT_TRUE(r.ok()) << toString(r.status);
      const double rise =
          potentialEnergy(sim.model(), dws, q1) - potentialEnergy(sim.model(), dws, q0);
      EXPECT_GE(r.energy, kappa * std::max(0.0, rise)) << "edge " << e;
      EXPECT_TRUE(std::isfinite(r.energy));
      EXPECT_GT(r.energy, 0.0);
    }
  }
}

TEST(EdgeSimulator, UnstableStepIsRefusedWithTheLimit) {
  const RobotModel arm(planarArm({0.5, 0.4}, {1.0, 1.0}));
  const MotorParams m = motorPreset(MotorPreset::Geared);  // L/R = 0.284 ms
  try {
    const EdgeSimulator sim(arm, motors(2, m));
    FAIL() << "dt = 1 ms with L/R = 0.28 ms must be refused";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unstable"), std::string::npos) << what;
    EXPECT_NE(what.find("0.000792"), std::string::npos) << what;  // 2.785 · 0.33e-3 / 1.16 s
    EXPECT_NE(what.find("quasi_static"), std::string::npos) << what;
  }
  SimulationParams sp;
  sp.electrical = ElectricalModel::Auto;
  EXPECT_EQ(EdgeSimulator(arm, motors(2, m), {}, sp).electricalModel(),
            ElectricalModel::QuasiStatic);
  sp.dt = 5e-4;
  EXPECT_EQ(EdgeSimulator(arm, motors(2, m), {}, sp).electricalModel(), ElectricalModel::Dynamic);
  EXPECT_THROW(EdgeSimulator(arm, motors(3, m)), Error);  // one motor per joint
  MotorParams bad = m;
  bad.resistance = -1.0;
  EXPECT_THROW(EdgeSimulator(arm, motors(2, bad), {}, sp), Error);
  // The mechanical loop: the PUMA 560's Coulomb friction smoothed over 1e-3 rad/s has a slope
  // at rest that needs steps below 0.25 ms; refused at 2 ms with the joint, the term and the
  // limit, accepted below the limit it reports, and at 2 ms with the default smoothing.
  RobotSpec puma = puma560();
  puma.coulomb_epsilon = 1e-3;
  SimulationParams qs;
  qs.dt = 2e-3;
  qs.electrical = ElectricalModel::QuasiStatic;
  try {
    const EdgeSimulator sim(RobotModel(puma), motors(6, m), {}, qs);
    FAIL() << "dt = 2 ms must be refused for eps = 1e-3";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("joint 1"), std::string::npos) << what;
    EXPECT_NE(what.find("friction"), std::string::npos) << what;
    EXPECT_NE(what.find("coulomb_epsilon"), std::string::npos) << what;
  }
  qs.dt = 2e-4;
  const EdgeSimulator fine(RobotModel(puma), motors(6, m), {}, qs);
  EXPECT_GT(fine.mechanicalStepLimit(), 2e-4);
  EXPECT_LT(fine.mechanicalStepLimit(), 2.5e-4);
  qs.dt = 2e-3;
  EXPECT_NO_THROW(EdgeSimulator(RobotModel(puma560()), motors(6, m), {}, qs));
  // Quasi-static current: the default scenario's geared wrist joint has a back-EMF pole near
  // 400 1/s (coupled through D(q)), so 10 ms is refused and 6 ms (every edge succeeds) is not.
  const Scenario def = parseScenario(defaultScenarioYaml(), "default");
  SimulationParams coarse = def.simulation;
  coarse.dt = 0.01;
  coarse.electrical = ElectricalModel::QuasiStatic;
  EXPECT_THROW(EdgeSimulator(RobotModel(def.robot), def.motors, def.controller, coarse), Error);
  coarse.dt = 0.006;
  EXPECT_NO_THROW(EdgeSimulator(RobotModel(def.robot), def.motors, def.controller, coarse));
}

TEST(EdgeSimulator, StiffModeWithinOnePercentOfFineReference) {
  const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}));
  const MotorParams m = motorPreset(MotorPreset::Geared);
  SimulationParams stiff;
  stiff.electrical = ElectricalModel::QuasiStatic;
  SimulationParams fine;
  fine.dt = 1e-5;
  const EdgeSimulator coarse(arm, motors(3, m), {}, stiff);
  const EdgeSimulator reference(arm, motors(3, m), {}, fine);
  EdgeWorkspace wc(coarse), wr(reference);
  std::mt19937_64 rng(3);
  for (int e = 0; e < 2; ++e) {
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const EdgeResult a = coarse.simulate(wc, q0, q1);
    const EdgeResult b = reference.simulate(wr, q0, q1);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(a.energy, b.energy, 0.01 * b.energy) << "edge " << e;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a.joint_energy[j], b.joint_energy[j], 0.01 * b.energy);
  }
}

TEST(EdgeSimulator, LiftingALoadCostsMoreAndShoulderWorksHardest) {
  RobotSpec spec = planarArm({0.6, 0.5, 0.4}, {3.0, 2.0, 1.0}, 0.03);
  spec.payload.mass = 1.0;
  const RobotModel arm(spec);
  SimulationParams sp;
  sp.electrical = ElectricalModel::QuasiStatic;
  const EdgeSimulator sim(arm, motors(3, motorPreset(MotorPreset::Geared)), {}, sp);
  EdgeWorkspace ws(sim);
  Eigen::VectorXd low(3), high(3);
  low << -1.2, 0.3, 0.2;    // hanging forward and low
  high << 0.6, -0.3, -0.2;  // raised
  const EdgeResult up = sim.simulate(ws, low, high);
  const EdgeResult down = sim.simulate(ws, high, low);
  ASSERT_TRUE(up.ok() && down.ok());
  EXPECT_GT(up.energy, down.energy * 1.2);
  for (const EdgeResult* r : {&up, &down}) {
    EXPECT_GT(r->joint_energy[0], r->joint_energy[1]);
    EXPECT_GT(r->joint_energy[1], r->joint_energy[2]);
  }
}

TEST(EdgeSimulator, TooWeakMotorsFailInsteadOfReportingEnergy) {
  RobotSpec spec = planarArm({0.6, 0.5, 0.4}, {3.0, 2.0, 1.0});
  const RobotModel arm(spec);
  SimulationParams sp;
  sp.electrical = ElectricalModel::QuasiStatic;
  MotorParams weak = motorPreset(MotorPreset::Geared);
  weak.voltage_limit = 0.3;  // cannot drive the holding current of joint 1
  const EdgeSimulator sim(arm, motors(3, weak), {}, sp);
  EdgeWorkspace ws(sim);
  Eigen::VectorXd q0(3), q1(3);
  q0 << -0.5, 0.2, 0.1;
  q1 << 0.5, -0.2, 0.1;
  const EdgeResult r = sim.simulate(ws, q0, q1);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(std::isinf(r.energy));
  EXPECT_TRUE(r.saturated);

  MotorParams limited = motorPreset(MotorPreset::Geared);
  limited.current_limit = 0.5;
  const EdgeSimulator sim2(arm, motors(3, limited), {}, sp);
  EdgeWorkspace ws2(sim2);
  const EdgeResult r2 = sim2.simulate(ws2, q0, q1);
  EXPECT_EQ(r2.status, EdgeStatus::CurrentLimit);
  EXPECT_TRUE(std::isinf(r2.energy));

  // The thesis's P law has no gravity compensation: with its weak motors the arm sags.
  ControllerParams p;
  p.law = ControlLaw::ThesisP;
  const EdgeSimulator sim3(arm, motors(3, motorPreset(MotorPreset::Thesis)), p);
  EdgeWorkspace ws3(sim3);
  const EdgeResult r3 = sim3.simulate(ws3, q0, q1);
  EXPECT_FALSE(r3.ok());
  EXPECT_TRUE(std::isinf(r3.energy));
}

TEST(EdgeSimulator, TraceIsConsistentWithResult) {
  const RobotModel arm(planarArm({0.5, 0.4}, {1.0, 1.0}));
  const EdgeSimulator sim(arm, motors(2, motorPreset(MotorPreset::Thesis)));
  EdgeWorkspace ws(sim);
  EdgeTrace trace;
  Eigen::VectorXd q0(2), q1(2);
  q0 << 0.0, 0.5;
  q1 << 0.8, -0.2;
  const EdgeResult r = sim.simulate(ws, q0, q1, &trace);
  ASSERT_TRUE(r.ok()) << toString(r.status);
  ASSERT_EQ(trace.samples(), static_cast<size_t>(r.steps + 1));
  EXPECT_DOUBLE_EQ(trace.t.back(), r.duration);
  EXPECT_NEAR(trace.energy[trace.energy.size() - 2] + trace.energy.back(), r.energy,
              1e-9 * r.energy);
  EXPECT_NEAR(trace.q[0], q0[0], 0.0);
  EXPECT_NEAR(trace.q[trace.q.size() - 2], q1[0], 1e-3);
  for (size_t k = 1; k < trace.samples(); ++k)
    for (int j = 0; j < 2; ++j)
      EXPECT_GE(trace.energy[k * 2 + j], trace.energy[(k - 1) * 2 + j]);  // no regeneration
  // The same edge without a trace gives bit-identical numbers.
  const EdgeResult again = sim.simulate(ws, q0, q1);
  EXPECT_EQ(again.energy, r.energy);
  EXPECT_GE(r.duration, r.motion_duration);
  EXPECT_LT(r.max_tracking_error, 0.05);
}

TEST(EdgeBatch, ThreadCountDoesNotChangeResults) {
  // RK4 for every edge (eager) and nominal energies (lazy, the default): the same numbers for
  // any thread count, equal to the single-edge calls. Most edges are followed by their reverse
  // (priced together from one set of dynamics calls), some not.
  const RobotModel arm(puma560());
  for (const EnergyEvaluation mode : {EnergyEvaluation::Eager, EnergyEvaluation::Lazy}) {
    SimulationParams sp;
    sp.electrical = ElectricalModel::QuasiStatic;
    sp.evaluation = mode;
    const EdgeSimulator sim(arm, motors(6, motorPreset(MotorPreset::Geared)), {}, sp);
    std::mt19937_64 rng(5);
    const int nodes = 16;
    Eigen::MatrixXd configs(6, nodes);
    for (int c = 0; c < nodes; ++c) configs.col(c) = randomConfig(rng, arm, 1.0);
    std::vector<EdgeEndpoints> edges;
    for (int a = 0; a < nodes; ++a)
      for (int b : {(a + 1) % nodes, (a + 7) % nodes}) {
        edges.push_back({a, b});
        if (a % 5 != 0) edges.push_back({b, a});
      }
    const EdgeEnergies one = simulateEdges(sim, configs, edges, 1);
    size_t calls = 0;
    const EdgeEnergies two =
        simulateEdges(sim, configs, edges, 2, [&](size_t, size_t) { ++calls; });
    const EdgeEnergies many = simulateEdges(sim, configs, edges, 0);
    EXPECT_GT(calls, 0u);
    ASSERT_EQ(one.size(), edges.size());
    for (size_t e = 0; e < edges.size(); ++e) {
      EXPECT_EQ(one.energy[e], two.energy[e]);
      EXPECT_EQ(one.energy[e], many.energy[e]);
      EXPECT_EQ(one.duration[e], two.duration[e]);
      EXPECT_EQ(one.simulated[e], two.simulated[e]);
    }
    EXPECT_EQ(one.joint_energy, two.joint_energy);
    EXPECT_EQ(one.joint_energy, many.joint_energy);
    // The batch equals single calls: RK4 where it simulated, else the nominal energy.
    EdgeWorkspace ws(sim);
    int nominal = 0;
    for (size_t e = 0; e < edges.size(); ++e) {
      const auto q0 = configs.col(edges[e].from), q1 = configs.col(edges[e].to);
      if (one.simulated[e]) {
        EXPECT_EQ(sim.simulate(ws, q0, q1).energy, one.energy[e]) << "edge " << e;
      } else {
        ++nominal;
        EXPECT_EQ(sim.nominalEnergy(ws, q0, q1).energy, one.energy[e]) << "edge " << e;
      }
    }
    EXPECT_EQ(nominal, mode == EnergyEvaluation::Eager ? 0 : static_cast<int>(edges.size()));
    EXPECT_THROW((void)simulateEdges(sim, configs, std::vector<EdgeEndpoints>{{0, nodes}}), Error);
  }
}

TEST(EdgeSimulator, RegenerationCountsNegativePowerByEfficiency) {
  const RobotModel arm(planarArm({0.6, 0.5, 0.4}, {3.0, 2.0, 1.0}));
  Eigen::VectorXd high(3), low(3);
  high << 0.8, 0.2, 0.1;
  low << -1.0, 0.2, 0.1;  // lowering: gravity does work, the motors brake
  double previous = std::numeric_limits<double>::infinity();
  for (double eta : {-1.0, 0.5, 1.0}) {
    SimulationParams sp;
    sp.dt = 5e-4;  // this arm's light wrist with geared motors needs steps below 1 ms
    sp.electrical = ElectricalModel::QuasiStatic;
    sp.regeneration = eta >= 0.0;
    sp.regeneration_efficiency = std::max(eta, 0.0);
    MotorParams m = motorPreset(MotorPreset::Geared);
    m.resistance = 0.1;  // back-EMF exceeds R·i while lowering: the motor generates
    const EdgeSimulator sim(arm, motors(3, m), {}, sp);
    EdgeWorkspace ws(sim);
    const EdgeResult r = sim.simulate(ws, high, low);
    ASSERT_TRUE(r.ok());
    EXPECT_LT(r.energy, previous) << "eta " << eta;  // more recovery, less net energy
    previous = r.energy;
  }
}
