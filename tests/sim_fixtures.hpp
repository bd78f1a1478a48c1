#pragma once
// Shared by the simulation tests: SI-consistent motors, random configurations and a seeded
// population of random edges.
#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "armplan/actuation/dc_motor.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "random_robot.hpp"

namespace armplan::test {

/// A preset motor without its voltage and current limits.
inline MotorParams unlimitedMotor(MotorPreset preset = MotorPreset::Geared) {
  MotorParams m = motorPreset(preset);
  m.voltage_limit.reset();
  m.current_limit.reset();
  return m;
}

/// Motor with K_e = K_t (SI-consistent) and an inductance that is stable at dt = 1 ms.
inline MotorParams consistentMotor() {
  MotorParams m = unlimitedMotor();
  m.back_emf_constant = m.torque_constant;
  m.inductance = 5e-3;
  return m;
}

inline std::vector<MotorParams> motors(int n, const MotorParams& m) {
  return std::vector<MotorParams>(static_cast<size_t>(n), m);
}

/// A random configuration inside the joint limits, at most `scale` from zero.
inline Eigen::VectorXd randomConfig(std::mt19937_64& rng, const RobotModel& model, double scale) {
  Eigen::VectorXd q = test::randomVector(rng, model.dof(), scale);
  return q.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
}

/// Trial t of the seeded population of random edges the simulation tests share: a 3-, 6- or
/// 7-DoF chain (t mod 3) with friction on three trials in four, drawn from `rng`; geared motors
/// and quasi-static current on trials 0 and 1 mod 4, thesis motors and dynamic current on the
/// others, no voltage or current limit; regeneration on odd trials; dt = 0.5 ms (random chains
/// with light links and geared motors need steps below 1 ms), less where RK4 needs it.
struct RandomEdgeSetup {
  RobotModel arm;
  MotorParams motor;
  SimulationParams sim;
};

inline RandomEdgeSetup randomEdgeSetup(std::mt19937_64& rng, int trial) {
  const int n = trial % 3 == 0 ? 3 : (trial % 3 == 1 ? 6 : 7);
  RobotModel arm(test::randomChain(rng, n, false, trial % 4 != 0));
  MotorParams m = motorPreset(trial % 4 < 2 ? MotorPreset::Geared : MotorPreset::Thesis);
  m.voltage_limit.reset();
  m.current_limit.reset();
  SimulationParams sp;
  sp.regeneration = trial % 2 == 1;
  sp.electrical = trial % 4 < 2 ? ElectricalModel::QuasiStatic : ElectricalModel::Dynamic;
  // 0.5 ms, or half the largest stable step where the chain needs less (a very light link with
  // Coulomb friction).
  SimulationParams probe = sp;
  probe.dt = 1e-7;
  const EdgeSimulator limits(arm, motors(n, m), {}, probe);
  double stable = limits.mechanicalStepLimit();
  if (sp.electrical == ElectricalModel::Dynamic)
    stable = std::min(stable, limits.stableStepLimit());
  sp.dt = std::min(5e-4, 0.5 * stable);
  return {std::move(arm), m, sp};
}

}  // namespace armplan::test
