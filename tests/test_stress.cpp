// End-to-end stress test of arm_plan on seeded random scenarios: random arms (2 to 7 DoF,
// planar and spatial, capsule and box links), random obstacles, random events (appear, move,
// grow, vanish, hazard zones; fired by path index, time or sensing distance), random outputs,
// hostile names and random command-line flags, some runs repeated on the same folder and
// roadmap cache. For every run it checks the invariants a user relies on:
//   - the exit code is 0, 1 or 2 (never 3, never a signal), and 2 comes with a message;
//   - summary.json exists exactly when the exit code is 0 or 1, and says "reached goal"
//     exactly when it is 0;
//   - the executed trajectory (trajectory.csv, every RK4 row, subdivided where rows are far
//     apart) is collision-free against the world in force: the known world of each edge, plus
//     the true shapes of sensed events not yet fired, plus declared forbidden zones, re-checked
//     from the scenario file with zero padding;
//   - nothing outside the output folder (and the roadmap cache the command names) is created,
//     changed or removed, and no temporary file is left behind.
// ARMPLAN_STRESS_RUNS (default 100) and ARMPLAN_STRESS_SEED (default 1) size and seed the sweep.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "shell.hpp"

using namespace armplan;
namespace fs = std::filesystem;

namespace {

const std::string kCli = ARMPLAN_CLI;

using test::Output;
using test::sh;

std::string shq(const std::string& s) {
  return "'" + s + "'";
}  // shell, no ' inside

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

class Gen {
 public:
  explicit Gen(std::uint64_t seed) : rng_(seed) {}
  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int i(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool p(double prob) { return std::bernoulli_distribution(prob)(rng_); }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[static_cast<size_t>(i(0, static_cast<int>(v.size()) - 1))];
  }

