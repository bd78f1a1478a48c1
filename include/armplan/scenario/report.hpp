#pragma once
/// \file
/// Outputs of a run: console summary, summary.json, path.csv, trajectory.csv, roadmap.json,
/// SVG plots (workspace projection, joint angles and cumulative energy per joint vs time) and
/// the viewer page (viewer.hpp).
/// Thread safety: the functions read their arguments and share no state; two reports into one
/// folder at once are not supported.

#include <string>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// Time series of the executed motion, edge after edge (row-major, k·dof + j).
struct ARMPLAN_API Trajectory {
  int dof = 0;
  std::vector<double> t;
  std::vector<double> q, qd, current, voltage, energy;
  [[nodiscard]] size_t samples() const { return t.size(); }
};

/// Re-simulates the executed edges with traces (or samples the reference without energies).
[[nodiscard]] ARMPLAN_API Trajectory executedTrajectory(const Setup& setup, const RunResult& run);

/// Multi-line console summary of one run.
[[nodiscard]] ARMPLAN_API std::string consoleSummary(const Scenario& s, const Setup& setup,
                                                     const RunResult& run);

/// summary.json text.
[[nodiscard]] ARMPLAN_API std::string summaryJson(const Scenario& s, const Setup& setup,
                                                  const RunResult& run);

/// Files this run writes into its output folder (declared to OutputFolder).
[[nodiscard]] ARMPLAN_API std::vector<std::string> outputFiles(const Scenario& s);

/// Writes every output of the run into `folder` (opened; declared with outputFiles(s)),
/// summary.json last. Returns the paths written.
ARMPLAN_API std::vector<std::string> writeOutputs(OutputFolder& folder, const Scenario& s,
                                                  const Setup& setup, const RunResult& run);

/// The thesis-style comparison table (Tables 4.3/4.4) of runs with different planners.
[[nodiscard]] ARMPLAN_API std::string compareTable(const Setup& setup,
                                                   const std::vector<RunResult>& runs);

/// SVG of the workspace projected on the plane of the world x axis and "up" (−gravity).
[[nodiscard]] ARMPLAN_API std::string workspaceSvg(const Scenario& s, const Setup& setup,
                                                   const RunResult& run);

/// SVG line chart of per-joint series vs time (rows k·dof + j).
[[nodiscard]] ARMPLAN_API std::string seriesSvg(const std::string& title,
                                                const std::string& y_label,
                                                const std::vector<double>& t,
                                                const std::vector<double>& y, int dof);

}  // namespace armplan
