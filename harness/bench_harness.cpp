// The benchmark harness behind `arm_plan bench`: interleaved timed replays of every planner.
#include "bench_harness.hpp"

#include <malloc.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>

#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/search/heuristics.hpp"
#include "armplan/version.hpp"
#include "search_graphs.hpp"

namespace armplan::harness {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Every order of `n` planners, so that sample r runs them in orders[r % size].
std::vector<std::vector<int>> permutations(int n) {
  std::vector<int> p(static_cast<size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  std::vector<std::vector<int>> out;
  do out.push_back(p);
  while (std::next_permutation(p.begin(), p.end()));
  return out;
}

bool sameCost(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return std::isinf(a) && std::isinf(b);
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

SearchStats countsOnly(SearchStats s) {
  s.search_seconds = s.readoff_seconds = 0.0;
  return s;
}

/// A thread that runs one job at a time for its caller, who waits. glibc gives each thread its
/// own malloc arena and cache, so the memory one planner frees is not what the next planner of
/// another kind is built from: each planner's heap evolves as it would in a process of its own.
class Worker {
 public:
  Worker() : thread_([this] { loop(); }) {}
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  /// Runs `job` on the thread and returns when it is done; rethrows what it threw.
  void run(const std::function<void()>& job) {
    std::unique_lock<std::mutex> lock(mutex_);
    job_ = &job;
    error_ = nullptr;
    wake_.notify_all();
    done_.wait(lock, [this] { return job_ == nullptr; });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || job_ != nullptr; });
      if (stop_) return;
      try {
        (*job_)();
      } catch (...) {
        error_ = std::current_exception();
      }
      job_ = nullptr;
      done_.notify_all();
    }
  }
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void()>* job_ = nullptr;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the rest is built
};

/// The worker of planner `kind` for sample `sample`: four threads per planner, taking turns by
/// sample, kept for the process, so that a planner's heaps see the same sequence of scenarios as
/// in a process that runs only that planner, and its times average over four heaps.
Worker& workerFor(PlannerKind kind, int sample) {
  constexpr int kPerPlanner = 4;
  static std::mutex mutex;
  static std::map<std::pair<PlannerKind, int>, std::unique_ptr<Worker>> workers;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<Worker>& w = workers[{kind, sample % kPerPlanner}];
  if (!w) w = std::make_unique<Worker>();
  return *w;
}

}  // namespace

Spread spreadOf(std::vector<double> v) {
  Spread s;
  s.samples = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {  // linear interpolation between order statistics
    const double x = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<size_t>(x);
    const double f = x - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
  };
  s.median = at(0.5);
  s.q1 = at(0.25);
  s.q3 = at(0.75);
  s.min = v.front();
  s.max = v.back();
  return s;
}

Machine thisMachine() {
  Machine m;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) m.cpu = line.substr(colon + 2);
      break;
    }
  if (m.cpu.empty()) m.cpu = "unknown";
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
#if defined(__clang__)
  m.compiler = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  m.compiler = std::string("gcc ") + __VERSION__;
#else
  m.compiler = "unknown";
#endif
#ifdef ARMPLAN_HARNESS_FLAGS
  m.flags = ARMPLAN_HARNESS_FLAGS;
#endif
#ifdef ARMPLAN_HARNESS_BUILD_TYPE
  m.build_type = ARMPLAN_HARNESS_BUILD_TYPE;
#endif
  m.version = ARMPLAN_VERSION_STRING;
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  m.date = buf;
  return m;
}

static void keepFreedMemory() {
#ifdef M_TRIM_THRESHOLD
  // Freed memory stays in the process and no allocation gets its own mapping: otherwise a
  // replay's planner can land on pages the kernel hands out again (a page fault on first
  // touch), and the timed plans pay for it.
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
#endif
}

