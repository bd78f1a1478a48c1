#pragma once
/// \file
/// view.html: a self-contained 3-D viewer of a run (three.js inlined, no network access). It
/// shows the arm's link geometry moving along the executed trajectory, the obstacles and hazard
/// zones as they are in force at each moment, the planned and executed tip paths, the roadmap's
/// node tips, and per-joint electrical power and cumulative energy synchronised with the motion.
/// Everything it draws is what the run wrote or computed here: link poses from the same forward
/// kinematics as the collision checker, at rows of trajectory.csv, and summary.json verbatim.
/// Thread safety: pure function of its arguments.

#include <string>

#include "armplan/config.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"

namespace armplan {

/// Most animation frames in a page: the executed trajectory's rows are thinned to this many.
inline constexpr size_t kViewerMaxFrames = 2000;
/// Most roadmap node tips drawn (every k-th node beyond it).
inline constexpr size_t kViewerMaxNodes = 20000;

/// The page's text. `trajectory` is executedTrajectory(setup, run) (the rows trajectory.csv
/// holds); `summary_json` is summaryJson(s, setup, run).
[[nodiscard]] ARMPLAN_API std::string viewerHtml(const Scenario& s, const Setup& setup,
                                                 const RunResult& run, const Trajectory& trajectory,
                                                 const std::string& summary_json);

}  // namespace armplan
