// arm_plan: runs armplan scenarios (a thin command line over the library).
//
//   arm_plan                      run the embedded default scenario into a fresh folder
//   arm_plan run FILE [options]   run a scenario file
//   arm_plan check FILE           validate a scenario without planning
//   arm_plan compare FILE         all three planners on the same roadmap and events
//
// Exit codes: 0 ok, 1 no path to the goal, 2 bad input (message names file:line:col: field),
// 3 internal inconsistency (e.g. planners disagree).
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "armplan/error.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"

using namespace armplan;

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
  --quiet            no console summary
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

struct Args {
  std::string command;
  std::optional<std::string> file, out, roadmap;
  std::optional<PlannerKind> planner;
  std::optional<int> threads;
  std::optional<std::uint64_t> seed;
  bool force = false, roadmap_json = false, quiet = false, help = false;
  double budget = 1.0;  // --budget: scales every work limit
};

[[noreturn]] void usageError(const std::string& msg) {
  std::cerr << "arm_plan: " << msg << "\n(run `arm_plan --help` for usage)\n";
  std::exit(2);
}

long long parseInt(const std::string& flag, const std::string& v, long long lo, long long hi) {
  try {
    size_t used = 0;
    const long long x = std::stoll(v, &used);
    if (used != v.size() || x < lo || x > hi) throw std::out_of_range("range");
    return x;
  } catch (const std::exception&) {
    usageError(flag + " expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
               "], got '" + v + "'");
  }
}

Args parse(int argc, char** argv) {
  Args a;
  std::vector<std::string> v(argv + 1, argv + argc);
  size_t i = 0;
  if (i < v.size() && (v[i] == "run" || v[i] == "check" || v[i] == "compare")) a.command = v[i++];
  auto value = [&](const std::string& flag) {
    if (i + 1 >= v.size()) usageError(flag + " needs a value");
    return v[++i];
  };
  for (; i < v.size(); ++i) {
    const std::string& s = v[i];
    if (s == "-h" || s == "--help")
      a.help = true;
    else if (s == "--out")
      a.out = value(s);
    else if (s == "--roadmap")
      a.roadmap = value(s);
    else if (s == "--planner") {
      try {
        a.planner = plannerFromName(value(s));
      } catch (const Error& e) {
        usageError(e.what());
      }
    } else if (s == "--threads")
      a.threads = static_cast<int>(parseInt(s, value(s), 0, 1024));
    else if (s == "--seed")
      a.seed = static_cast<std::uint64_t>(parseInt(s, value(s), 0, 1ll << 62));
    else if (s == "--force")
      a.force = true;
    else if (s == "--budget") {
      const std::string f = value(s);
      try {
        size_t used = 0;
        a.budget = std::stod(f, &used);
        if (used != f.size() || !(a.budget > 0.0 && a.budget <= 1e6)) throw std::out_of_range(f);
      } catch (const std::exception&) {
        usageError("--budget expects a factor in (0, 1e6], got '" + f + "'");
      }
    } else if (s == "--roadmap-json")
      a.roadmap_json = true;
    else if (s == "--quiet")
      a.quiet = true;
    else if (!s.empty() && s[0] == '-')
      usageError("unknown option '" + s + "'");
    else if (!a.file && !a.command.empty())
      a.file = s;
    else if (a.command.empty())
      usageError("unknown command '" + s + "'");
    else
      usageError("unexpected argument '" + s + "'");
  }
  return a;
}

/// The scenario name as one safe path component: letters, digits, '.', '_' and '-' kept (no
/// leading '.'), everything else '_', at most 64 bytes.
std::string safeName(const std::string& name) {
  std::string out;
  for (const char c : name) {
    if (out.size() >= 64) break;
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                    (c == '.' && !out.empty());
    out += ok ? c : '_';
  }
  return out.empty() ? "scenario" : out;
}

std::string freshFolder(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = "armplan-" + safeName(name) + "-" + stamp, dir = base;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = base + "-" + std::to_string(k);
  return dir;
}

/// Refuses, before any long work, an --out that cannot be an output folder: an existing
/// non-directory, a symlink loop, a path whose parent is not a directory.
void checkOutputFolder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(dir + ": cannot be used as the output folder (" + ec.message() + ")");
  if (fs::exists(st) && !fs::is_directory(st))
    throw Error(dir + ": exists and is not a folder; choose another --out");
  // The nearest existing ancestor must be a folder (the rest is created).
  for (fs::path p = fs::absolute(fs::path(dir)).parent_path(); !fs::exists(st) && !p.empty();
       p = p.parent_path()) {
    const fs::file_status ps = fs::status(p, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw Error(dir + ": cannot be used as the output folder (" + p.string() + ": " +
                  ec.message() + ")");
    if (!fs::exists(ps)) continue;
    if (!fs::is_directory(ps)) throw Error(dir + ": " + p.string() + " is not a folder");
    break;
  }
}

ExecutionOptions options(const Args& a) {
  ExecutionOptions o;
  o.planner = a.planner;
  o.threads = a.threads;
  o.seed = a.seed;
  o.roadmap_file = a.roadmap;
  o.force = a.force;
  o.budget_scale = a.budget;
  o.progress = stderrProgress(1.0);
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
  const std::string dir = a.out ? *a.out : freshFolder(s.name);
  if (a.out) checkOutputFolder(dir);
  if (a.out && !a.force) {  // refuse before the (long) work, not after
    for (const std::string& f : outputFiles(s))
      if (std::filesystem::exists(std::filesystem::path(dir) / f))
        throw Error((std::filesystem::path(dir) / f).string() +
                    ": exists; not overwriting it (use --force)");
  }
  const auto setup = prepare(s, o);
  const RunResult r = execute(s, *setup, a.planner.value_or(s.planner), o);
  if (!a.quiet) std::cout << consoleSummary(s, *setup, r);
  const auto files = writeOutputs(dir, s, *setup, r, a.force);
  if (!a.quiet) std::cout << "outputs    " << dir << "/ (" << files.size() << " files)\n";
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
  const auto setup = prepare(s, o);
  std::vector<RunResult> runs;
  for (PlannerKind k : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar})
    runs.push_back(execute(s, *setup, k, o));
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
  if (a.out) {
    std::filesystem::create_directories(*a.out);
    const auto path = std::filesystem::path(*a.out) / "compare.txt";
    if (std::filesystem::exists(path) && !a.force)
      throw Error(path.string() + ": exists; not overwriting it (use --force)");
    std::ofstream(path) << table;
    for (const RunResult& r : runs) {
      const auto p = std::filesystem::path(*a.out) /
                     (std::string("summary_") + plannerName(r.planner) + ".json");
      if (std::filesystem::exists(p) && !a.force)
        throw Error(p.string() + ": exists; not overwriting it (use --force)");
      std::ofstream(p) << summaryJson(s, *setup, r);
    }
  }
  if (!same) {
    std::cerr << "arm_plan: the planners returned different path costs\n";
    return 3;
  }
  return runs[0].reachedGoal() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  if (a.help) {
    std::cout << (a.command == "run"       ? kRunHelp
                  : a.command == "check"   ? kCheckHelp
                  : a.command == "compare" ? kCompareHelp
                                           : kUsage);
    return 0;
  }
  if (!a.command.empty() && !a.file) usageError(a.command + " needs a scenario FILE");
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