ScenarioBench benchScenario(const Scenario& s, const Setup& setup, const BenchOptions& o) {
  if (o.planners.empty()) throw Error("bench: no planner to run");
  keepFreedMemory();
  if (o.repetitions < 1) throw Error("bench: repetitions must be >= 1");
  ScenarioBench b;
  b.name = s.name;
  b.source = s.source;
  b.nodes = setup.roadmap.numNodes();
  b.edges = setup.roadmap.numEdges();
  b.roadmap_seconds = setup.preprocessing_seconds;
  b.roadmap_source = setup.roadmap_source;

  // The reference execution fixes the phases: which events fire together, and where the arm is.
  const RunResult ref = execute(s, setup, PlannerKind::MPDStarLite);
  b.best_path_nodes = static_cast<int>(ref.initial_path.size());
  struct PhaseDef {
    std::vector<const EventEffect*> effects;
    NodeId at = kNoNode;
  };
  std::vector<PhaseDef> defs(1);
  defs[0].at = setup.start;
  b.phases.push_back({"initial", {}, setup.start, 0, {}});
  for (size_t k = 0; k < ref.replans.size(); ++k) {
    const ReplanRecord& rec = ref.replans[k];
    PhaseDef d;
    d.at = rec.at;
    for (const std::string& name : rec.events)
      for (const Event& ev : s.events)
        if (ev.name == name) d.effects.push_back(&ev.effect);
    defs.push_back(d);
    b.phases.push_back(
        {"replan " + std::to_string(k + 1), rec.events, rec.at, rec.affected_edges, {}});
  }
  const size_t F = defs.size();
  const int P = static_cast<int>(o.planners.size());

  struct Acc {
    std::vector<double> plan, search, readoff, update;
    PlannerPhase last;
  };
  std::vector<std::vector<Acc>> acc(static_cast<size_t>(P), std::vector<Acc>(F));
  std::vector<NodeId> path;

  // Replays the sequence `runs` times for planner p, each time on a motion planner created just
  // before (untimed) and destroyed after, so that every timed plan finds the memory of its own
  // planner as a controller's long-lived planner finds it. One more replay goes first,
  // untimed, so that the planner's code and branch history are warm whichever planner ran
  // before. Adds one sample per phase; the last replay records the counts.
  std::vector<double> t_plan(F), t_search(F), t_read(F), t_update(F);
  std::vector<std::minstd_rand> placement;
  for (PlannerKind k : o.planners) placement.emplace_back(1 + static_cast<unsigned>(k));
  auto replay = [&](int p, int runs) {
    const PlannerKind kind = o.planners[static_cast<size_t>(p)];
    for (auto* v : {&t_plan, &t_search, &t_read, &t_update}) std::fill(v->begin(), v->end(), 0.0);
    for (int r = 0; r <= runs; ++r) {
      // Where the planner's memory lands changes from replay to replay, by the same seeded
      // sequence in every process: the times average over placements instead of keeping the
      // cache conflicts of whichever placement the process's heap settled into.
      const std::vector<char> shift(64 * (1 + placement[static_cast<size_t>(p)]() % 64));
      const std::unique_ptr<MotionPlanner> planner = makeMotionPlanner(s, setup, kind);
      const double counted = r == 0 ? 0.0 : 1.0;
      for (size_t f = 0; f < F; ++f) {
        if (f > 0) {
          const auto t0 = Clock::now();
          for (const EventEffect* e : defs[f].effects) (void)applyEvent(*planner, *e);
          (void)planner->setStart(defs[f].at);
          t_update[f] += counted * since(t0);
        }
        const auto t0 = Clock::now();
        const PlanStatus status = planner->plan(path);
        t_plan[f] += counted * since(t0);
        t_search[f] += counted * planner->lastStats().search.search_seconds;
        t_read[f] += counted * planner->lastStats().search.readoff_seconds;
        if (r < runs) continue;
        PlannerPhase& l = acc[static_cast<size_t>(p)][f].last;
        l.planner = kind;
        l.status = status;
        l.cost = planner->lastCost();
        l.path_nodes = status == PlanStatus::NoPath ? 0 : static_cast<int>(path.size());
        l.stats = countsOnly(planner->lastStats().search);
        l.memory_bytes = planner->planner().memoryBytes();
      }
    }
    for (size_t f = 0; f < F; ++f) {
      Acc& a = acc[static_cast<size_t>(p)][f];
      a.plan.push_back(t_plan[f] / runs);
      a.search.push_back(t_search[f] / runs);
      a.readoff.push_back(t_read[f] / runs);
      a.update.push_back(t_update[f] / runs);
    }
  };

  b.runs_per_sample = std::clamp(
      static_cast<int>(std::ceil(o.edge_runs_per_sample / std::max(1, b.edges))), 4, 1000);
  b.samples = o.repetitions;
  const auto orders = permutations(P);
  for (int r = 0; r < o.repetitions; ++r)
    for (int p : orders[static_cast<size_t>(r) % orders.size()])
      workerFor(o.planners[static_cast<size_t>(p)], r).run([&] { replay(p, b.runs_per_sample); });

  const auto astar = std::find(o.planners.begin(), o.planners.end(), PlannerKind::AStar);
  for (size_t f = 0; f < F; ++f) {
    for (int p = 0; p < P; ++p) {
      Acc& a = acc[static_cast<size_t>(p)][f];
      PlannerPhase ph = a.last;
      if (astar != o.planners.end()) {
        const Acc& ref = acc[static_cast<size_t>(astar - o.planners.begin())][f];
        std::vector<double> ratios;
        for (size_t r = 0; r < a.plan.size(); ++r) ratios.push_back(a.plan[r] / ref.plan[r]);
        ph.vs_astar = spreadOf(ratios);
      }
      ph.plan = spreadOf(a.plan);
      ph.search = spreadOf(a.search);
      ph.readoff = spreadOf(a.readoff);
      ph.update = spreadOf(a.update);
      b.phases[f].planners.push_back(ph);
    }
  }
  checkAgreement(b);
  return b;
}

