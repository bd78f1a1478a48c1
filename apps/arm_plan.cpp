// arm_plan: runs armplan scenarios (a thin command line over the library).
//
//   arm_plan                      run the embedded default scenario into a fresh folder
//   arm_plan run FILE [options]   run a scenario file
//   arm_plan check FILE           validate a scenario without planning
//   arm_plan compare FILE         all three planners on the same roadmap and events
//
// Exit codes: 0 ok, 1 no path to the goal, 2 bad input (message names file:line:col: field),
// 3 internal inconsistency (e.g. planners disagree).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "armplan/error.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "cli_args.hpp"

using namespace armplan;
using armplan::cli::Args;

namespace {

constexpr const char* kUsage = R"(usage: arm_plan [COMMAND] [FILE] [OPTIONS]

Plans energy-optimal, collision-free motions of a robot arm and replans when the world changes.

commands:
  (none)          run the built-in default scenario into a fresh output folder
  run FILE        run a scenario file
  check FILE      validate a scenario (syntax, values, start/goal, dt, roadmap file) only
  compare FILE    run MPD* Lite, D* Lite and A* on the same roadmap and events; print a table

Run `arm_plan COMMAND --help` for the options of a command. Exit codes: 0 ok, 1 no path,
2 bad input, 3 internal inconsistency.
)";

constexpr const char* kRunHelp = R"(usage: arm_plan run FILE [OPTIONS]

Builds (or loads) the roadmap, plans, executes the path with the scenario's events and writes
summary.json, path.csv, trajectory.csv, SVG plots (and roadmap.json on request) into a folder.

options:
  --out DIR          output folder (default: a fresh folder named after the scenario)
  --planner NAME     mpdstar | dstar | astar (default: the scenario's, else mpdstar)
  --threads N        worker threads for roadmap checks and energies (0 = all cores)
  --seed S           roadmap sampling seed (overrides roadmap.seed)
  --roadmap FILE     roadmap cache: loaded if it matches the setup, else built and saved
  --roadmap-json     also write roadmap.json (all nodes and edges with costs)
  --force            overwrite existing outputs and rebuild a stale roadmap file
  --budget FACTOR    scale the work limits (docs/scenario.md, "Limits") by FACTOR
  --quiet            no console summary and no progress bar
  -h, --help         this help
)";

constexpr const char* kCheckHelp = R"(usage: arm_plan check FILE [--roadmap FILE]

Parses and validates FILE: YAML syntax, unknown keys, types, ranges, the robot and motors, a
stable dt, start and goal (collision-free; a goal tip must be reachable by IK), and that an
existing roadmap file matches the setup. Prints "ok" and exits 0, or the error and exits 2.
)";

constexpr const char* kCompareHelp = R"(usage: arm_plan compare FILE [OPTIONS]

Runs MPD* Lite, D* Lite and A* on the same roadmap with the same events and prints a table like
the thesis's Tables 4.3/4.4 (nodes, path length, time, expansions, max open list). The three
path costs must be identical (exit 3 otherwise).

options:
  --out DIR          also write compare.txt and one summary per planner into DIR
  --threads N, --seed S, --roadmap FILE, --force   as for `run`
  -h, --help         this help
)";

[[noreturn]] void usageError(const std::string& msg) {
  std::cerr << "arm_plan: " << msg << "\n(run `arm_plan --help` for usage)\n";
  std::exit(2);
}

ExecutionOptions options(const Args& a) {
  ExecutionOptions o;
  o.planner = a.planner;
  o.threads = a.threads;
  o.seed = a.seed;
  o.roadmap_file = a.roadmap;
  o.force = a.force;
  o.budget_scale = a.budget;
  if (!a.quiet && ::isatty(STDERR_FILENO))
    o.progress = stderrProgress(1.0);  // a bar, not log lines
  return o;
}

Scenario load(const Args& a) {
  if (a.file) return loadScenario(*a.file);
  return parseScenario(defaultScenarioYaml(), "<default scenario>");
}

int run(const Args& a) {
  Scenario s = load(a);
  if (a.roadmap_json) s.outputs.roadmap_json = true;
  const ExecutionOptions o = options(a);
  // The folder and the files the run will write are checked before the (long) work, and with
  // --force the previous run's outputs are removed, so a failing run leaves no summary.
  OutputFolder folder(a.out ? *a.out : freshOutputFolder(s.name), outputFiles(s), a.force);
  folder.open();
  const auto setup = prepare(s, o);
  const RunResult r = execute(s, *setup, a.planner.value_or(s.planner));
  if (!a.quiet) std::cout << consoleSummary(s, *setup, r);
  const auto files = writeOutputs(folder, s, *setup, r);
  if (!a.quiet) std::cout << "outputs    " << folder.dir() << "/ (" << files.size() << " files)\n";
  return r.reachedGoal() ? 0 : 1;
}

int check(const Args& a) {
  const Scenario s = load(a);
  const auto [q0, q1] = validateSetup(s, options(a));
  std::cout << "ok: " << (a.file ? *a.file : std::string("<default scenario>")) << " (" << s.name
            << ", " << s.robot.joints.size() << " DoF, " << s.world.obstacles.size()
            << " obstacles, " << s.world.hazards.size() << " hazard zones, " << s.events.size()
            << " events)\n";
  return 0;
}

int compare(const Args& a) {
  const Scenario s = load(a);
  const ExecutionOptions o = options(a);
  std::optional<OutputFolder> folder;
  if (a.out) {
    std::vector<std::string> files = {"compare.txt"};
    for (PlannerKind k : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar})
      files.push_back(std::string("summary_") + plannerName(k) + ".json");
    folder.emplace(*a.out, files, a.force);
  }
  if (folder) folder->open();
  const auto setup = prepare(s, o);
  std::vector<RunResult> runs;
  for (PlannerKind k : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar})
    runs.push_back(execute(s, *setup, k));
  const std::string table = compareTable(*setup, runs);
  std::cout << "scenario " << s.name << ": " << setup->roadmap.numNodes() << " nodes, roadmap "
            << setup->roadmap_source << " in " << setup->preprocessing_seconds << " s\n"
            << table;
  bool same = true;
  for (const RunResult& r : runs) {
    const auto close = [](double x, double y) {
      return (std::isinf(x) && std::isinf(y)) ||
             std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y));
    };
    same = same && close(r.initial_cost, runs[0].initial_cost) && close(r.cost, runs[0].cost) &&
           r.reachedGoal() == runs[0].reachedGoal();
  }
  std::cout << (same ? "identical path costs: yes\n" : "identical path costs: NO\n");
  if (folder) {
    folder->write("compare.txt", table);
    for (const RunResult& r : runs)
      folder->write(std::string("summary_") + plannerName(r.planner) + ".json",
                    summaryJson(s, *setup, r));
  }
  if (!same) {
    std::cerr << "arm_plan: the planners returned different path costs\n";
    return 3;
  }
  return runs[0].reachedGoal() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    a = cli::parseArgs(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const cli::UsageError& e) {
    usageError(e.what());
  }
  if (a.help) {
    std::cout << (a.command == "run"       ? kRunHelp
                  : a.command == "check"   ? kCheckHelp
                  : a.command == "compare" ? kCompareHelp
                                           : kUsage);
    return 0;
  }
  try {
    if (a.command == "check") return check(a);
    if (a.command == "compare") return compare(a);
    return run(a);
  } catch (const Error& e) {
    std::cerr << "arm_plan: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {  // the user's paths, not a bug
    std::cerr << "arm_plan: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "arm_plan: internal error: " << e.what() << "\n";
    return 3;
  }
}
