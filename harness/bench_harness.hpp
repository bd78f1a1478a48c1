#pragma once
// The planner benchmark harness behind `arm_plan bench` and `arm_plan compare`: A*, D* Lite and
// MPD* Lite on the same roadmap, start, goal and event sequence, interleaved, with medians of
// many timed runs; and the three planners on generated k-NN graphs from 10^2 to 10^6 nodes.
// Part of the command line, not of the installed library.
#include <cstdint>
#include <string>
#include <vector>

#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/search/planner.hpp"

namespace armplan::harness {

/// Order statistics of timing samples [s].
struct Spread {
  double median = 0.0, q1 = 0.0, q3 = 0.0, min = 0.0, max = 0.0;
  int samples = 0;
};
/// Spread of `values` (empty: all zero).
[[nodiscard]] Spread spreadOf(std::vector<double> values);

/// What one planner did in one phase (the counts are deterministic; the times are per call).
struct PlannerPhase {
  PlannerKind planner = PlannerKind::AStar;
  PlanStatus status = PlanStatus::NoPath;
  double cost = 0.0;             ///< path cost (+∞ without a path)
  int path_nodes = 0;            ///< nodes of the path found
  SearchStats stats;             ///< expansions, heap operations, open list (times zeroed)
  std::size_t memory_bytes = 0;  ///< planner state after the phase
  Spread plan;                   ///< the whole plan call: search and read-off [s]
  Spread search;                 ///< the search alone [s]
  Spread readoff;                ///< the path read-off alone [s]
  Spread update;                 ///< the world update before the plan (0 for the initial plan) [s]
  /// Plan time over A*'s in the same sample (the planners ran back to back), when A* ran.
  Spread vs_astar;
};

/// The initial plan, or one replan after the events that fired together.
struct Phase {
  std::string name;                 ///< "initial", "replan 1", ...
  std::vector<std::string> events;  ///< event names (empty for the initial plan)
  NodeId start = kNoNode;           ///< where the arm was
  int affected_edges = 0;           ///< edges whose cost the events changed
  std::vector<PlannerPhase> planners;
};

/// One scenario's benchmark.
struct ScenarioBench {
  std::string name, source;
  int nodes = 0, edges = 0;
  int best_path_nodes = 0;  ///< nodes of the initial best path
  double roadmap_seconds = 0.0;
  std::string roadmap_source;
  int samples = 0;          ///< timing samples per planner and phase
  int runs_per_sample = 0;  ///< event sequences replayed (each on a new planner) per sample
  std::vector<Phase> phases;
  bool costs_agree = true;
  std::string disagreement;  ///< which phase and planners differ, when they do
};

/// One planner on one generated graph.
struct ScalingResult {
  PlannerKind planner = PlannerKind::AStar;
  Spread first;      ///< first search from scratch [s]
  Spread replan[3];  ///< after blocking nodes near the robot, near the goal, far from the path
  SearchStats first_stats;
  SearchStats replan_stats[3];
  double cost = 0.0;           ///< first search's path cost
  double replan_cost[3] = {};  ///< each replan's path cost
  std::size_t memory_bytes = 0;
};
inline constexpr const char* kReplanWhere[3] = {"near robot", "near goal", "far"};

/// One generated graph.
struct ScalingPoint {
  int nodes = 0;
  std::int64_t edges = 0;
  int path_nodes = 0;
  int blocked_nodes = 0;
  int samples = 0;
  std::vector<ScalingResult> planners;
  bool costs_agree = true;
};

struct BenchOptions {
  int repetitions = 21;  ///< timing samples per planner, interleaved
  /// A sample replays a scenario's event sequence on ceil(this / directed edges) fresh planners
  /// (4 to 1000), and times ceil(node_runs_per_sample / nodes) searches (1 to 1000) on a
  /// generated graph: counts that depend on the problem only, so that a planner is timed the
  /// same way whichever planners run with it.
  double edge_runs_per_sample = 1e5;
  double node_runs_per_sample = 2e5;
  std::vector<PlannerKind> planners = {PlannerKind::AStar, PlannerKind::DStarLite,
                                       PlannerKind::MPDStarLite};
  int scaling_max_nodes = 1000000;  ///< largest generated graph (0: none); sizes 10^2, 10^3, ...
  bool quick = false;               ///< recorded in the report
};

/// The machine and build the numbers come from.
struct Machine {
  std::string cpu, compiler, flags, build_type, date, version, os;
  int cores = 0;
};
[[nodiscard]] Machine thisMachine();

/// Runs the scenario's event sequence once (MPD* Lite) to fix the phases, then replays it for
/// every planner: each sample times `runs_per_sample` replays, each on a planner created just
/// before (outside the timed region), on threads (and so heaps) of that planner's own, and the
/// planners' order cycles through every permutation from one sample to the next. Costs are
/// compared per phase (the same graph and start for all).
[[nodiscard]] ScenarioBench benchScenario(const Scenario& scenario, const Setup& setup,
                                          const BenchOptions& options);

/// Sets costs_agree and disagreement: every planner's path cost equals the first planner's in
/// every phase (1e-9 relative; +∞ matches +∞).
void checkAgreement(ScenarioBench& bench);

/// The planners on seeded 6-D k-NN graphs (k = 10, asymmetric costs) of 10^2 ... max nodes:
/// first search, and replanning after 10 nodes are blocked near the robot (10 % along the
/// path), near the goal or far from the path, undone between samples.
[[nodiscard]] std::vector<ScalingPoint> benchScaling(const BenchOptions& options);

/// Everything one `arm_plan bench` run measured.
struct BenchReport {
  Machine machine;
  BenchOptions options;
  std::string command;  ///< the command line that produced it
  std::vector<ScenarioBench> scenarios;
  std::vector<ScalingPoint> scaling;
  /// Google Benchmark JSON outputs to include as tables (file name, contents).
  std::vector<std::pair<std::string, std::string>> google_benchmark;
  /// Markdown sections appended to the report as they are (file name, contents).
  std::vector<std::pair<std::string, std::string>> appendices;
  std::string image_dir;          ///< prefix of the plots' paths in the Markdown report
  [[nodiscard]] bool ok() const;  ///< every phase's and graph's costs agree
};

/// The JSON document (schema: docs/bench.schema.json).
[[nodiscard]] std::string benchJson(const BenchReport& report);
/// One row per scenario, phase and planner.
[[nodiscard]] std::string benchCsv(const BenchReport& report);
/// One row per graph size and planner.
[[nodiscard]] std::string scalingCsv(const BenchReport& report);
/// The Markdown report: methodology, machine, the thesis's Tables 4.3 and 4.4 side by side with
/// these numbers, every phase, the scaling tables and the Google Benchmark tables.
[[nodiscard]] std::string benchMarkdown(const BenchReport& report);
/// SVG plots by file name: fig4_4_open_list.svg, fig4_5_time.svg (vs best-path length, when
/// there are scenarios), scaling_first_search.svg and scaling_replan.svg (log-log).
[[nodiscard]] std::vector<std::pair<std::string, std::string>> benchPlots(
    const BenchReport& report);
/// Console table of one scenario (the `compare` view).
[[nodiscard]] std::string consoleTable(const ScenarioBench& bench);

/// The thesis's Tables 4.3 and 4.4 as published (MATLAB R2013a, Intel Core i5-460M 2.53 GHz).
struct ThesisRow {
  int nodes, best_path_nodes;
  double seconds[3];  ///< MPD* Lite, D* Lite, A*
  int open_list[3];   ///< MPD* Lite, D* Lite, A*
};
inline constexpr ThesisRow kThesisRows[5] = {
    {91, 3, {0.125, 0.348, 0.094}, {13, 9, 7}},
    {91, 7, {0.344, 1.553, 0.891}, {56, 155, 208}},
    {91, 10, {1.031, 8.564, 78.125}, {91, 216, 11179}},
    {182, 13, {1.063, 9.678, 593.218}, {102, 344, 20431}},
    {273, 21, {3.047, 40.849, 2450.375}, {271, 1388, 43806}},
};

}  // namespace armplan::harness