std::vector<ScalingPoint> benchScaling(const BenchOptions& o) {
  keepFreedMemory();
  std::vector<ScalingPoint> out;
  const int P = static_cast<int>(o.planners.size());
  const auto orders = permutations(P);
  for (int n = 100; n <= o.scaling_max_nodes && n > 0; n *= 10) {
    const bench::TestGraph t = bench::knnGraph(n, 6, 10, static_cast<unsigned>(n));
    const Heuristic h = euclideanHeuristic(t.points);
    ScalingPoint pt;
    pt.nodes = n;
    pt.edges = t.graph.numEdges();
    pt.samples = o.quick ? std::min(o.repetitions, 5)
                         : (n <= 10000 ? o.repetitions : std::max(3, o.repetitions / 4));
    auto make = [&](int p) {
      return makePlanner(o.planners[static_cast<size_t>(p)], t.graph, t.cost, t.start, t.goal, h);
    };

    // The reference path places the robot and the blocked patches.
    auto ref = make(0);
    const PlanResult first = ref->plan();
    if (!first.found()) throw Error("bench: the generated graph has no path (bug)");
    pt.path_nodes = static_cast<int>(first.path.size());
    bench::ReplanCase cases[3];
    for (int w = 0; w < 3; ++w) cases[w] = bench::replanCase(t, first.path, w);
    pt.blocked_nodes = static_cast<int>(cases[0].patch.size());

    // First search: fresh planners built outside the timed region; replans on one planner per
    // kind, the patch blocked (timed plan) and unblocked (untimed plan) each run.
    std::vector<std::unique_ptr<Planner>> replanners;
    for (int p = 0; p < P; ++p) {
      replanners.push_back(make(p));
      (void)replanners.back()->plan();
      replanners.back()->setStart(cases[0].robot);  // the same robot node for all three cases
      (void)replanners.back()->plan();
    }
    auto timeFirst = [&](int p, int runs, ScalingResult* res) {
      std::vector<std::unique_ptr<Planner>> fresh;
      for (int r = 0; r < runs; ++r) fresh.push_back(make(p));
      double total = 0.0;
      for (auto& planner : fresh) {
        const auto t0 = Clock::now();
        const PlanResult r = planner->plan();
        total += since(t0);
        if (res) {
          res->first_stats = countsOnly(r.stats);
          res->cost = r.cost;
          res->memory_bytes = planner->memoryBytes();
        }
      }
      return total / runs;
    };
    auto timeReplan = [&](int p, int w, int runs, ScalingResult* res) {
      Planner& planner = *replanners[static_cast<size_t>(p)];
      double total = 0.0;
      for (int r = 0; r < runs; ++r) {
        for (NodeId u : cases[w].patch) planner.blockNode(u);
        const auto t0 = Clock::now();
        const PlanResult pr = planner.plan();
        total += since(t0);
        if (res) {
          res->replan_stats[w] = countsOnly(pr.stats);
          res->replan_cost[w] = pr.cost;
        }
        for (NodeId u : cases[w].patch) planner.unblockNode(u);
        (void)planner.plan();
      }
      return total / runs;
    };
    const int runs = std::clamp(static_cast<int>(std::ceil(o.node_runs_per_sample / n)), 1, 1000);
    const int runs_first = runs, runs_replan = runs;
    std::vector<ScalingResult> res(static_cast<size_t>(P));
    std::vector<std::vector<double>> firsts(static_cast<size_t>(P));
    std::vector<std::vector<std::vector<double>>> replans(static_cast<size_t>(P),
                                                          std::vector<std::vector<double>>(3));
    for (int r = 0; r < pt.samples; ++r)
      for (int p : orders[static_cast<size_t>(r) % orders.size()]) {
        ScalingResult* rp = &res[static_cast<size_t>(p)];
        firsts[static_cast<size_t>(p)].push_back(timeFirst(p, runs_first, rp));
        for (int w = 0; w < 3; ++w)
          replans[static_cast<size_t>(p)][static_cast<size_t>(w)].push_back(
              timeReplan(p, w, runs_replan, rp));
      }
    for (int p = 0; p < P; ++p) {
      ScalingResult& sr = res[static_cast<size_t>(p)];
      sr.planner = o.planners[static_cast<size_t>(p)];
      sr.first = spreadOf(firsts[static_cast<size_t>(p)]);
      for (int w = 0; w < 3; ++w)
        sr.replan[w] = spreadOf(replans[static_cast<size_t>(p)][static_cast<size_t>(w)]);
      pt.costs_agree = pt.costs_agree && sameCost(sr.cost, res[0].cost);
      for (int w = 0; w < 3; ++w)
        pt.costs_agree = pt.costs_agree && sameCost(sr.replan_cost[w], res[0].replan_cost[w]);
    }
    pt.planners = std::move(res);
    out.push_back(std::move(pt));
  }
  return out;
}

void checkAgreement(ScenarioBench& b) {
  b.costs_agree = true;
  b.disagreement.clear();
  for (const Phase& ph : b.phases) {
    if (ph.planners.empty()) continue;
    const PlannerPhase& first = ph.planners.front();
    for (const PlannerPhase& p : ph.planners)
      if (!sameCost(p.cost, first.cost) && b.costs_agree) {
        b.costs_agree = false;
        b.disagreement = ph.name + ": " + plannerName(first.planner) + " cost " +
                         std::to_string(first.cost) + ", " + plannerName(p.planner) + " cost " +
                         std::to_string(p.cost);
      }
  }
}

bool BenchReport::ok() const {
  for (const ScenarioBench& s : scenarios)
    if (!s.costs_agree) return false;
  for (const ScalingPoint& p : scaling)
    if (!p.costs_agree) return false;
  return true;
}

}  // namespace armplan::harness
