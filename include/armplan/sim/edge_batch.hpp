#pragma once
/// \file
/// Energies of many edges in parallel (oneTBB), one EdgeWorkspace per thread. Every edge is
/// simulated independently, so results are bit-identical for any thread count.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// A directed edge between two columns of a configuration matrix.
struct ARMPLAN_API EdgeEndpoints {
  int from = 0;
  int to = 0;
};

/// Compact per-edge results of a batch (sized edges × dof for the per-joint table).
struct ARMPLAN_API EdgeEnergies {
  int dof = 0;
  std::vector<EdgeStatus> status;
  std::vector<double> energy;           ///< total [J], +∞ on failure
  std::vector<double> duration;         ///< reference duration T [s]
  std::vector<double> settle;           ///< RK4: time after T until lock (0 nominal) [s]
  std::vector<double> peak_current;     ///< [A]
  std::vector<double> joint_energy;     ///< edge e, joint j at e·dof + j [J]
  std::vector<std::uint8_t> simulated;  ///< 1: RK4, 0: the nominal energy
  [[nodiscard]] size_t size() const { return energy.size(); }
};

/// Called on the calling thread between chunks with (edges done, edges total).
using BatchProgress = std::function<void(size_t, size_t)>;

/// Energies of `edges` between columns of `configs` (dof × nodes): simulated with RK4, or with
/// the nominal energy wherever it is exact (EnergyEvaluation::Fast) or within the limits
/// (EnergyEvaluation::Lazy), RK4 elsewhere.
/// `threads` = 0 uses all cores.
/// Throws armplan::Error on an out-of-range endpoint or a wrong row count.
[[nodiscard]] ARMPLAN_API EdgeEnergies simulateEdges(
    const EdgeSimulator& sim, const Eigen::Ref<const Eigen::MatrixXd>& configs,
    std::span<const EdgeEndpoints> edges, int threads = 0, const BatchProgress& progress = {});

}  // namespace armplan
