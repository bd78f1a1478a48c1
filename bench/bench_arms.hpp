#pragma once
// The arms the dynamics and edge-energy benchmarks run on, by degrees of freedom, and their
// simulator.
#include <vector>

#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan::bench {

/// 3: the thesis's planar arm; 6: PUMA 560; anything else: the generic 7-DoF arm.
inline RobotSpec armForDof(int dof) {
  switch (dof) {
    case 3:
      return planarArm({0.4, 0.3, 0.2}, {1.0, 0.8, 0.5});
    case 6:
      return puma560();
    default:
      return generic7Dof();
  }
}

/// Geared motors at every joint, quasi-static current, the default controller and dt: the
/// simulator the energy benchmarks price edges and trajectories with.
inline EdgeSimulator gearedSim(const RobotModel& arm) {
  SimulationParams sp;
  sp.electrical = ElectricalModel::QuasiStatic;
  return EdgeSimulator(
      arm,
      std::vector<MotorParams>(static_cast<size_t>(arm.dof()), motorPreset(MotorPreset::Geared)),
      {}, sp);
}

}  // namespace armplan::bench