 private:
  std::mt19937_64 rng_;
};

std::string num(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

std::string vec(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + num(v[k]);
  return s + "]";
}

/// A random robot: the YAML `robot:` block, its reach [m], and whether it is planar.
struct RobotYaml {
  std::string yaml;
  double reach = 1.0;
  bool planar = false;
  int dof = 2;
  std::vector<double> lower, upper;
};

RobotYaml randomRobot(Gen& g) {
  RobotYaml r;
  r.planar = g.p(0.35);
  r.dof = r.planar ? g.i(2, 4) : g.i(2, 7);
  std::ostringstream os;
  os << "robot:\n";
  if (r.planar) {
    std::vector<double> lengths, masses;
    r.reach = 0.0;
    for (int j = 0; j < r.dof; ++j) {
      lengths.push_back(g.u(0.2, 0.6));
      masses.push_back(g.u(0.3, 2.0));
      r.reach += lengths.back();
    }
    os << "  lengths: " << vec(lengths) << "\n  masses: " << vec(masses)
       << "\n  radius: " << num(g.u(0.01, 0.05)) << "\n";
    r.lower.assign(static_cast<size_t>(r.dof), -M_PI);
    r.upper.assign(static_cast<size_t>(r.dof), M_PI);
  } else {
    os << "  joints:\n";
    r.reach = 0.0;
    for (int j = 0; j < r.dof; ++j) {
      const double a = g.p(0.3) ? 0.0 : g.u(0.05, 0.45), d = g.p(0.5) ? 0.0 : g.u(0.05, 0.3);
      const double alpha =
          g.p(0.6) ? g.pick(std::vector<double>{M_PI / 2, -M_PI / 2, 0.0}) : g.u(-M_PI, M_PI);
      const double lo = -g.u(1.0, M_PI), hi = g.u(1.0, M_PI);
      r.lower.push_back(lo);
      r.upper.push_back(hi);
      r.reach += a + d;
      os << "    - {a: " << num(a) << ", alpha: " << num(alpha) << ", d: " << num(d)
         << ", mass: " << num(g.u(0.3, 3.0)) << ", limits: {lower: " << num(lo)
         << ", upper: " << num(hi) << ", velocity: " << num(g.u(0.5, 2.0)) << "}";
      if (g.p(0.2))
        os << ", box: {size: [" << num(std::max(a, 0.05)) << ", " << num(g.u(0.03, 0.08)) << ", "
           << num(g.u(0.03, 0.08)) << "], xyz: [" << num(-a / 2) << ", 0, 0]}";
      else
        os << ", radius: " << num(g.u(0.015, 0.05));
      os << "}\n";
    }
    if (g.p(0.3)) os << "  payload: {mass: " << num(g.u(0.1, 2.0)) << "}\n";
  }
  r.reach = std::max(r.reach, 0.3);
  r.yaml = os.str();
  return r;
}

/// A random shape map body (without the braces' name), placed within the arm's reach.
std::string randomShape(Gen& g, const RobotYaml& r) {
  const double R = r.reach;
  const std::vector<double> xyz = {g.u(-R, R), g.u(-R, R), r.planar ? 0.0 : g.u(-R, R)};
  std::ostringstream os;
  os << "xyz: " << vec(xyz);
  if (g.p(0.3)) os << ", rpy: " << vec({g.u(-3, 3), g.u(-3, 3), g.u(-3, 3)});
  const double s = R * g.u(0.03, 0.25);
  switch (g.i(0, 4)) {
    case 0:
      os << ", shape: box, size: " << vec({s * g.u(0.5, 2), s * g.u(0.5, 2), s * g.u(0.5, 2)});
      break;
    case 1:
      os << ", shape: sphere, radius: " << num(s / 2);
      break;
    case 2:
      os << ", shape: cylinder, radius: " << num(s / 2) << ", length: " << num(s * g.u(0.5, 3));
      break;
    case 3:
      os << ", shape: capsule, radius: " << num(s / 3) << ", length: " << num(s * g.u(0.5, 3));
      break;
    default: {  // a star-shaped (usually non-convex) simple polygon
      const int n = g.i(3, 9);
      os << ", shape: prism, height: " << num(s * g.u(0.5, 3)) << ", polygon: [";
      for (int k = 0; k < n; ++k) {
        const double a = 2 * M_PI * (k + g.u(0.1, 0.9)) / n, rad = s * g.u(0.3, 1.0);
        os << (k ? ", " : "") << "[" << num(rad * std::cos(a)) << ", " << num(rad * std::sin(a))
           << "]";
      }
      os << "]";
    }
  }
  return os.str();
}

std::string randomTrigger(Gen& g) {
  switch (g.i(0, 2)) {
    case 0:
      return "{path_index: " + std::to_string(g.i(0, 3)) + "}";
    case 1:
      return "{time: " + num(g.u(0.0, 4.0)) + "}";
    default:
      return "{distance: " + num(g.u(0.005, 0.25)) + "}";
  }
}

const std::vector<std::string> kNames = {"stress",
                                         "../../up",
                                         "a/b/c",
                                         "..",
                                         ".",
                                         "-rf",
                                         "name with spaces",
                                         "caf\xc3\xa9",
                                         "x/../../../escaped",
                                         std::string(300, 'n'),
                                         "tab\\tname",
                                         "$(touch pwned)",
                                         "*"};

struct Case {
  std::string yaml;
  bool energy = false;
};

/// The flags' budget factors: one that refuses everything, and ordinary ones.
const std::vector<double> kBudgets = {1e-6, 0.5, 10.0};

Case randomScenario(Gen& g) {
  Case c;
  const RobotYaml r = randomRobot(g);
  std::ostringstream os;
  const std::string name = g.pick(kNames);
  os << "name: \"";
  for (char ch : name) os << (ch == '"' ? std::string("\\\"") : std::string(1, ch));
  os << "\"\n" << r.yaml;
  c.energy = g.p(0.25);
  if (c.energy) {
    if (g.p(0.5)) os << "motors: {preset: geared}\nsimulation: {electrical: quasi_static}\n";
  } else {
    os << "simulation: {energy: false}\n";
  }
  if (g.p(0.2)) os << "collision: {self_collision: true}\n";
  const int obstacles = g.i(0, 5);
  if (obstacles > 0) os << "obstacles:\n";
  for (int k = 0; k < obstacles; ++k)
    os << "  - {name: o" << k << ", " << randomShape(g, r) << "}\n";
  const int nodes = c.energy ? g.i(10, 25) : g.i(15, 70);
  os << "roadmap: {nodes: " << nodes << ", k: " << g.i(3, c.energy ? 5 : 9)
     << ", seed: " << g.i(1, 1000)
     << ", sampler: " << g.pick(std::vector<std::string>{"uniform", "halton", "gaussian", "beta"})
     << ", resolution: " << num(g.u(0.01, 0.05)) << "}\n";
  auto config = [&] {
    std::vector<double> q;
    for (int j = 0; j < r.dof; ++j)
      q.push_back(
          g.u(r.lower[static_cast<size_t>(j)] + 0.05, r.upper[static_cast<size_t>(j)] - 0.05));
    return vec(q);
  };
  // Start and goal: random, resampled (up to 30 times) until the scenario validates, so most
  // runs plan; whatever else is wrong with the scenario stays for the CLI to refuse.
  std::string start_goal;
  for (int attempt = 0; attempt < 30; ++attempt) {
    start_goal = "start: {q: " + config() + "}\ngoal: {q: " + config() + "}\n";
    try {
      const Scenario parsed = parseScenario(os.str() + start_goal, "candidate.yaml");
      (void)validateSetup(parsed, ExecutionOptions{});
      break;
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.find("start") == std::string::npos && what.find("goal") == std::string::npos) break;
    }
  }
  os << start_goal;
  os << "planner: " << g.pick(std::vector<std::string>{"mpdstar", "dstar", "astar"}) << "\n";
  const int events = g.i(0, 4);
  std::vector<int> targeted;  // each initial obstacle is the target of at most one event
  if (events > 0) os << "events:\n";
  for (int k = 0; k < events; ++k) {
    os << "  - {name: e" << k << ", at: " << randomTrigger(g) << ", ";
    int kind = g.i(0, 4);
    int target = obstacles > 0 ? g.i(0, obstacles - 1) : -1;
    if (kind >= 1 && kind <= 3 &&
        (target < 0 || std::find(targeted.begin(), targeted.end(), target) != targeted.end()))
      kind = 0;
    if (kind >= 1 && kind <= 3) targeted.push_back(target);
    const std::string t = "o" + std::to_string(target);
    switch (kind) {
      case 0:
        os << "add_obstacle: {name: n" << k << ", " << randomShape(g, r) << "}";
        break;
      case 1:
        os << "move_obstacle: {name: " << t << ", xyz: "
           << vec({g.u(-r.reach, r.reach), g.u(-r.reach, r.reach),
                   r.planar ? 0.0 : g.u(-r.reach, r.reach)})
           << "}";
        break;
      case 2:
        os << "resize_obstacle: {name: " << t << ", scale: " << num(g.u(0.5, 2.5)) << "}";
        break;
      case 3:
        os << "remove_obstacle: {name: " << t << "}";
        break;
      default:
        os << "add_hazard: {name: h" << k << ", " << randomShape(g, r)
           << (g.p(0.5) ? ", forbidden: true" : ", multiplier: " + num(g.u(1.0, 5.0))) << "}";
    }
    os << "}\n";
  }
  os << "outputs: {plots: " << (g.p(0.7) ? "true" : "false")
     << ", roadmap_json: " << (g.p(0.2) ? "true" : "false") << "}\n";
  c.yaml = os.str();
  return c;
}

/// path → (kind, size, mtime) of everything under `root`.
using Snapshot = std::map<std::string, std::string>;

Snapshot snapshot(const fs::path& root) {
  Snapshot s;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    std::error_code ec;
    const fs::file_status st = it->symlink_status(ec);
    std::string v = std::to_string(static_cast<int>(st.type()));
    if (fs::is_regular_file(st))
      v += ":" + std::to_string(it->file_size(ec)) + ":" +
           std::to_string(it->last_write_time(ec).time_since_epoch().count());
    s[it->path().lexically_relative(root).string()] = v;
  }
  return s;
}

