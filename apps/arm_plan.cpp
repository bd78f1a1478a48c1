// arm_plan: runs armplan scenarios (a thin command line over the library).
//
//   arm_plan                      run the embedded default scenario into a fresh folder
//   arm_plan run FILE [options]   run a scenario file
//   arm_plan check FILE           validate a scenario without planning
//   arm_plan compare FILE         all three planners on the same roadmap and events
//   arm_plan bench FILE...        the benchmark harness: JSON, CSV, Markdown report, plots
//   arm_plan acm FILE             the robot's allowed-collision pairs for self-collision checks
//
// Exit codes: 0 ok, 1 no path to the goal, 2 bad input (message names file:line:col: field),
// 3 internal inconsistency (e.g. planners disagree).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "armplan/collision/allowed_pairs.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "bench_harness.hpp"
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
  compare FILE    time MPD* Lite, D* Lite and A* on the same roadmap and events; print a table
  bench FILE...   the benchmark harness: every planner and phase of each scenario, interleaved,
                  and graphs of 10^2 to 10^6 nodes; writes JSON, CSV, a report and plots
  acm FILE        the robot's allowed-collision pairs (links that always touch), as YAML

Run `arm_plan COMMAND --help` for the options of a command. Exit codes: 0 ok, 1 no path,
2 bad input, 3 internal inconsistency.
)";

constexpr const char* kRunHelp = R"(usage: arm_plan run FILE [OPTIONS]

Builds (or loads) the roadmap, plans, executes the path with the scenario's events and writes
summary.json, path.csv, trajectory.csv, SVG plots, view.html (a 3-D viewer of the run; open it
in a browser) and, on request, roadmap.json into a folder.

FILE is a scenario (docs/scenario.md). Its robot is a preset, DH rows or a URDF
(robot: {urdf: arm.urdf, base_link: ..., tip_link: ...}); its obstacles are primitives, prisms
or meshes (shape: mesh, file: part.stl, scale: ...). Files it names are relative to FILE.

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

constexpr const char* kAcmHelp = R"(usage: arm_plan acm FILE [--seed S] [--never]

Finds the link pairs of FILE's robot that touch in at least 99 % of 2000 random configurations
within the joint limits, with the roadmap's padding (collision.padding plus the motion padding
of roadmap.resolution), the way MoveIt's setup assistant does: self-collision checks must skip
them to be usable at all. Prints a collision.allowed_pairs entry to paste into the scenario
(links named by the joint that moves them); adjacent links are never checked anyway.

  --never   also the pairs that touch in none of the samples (faster checks; a pair that
            can touch in a rare configuration is then missed, as with MoveIt's "never")
)";

constexpr const char* kCompareHelp = R"(usage: arm_plan compare FILE [OPTIONS]

Times MPD* Lite, D* Lite and A* on the same roadmap, start, goal and events (the initial plan
and every replan), interleaved, and prints a table like the thesis's Tables 4.3/4.4: path
nodes, cost, plan / search / read-off / update time, expansions, max open list, ratio to A*.
A quick `arm_plan bench` of one scenario without graphs. The path costs must be identical in
every phase (exit 3 otherwise).

options:
  --out DIR          also write compare.txt and bench.json into DIR
  --threads N, --seed S, --roadmap FILE, --force   as for `run`
  -h, --help         this help
)";

constexpr const char* kBenchHelp = R"(usage: arm_plan bench [FILE...] [OPTIONS]

For each scenario, builds (or loads) its roadmap once and replays its initial plan and every
replan for A*, D* Lite and MPD* Lite, interleaved (the order cycles through every permutation
from one sample to the next), each sample timing many runs; then times first searches and
replans on generated 6-D k-NN graphs of 10^2 nodes up to --scaling. Fails (exit 3) if the
planners' path costs differ in any phase. Writes bench.json (schema: docs/bench.schema.json),
bench.csv, scaling.csv, report.md and SVG plots (the thesis's Figures 4.4 and 4.5 and the
scaling plots) into the output folder.

options:
  --out DIR                output folder (default: a fresh folder named bench)
  --repetitions N          timing samples per planner (default 21; 6 with --quick)
  --quick                  6 samples of fewer runs, graphs up to 10^4 nodes
  --scaling N              largest generated graph [nodes] (default 10^6; 10^4 with --quick;
                           0: none)
  --planner NAME           time one planner only (to compare with the interleaved ratios)
  --google-benchmark F     include a Google Benchmark JSON output as tables (repeatable)
  --append F               append a Markdown file to the report (repeatable)
  --image-dir P            path prefix of the plots in report.md (default: none)
  --threads N, --seed S, --roadmap FILE, --force   as for `run`
  -h, --help               this help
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

