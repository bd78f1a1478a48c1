#pragma once
// Shared by the simulation tests: SI-consistent motors and random configurations.
#include <random>
#include <vector>

#include "armplan/actuation/dc_motor.hpp"
#include "armplan/robot/model.hpp"
#include "random_robot.hpp"

namespace armplan::test {

/// Motor with K_e = K_t (SI-consistent) and an inductance that is stable at dt = 1 ms.
inline MotorParams consistentMotor() {
  MotorParams m = motorPreset(MotorPreset::Geared);
  m.back_emf_constant = m.torque_constant;
  m.inductance = 5e-3;
  m.voltage_limit.reset();
  m.current_limit.reset();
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

}  // namespace armplan::test