bool under(const std::string& rel, const std::string& folder) {
  return !folder.empty() && (rel == folder || rel.rfind(folder + "/", 0) == 0);
}

std::vector<double> csvRow(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
  return v;
}

/// Re-checks trajectory.csv against the world in force; returns a message per violation
/// (at most a few).
std::vector<std::string> recheckTrajectory(const Scenario& s, const fs::path& out) {
  std::vector<std::string> bad;
  const RobotModel model(s.robot);
  const int n = model.dof();
  // Events fired, in order, with the number of edges traversed before them.
  const std::string summary = slurp(out / "summary.json");
  const std::regex rec(R"re(\{"events": \[([^\]]*)\], "trigger": .*?"edges_traversed": (\d+))re");
  const std::regex name_re(R"re("([^"]*)")re");
  std::vector<std::pair<int, std::string>> fired;
  for (auto it = std::sregex_iterator(summary.begin(), summary.end(), rec);
       it != std::sregex_iterator(); ++it) {
    const std::string names = (*it)[1];
    const int at = std::stoi((*it)[2]);
    for (auto jt = std::sregex_iterator(names.begin(), names.end(), name_re);
         jt != std::sregex_iterator(); ++jt)
      fired.emplace_back(at, (*jt)[1]);
  }
  auto eventNamed = [&](const std::string& name) -> const Event* {
    for (const Event& e : s.events)
      if (e.name == name) return &e;
    return nullptr;
  };
  // Edge start times from path.csv.
  std::ifstream pin(out / "path.csv");
  std::string line;
  std::getline(pin, line);
  std::vector<double> step_time;
  while (std::getline(pin, line)) step_time.push_back(csvRow(line).at(2));
  const int edges = static_cast<int>(step_time.size()) - 1;
  if (edges <= 0) return bad;
  // The world in force per edge.
  std::vector<std::unique_ptr<CollisionChecker>> checkers;
  World known = s.world;
  size_t next_fired = 0;
  std::vector<std::string> fired_names;
  for (int k = 0; k < edges; ++k) {
    while (next_fired < fired.size() && fired[next_fired].first <= k) {
      const Event* e = eventNamed(fired[next_fired].second);
      if (!e) {
        bad.push_back("summary names an unknown event " + fired[next_fired].second);
        return bad;
      }
      applyEffect(known, e->effect);
      fired_names.push_back(e->name);
      ++next_fired;
    }
    World in_force;
    in_force.obstacles = known.obstacles;
    for (const HazardZone& z : known.hazards)
      if (z.forbidden) in_force.obstacles.push_back({"zone " + z.name, z.shape});
    for (const Event& e : s.events) {
      const bool done =
          std::find(fired_names.begin(), fired_names.end(), e.name) != fired_names.end();
      if (done || e.trigger.kind != EventTrigger::Kind::Distance) continue;
      if (e.effect.kind == EventEffect::Kind::AddObstacle ||
          e.effect.kind == EventEffect::Kind::MoveObstacle ||
          e.effect.kind == EventEffect::Kind::ResizeObstacle)
        in_force.obstacles.push_back({"sensed " + e.name, eventShape(known, e.effect)});
    }
    checkers.push_back(std::make_unique<CollisionChecker>(
        model, in_force, CheckerOptions{s.collision.self_collision, 0.0}));
  }
  std::vector<CollisionWorkspace> wss;
  for (const auto& c : checkers) wss.emplace_back(*c);
  std::ifstream tin(out / "trajectory.csv");
  std::getline(tin, line);
  Eigen::VectorXd prev, q(n);
  double prev_t = -1.0;
  int rows = 0;
  while (std::getline(tin, line) && bad.size() < 3) {
    const std::vector<double> v = csvRow(line);
    const double t = v.at(0);
    for (int j = 0; j < n; ++j) q[j] = v.at(static_cast<size_t>(1 + j));
    // The edge whose interval holds t (a node's time belongs to the edge that ends there).
    int k = 0;
    while (k + 1 < edges && t > step_time[static_cast<size_t>(k + 1)] + 1e-7) ++k;
    const bool same_edge = prev.size() == n && t >= prev_t;
    const double gap = same_edge ? (q - prev).cwiseAbs().maxCoeff() : 0.0;
    const int sub = std::max(1, static_cast<int>(std::ceil(gap / 2e-3)));
    for (int m = 1; m <= sub; ++m) {
      const Eigen::VectorXd qm =
          same_edge ? Eigen::VectorXd(prev + (q - prev) * (double(m) / sub)) : q;
      if (checkers[static_cast<size_t>(k)]->inCollision(wss[static_cast<size_t>(k)], qm)) {
        std::ostringstream os;
        os << "t = " << t << " s (edge " << k << "): the arm touches "
           << checkers[static_cast<size_t>(k)]->world().obstacles.size() << "-obstacle world";
        bad.push_back(os.str());
        break;
      }
    }
    prev = q;
    prev_t = t;
    ++rows;
  }
  if (rows == 0) bad.push_back("trajectory.csv has no rows");
  return bad;
}

}  // namespace

TEST(Stress, RandomScenariosEndToEndKeepTheirInvariants) {
  const int runs = envInt("ARMPLAN_STRESS_RUNS", 100);
  const bool verbose = envInt("ARMPLAN_STRESS_VERBOSE", 0) != 0;
  const auto seed = static_cast<std::uint64_t>(envInt("ARMPLAN_STRESS_SEED", 1));
  const fs::path root =
      fs::path(::testing::TempDir()) / ("armplan_stress_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "in");
  fs::create_directories(root / "work");
  fs::create_directories(root / "cache");
  Gen g(seed);
  std::map<int, int> exits;
  int rechecked = 0, replanned = 0;
  std::map<std::string, int> motions;  // replans[].motion of the summaries
  std::string previous_out;            // a folder of an earlier run, reused by some runs
  fs::path file;
  std::string cache;
  for (int run = 0; run < runs; ++run) {
    // A new scenario, or the previous one again (its roadmap cache, its folder, new flags).
    const bool repeat = run > 0 && g.p(0.25);
    std::string yaml = repeat ? slurp(file) : "";
    if (!repeat) {
      yaml = randomScenario(g).yaml;
      file = root / "in" / ("s" + std::to_string(run) + ".yaml");
      std::ofstream(file) << yaml;
      cache = g.p(0.3) ? "cache/rm" + std::to_string(run) + ".bin" : "";
    }
    // Random flags.
    std::string flags = " --quiet";
    std::string out_rel;
    const int out_kind = g.i(0, 3);
    if (out_kind == 1) {
      out_rel = "out" + std::to_string(run);
    } else if (out_kind == 2) {
      out_rel = "nested/out" + std::to_string(run) + "/x";
    } else if ((out_kind == 3 || repeat) && !previous_out.empty()) {
      out_rel = previous_out;
    }
    if (!out_rel.empty()) flags += " --out " + shq(out_rel);
    if (g.p(0.3))
      flags += " --planner " + g.pick(std::vector<std::string>{"mpdstar", "dstar", "astar"});
    if (g.p(0.4)) flags += " --threads " + std::to_string(g.i(0, 3));
    if (g.p(0.3)) flags += " --seed " + std::to_string(g.i(0, 1 << 20));
    if (g.p(repeat ? 0.7 : 0.3)) flags += " --force";
    if (g.p(0.2)) flags += " --roadmap-json";
    if (g.p(0.08)) flags += " --budget " + num(g.pick(kBudgets));
    if (!cache.empty()) flags += " --roadmap " + shq((root / cache).string());
    const std::string cmd = "cd " + shq((root / "work").string()) + " && " + kCli + " run " +
                            shq(file.string()) + flags;
    const Snapshot before = snapshot(root);
    const Output o = sh(cmd);
    const Snapshot after = snapshot(root);
    SCOPED_TRACE("run " + std::to_string(run) + ": " + cmd + "\n" + yaml + "\n" + o.text);
    ASSERT_FALSE(o.signalled);
    ASSERT_TRUE(o.code == 0 || o.code == 1 || o.code == 2) << o.code;
    ++exits[o.code];
    if (verbose)
      std::cout << "run " << run << ": exit " << o.code << ": " << o.text.substr(0, 200) << "\n";
    if (o.code == 2) {
      EXPECT_EQ(o.text.rfind("arm_plan: ", 0), 0u);
      EXPECT_EQ(o.text.find("internal error"), std::string::npos);
    }
    // What changed, and where the outputs went.
    std::vector<std::string> changed;
    for (const auto& [path, v] : after)
      if (!before.count(path) || before.at(path) != v) changed.push_back(path);
    for (const auto& [path, v] : before)
      if (!after.count(path)) changed.push_back(path);
    std::string out_folder = out_rel.empty() ? "" : "work/" + out_rel;
    if (out_rel.empty())
      for (const std::string& p : changed)
        if (p.rfind("work/armplan-", 0) == 0 && p.find('/', 5) == std::string::npos) out_folder = p;
    for (const std::string& p : changed) {
      const bool allowed = under(p, out_folder) || (!cache.empty() && p == cache) ||
                           (out_rel.find('/') != std::string::npos &&
                            under(out_folder, p));  // the created parents of a nested --out
      EXPECT_TRUE(allowed) << "changed outside the output folder: " << p;
      EXPECT_EQ(p.find(".partial"), std::string::npos) << "temporary file left: " << p;
    }
    const fs::path out = root / out_folder;
    const bool has_summary =
        !out_folder.empty() && fs::exists(out / "summary.json") &&
        (!before.count(out_folder + "/summary.json") ||
         before.at(out_folder + "/summary.json") != after.at(out_folder + "/summary.json"));
    EXPECT_EQ(has_summary, o.code == 0 || o.code == 1);
    if (!has_summary) continue;
    previous_out = out_folder.substr(5);
    const std::string summary = slurp(out / "summary.json");
    EXPECT_EQ(summary.find("\"status\": \"reached goal\"") != std::string::npos, o.code == 0);
    if (summary.find("\"edges_traversed\"") != std::string::npos) ++replanned;
    static const std::regex motion_re(R"re("motion": "([a-z_]+)")re");
    for (auto it = std::sregex_iterator(summary.begin(), summary.end(), motion_re);
         it != std::sregex_iterator(); ++it)
      ++motions[(*it)[1]];
    const Scenario s = loadScenario(file.string());
    for (const std::string& msg : recheckTrajectory(s, out)) ADD_FAILURE() << msg;
    ++rechecked;
  }
  std::ostringstream tally;
  for (const auto& [code, count] : exits) tally << " exit " << code << ": " << count;
  std::ostringstream moved;
  for (const auto& [motion, count] : motions) moved << " " << motion << " " << count;
  std::cout << "stress: " << runs << " runs," << tally.str() << "; " << rechecked
            << " trajectories re-checked, " << replanned << " with replans (motions:" << moved.str()
            << ")\n";
  // The sweep must exercise what it checks: most runs plan, and some replan.
  EXPECT_GE(rechecked, runs / 3);
  EXPECT_GE(replanned, runs / 10);
  fs::remove_all(root);
}