int acm(const Args& a) {
  const Scenario s = load(a);
  RobotSpec spec = s.robot;
  spec.allowed_collisions.clear();
  const RobotModel model(spec);
  PrmParams prm = s.roadmap;
  AllowedPairsOptions o;
  o.padding = s.collision.padding;
  if (prm.conservative)
    o.padding += motionPadding(CollisionChecker(model, World{}, s.collision), prm.resolution);
  o.seed = a.seed.value_or(1);
  o.never = a.never;
  const auto pairs = allowedCollisionPairs(model, o);
  auto name = [&](int j) { return j == kBaseLink ? std::string("base") : model.joint(j).name; };
  std::cout << "# " << s.robot.name << ": link pairs touching in >= " << 100.0 * o.always
            << (o.never ? " % or in none" : " %") << " of " << o.samples
            << " random configurations with " << o.padding
            << " m of padding\ncollision:\n  allowed_pairs: [";
  for (size_t k = 0; k < pairs.size(); ++k)
    std::cout << (k ? ", " : "") << "[" << name(pairs[k].first) << ", " << name(pairs[k].second)
              << "]";
  std::cout << "]\n";
  // How usable self-collision checking is with them (the same samples).
  RobotSpec with = spec;
  with.allowed_collisions = pairs;
  std::cout << "# in self-collision: " << 100.0 * selfCollisionShare(RobotModel(with), o)
            << " % of the configurations with these pairs allowed, "
            << 100.0 * selfCollisionShare(model, o) << " % without them\n";
  return 0;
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

harness::BenchOptions benchOptions(const Args& a) {
  harness::BenchOptions b;
  b.quick = a.quick || a.command == "compare";
  if (b.quick) {
    b.repetitions = 6;
    b.edge_runs_per_sample = 1e4;
    b.node_runs_per_sample = 5e4;
    b.scaling_max_nodes = 10000;
  }
  if (a.command == "compare") b.scaling_max_nodes = 0;
  if (a.repetitions) b.repetitions = *a.repetitions;
  if (a.scaling) b.scaling_max_nodes = *a.scaling;
  if (a.planner) b.planners = {*a.planner};
  return b;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (ss.str().size() > (64u << 20)) throw Error(path + ": larger than 64 MiB");
  return ss.str();
}

std::string commandLine(int argc, char** argv) {
  std::string c = "arm_plan";
  for (int i = 1; i < argc; ++i) c += std::string(" ") + argv[i];
  return c;
}

/// Every planner on every scenario (and the generated graphs); the report's files.
harness::BenchReport benchmark(const Args& a, const std::string& command) {
  harness::BenchReport report;
  report.machine = harness::thisMachine();
  report.options = benchOptions(a);
  report.command = command;
  if (a.image_dir) report.image_dir = *a.image_dir;
  for (const std::string& f : a.google_benchmark)
    report.google_benchmark.push_back({f, readText(f)});
  for (const std::string& f : a.appendices) report.appendices.push_back({f, readText(f)});
  ExecutionOptions o = options(a);
  for (const std::string& f : a.files) {
    const Scenario s = loadScenario(f);
    const auto setup = prepare(s, o);
    if (!a.quiet && a.command == "bench") std::cerr << "bench: " << s.name << "\n";
    report.scenarios.push_back(harness::benchScenario(s, *setup, report.options));
  }
  if (report.options.scaling_max_nodes > 0) {
    if (a.command == "bench") std::cerr << "bench: generated graphs\n";
    report.scaling = harness::benchScaling(report.options);
  }
  return report;
}

int compare(const Args& a, const std::string& command) {
  std::optional<OutputFolder> folder;
  if (a.out) folder.emplace(*a.out, std::vector<std::string>{"compare.txt", "bench.json"}, a.force);
  if (folder) folder->open();
  Args one = a;
  one.files = {*a.file};
  const harness::BenchReport report = benchmark(one, command);
  const harness::ScenarioBench& b = report.scenarios.front();
  const std::string table = harness::consoleTable(b);
  std::cout << table;
  if (folder) {
    folder->write("compare.txt", table);
    folder->write("bench.json", harness::benchJson(report));
  }
  if (!b.costs_agree) {
    std::cerr << "arm_plan: the planners returned different path costs (" << b.disagreement
              << ")\n";
    return 3;
  }
  return b.phases.front().planners.front().status == PlanStatus::NoPath ? 1 : 0;
}

int bench(const Args& a, const std::string& command) {
  const std::vector<std::string> files = {"bench.json",
                                          "bench.csv",
                                          "scaling.csv",
                                          "report.md",
                                          "fig4_4_open_list.svg",
                                          "fig4_5_time.svg",
                                          "scaling_first_search.svg",
                                          "scaling_replan.svg"};
  OutputFolder folder(a.out ? *a.out : freshOutputFolder("bench"), files, a.force);
  folder.open();
  const harness::BenchReport report = benchmark(a, command);
  for (const harness::ScenarioBench& b : report.scenarios) std::cout << harness::consoleTable(b);
  for (const auto& [name, svg] : harness::benchPlots(report)) folder.write(name, svg);
  if (!report.scenarios.empty()) folder.write("bench.csv", harness::benchCsv(report));
  if (!report.scaling.empty()) folder.write("scaling.csv", harness::scalingCsv(report));
  folder.write("report.md", harness::benchMarkdown(report));
  folder.write("bench.json", harness::benchJson(report));
  std::cout << "outputs    " << folder.dir() << "/\n";
  if (!report.ok()) {
    std::cerr << "arm_plan: the planners returned different path costs\n";
    return 3;
  }
  return 0;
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
                  : a.command == "bench"   ? kBenchHelp
                  : a.command == "acm"     ? kAcmHelp
                                           : kUsage);
    return 0;
  }
  try {
    if (a.command == "check") return check(a);
    if (a.command == "acm") return acm(a);
    if (a.command == "compare") return compare(a, commandLine(argc, argv));
    if (a.command == "bench") return bench(a, commandLine(argc, argv));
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
