// A*, D* Lite and MPD* Lite on the same graphs and queries: first search, path read-off, and
// replanning after blocking a patch of ~100 nodes near the robot, near the goal, or far away.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <random>

#include "armplan/search/detail/astar.hpp"
#include "armplan/search/detail/dstar_lite.hpp"
#include "search_graphs.hpp"

using namespace armplan;
using armplan::bench::TestGraph;

namespace {

enum GraphId { kThesis91, kThesis182, kThesis273, kPrm1e4, kPrm1e5, kGrid1000 };

const TestGraph& graphFor(int id) {
  static std::map<int, std::unique_ptr<TestGraph>> cache;
  auto& slot = cache[id];
  if (!slot) {
    switch (id) {
      case kThesis91:
        slot = std::make_unique<TestGraph>(bench::knnGraph(91, 3, 10, 1));
        break;
      case kThesis182:
        slot = std::make_unique<TestGraph>(bench::knnGraph(182, 3, 10, 2));
        break;
      case kThesis273:
        slot = std::make_unique<TestGraph>(bench::knnGraph(273, 3, 10, 3));
        break;
      case kPrm1e4:
        slot = std::make_unique<TestGraph>(bench::knnGraph(10000, 6, 10, 4));
        break;
      case kPrm1e5:
        slot = std::make_unique<TestGraph>(bench::knnGraph(100000, 6, 10, 5));
        break;
      default:
        slot = std::make_unique<TestGraph>(bench::gridGraph(1000, 6));
    }
  }
  return *slot;
}

const char* graphName(int id) {
  static const char* names[] = {"thesis91",  "thesis182", "thesis273",
                                "prm6d_1e4", "prm6d_1e5", "grid1000"};
  return names[id];
}

std::unique_ptr<Planner> make(PlannerKind kind, const TestGraph& t, NodeId start, NodeId goal) {
  return makePlanner(kind, t.graph, t.cost, start, goal, euclideanHeuristic(t.points));
}

std::unique_ptr<Planner> make(PlannerKind kind, const TestGraph& t) {
  return make(kind, t, t.start, t.goal);
}

void report(benchmark::State& state, const PlanResult& r, const Planner& p, int nodes) {
  state.counters["expansions"] = static_cast<double>(r.stats.expansions);
  state.counters["max_open"] = static_cast<double>(r.stats.max_heap_size);
  state.counters["path_nodes"] = static_cast<double>(r.path.size());
  state.counters["bytes_per_node"] = static_cast<double>(p.memoryBytes()) / nodes;
  state.counters["cost"] = r.cost;
}

/// First search from scratch (planner constructed outside the timed region).
void BM_FirstSearch(benchmark::State& state) {
  const TestGraph& t = graphFor(static_cast<int>(state.range(0)));
  const auto kind = static_cast<PlannerKind>(state.range(1));
  PlanResult last;
  std::unique_ptr<Planner> p;
  for (auto _ : state) {
    state.PauseTiming();
    p = make(kind, t);
    state.ResumeTiming();
    last = p->plan();
    benchmark::DoNotOptimize(last.cost);
  }
  state.SetLabel(std::string(graphName(static_cast<int>(state.range(0)))) + "/" + p->name());
  report(state, last, *p, t.graph.numNodes());
}

/// Times the first search of A*, D* Lite and MPD* Lite back to back on one query [s]. Each
/// planner is constructed right before its search and destroyed right after, both outside the
/// timed region, and the order cycles through all six permutations with `round`: on the small
/// graphs a search ran up to 1.5x slower depending on which planner had run just before it
/// (allocator and cache state), so a fixed order, or a rotation that always puts the same
/// planner after A*, biased the ratios.
void timeFirstSearches(benchmark::State& state, const TestGraph& t, NodeId start, NodeId goal,
                       int round, double sec[3]) {
  static constexpr int kOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                        {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const int k : kOrders[round % 6]) {
    state.PauseTiming();
    auto p = make(static_cast<PlannerKind>(k), t, start, goal);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = p->plan();
    sec[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.cost);
    state.PauseTiming();
    p.reset();
    state.ResumeTiming();
  }
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// First search of A*, D* Lite and MPD* Lite interleaved on the same graph: each iteration
/// times all three back to back, so machine noise (this is a shared VM whose memory-bound
/// timings drift by ±30 % between runs) hits them alike. Reports the median per-iteration
/// ratios to A* (the "≤ 1.3× A*" target) and the median times.
void BM_FirstSearchRatio(benchmark::State& state) {
  const TestGraph& t = graphFor(static_cast<int>(state.range(0)));
  std::vector<double> ta, rd, rm;
  int round = 0;
  for (auto _ : state) {
    double sec[3];
    timeFirstSearches(state, t, t.start, t.goal, round++, sec);
    ta.push_back(sec[0]);
    rd.push_back(sec[1] / sec[0]);
    rm.push_back(sec[2] / sec[0]);
  }
  state.counters["astar_ms"] = 1e3 * median(ta);
  state.counters["dstar_ratio"] = median(rd);
  state.counters["mpdstar_ratio"] = median(rm);
  state.SetLabel(graphName(static_cast<int>(state.range(0))));
}

/// The same over 64 seeded random queries (distinct start and goal) on one graph. A single
/// query's ratio depends on its direction: D* Lite searches backward from the goal, A* forward
/// from the start, and on a directed graph with asymmetric costs the two explore different
/// numbers of nodes. Reports, per iteration, total D* (MPD*) time over total A* time for all
/// queries, and the medians of that over iterations; also the mean A* time per query.
void BM_FirstSearchRatioQueries(benchmark::State& state) {
  const TestGraph& t = graphFor(static_cast<int>(state.range(0)));
  std::mt19937 rng(2026);
  std::vector<std::pair<NodeId, NodeId>> queries;
  const auto n = static_cast<unsigned>(t.graph.numNodes());
  while (queries.size() < 64) {
    const auto a = static_cast<NodeId>(rng() % n), b = static_cast<NodeId>(rng() % n);
    if (a != b) queries.push_back({a, b});
  }
  std::vector<double> ta, rd, rm;
  int round = 0;
  for (auto _ : state) {
    double total[3] = {0.0, 0.0, 0.0};
    for (const auto& [a, b] : queries) {
      double sec[3];
      timeFirstSearches(state, t, a, b, round++, sec);
      for (int k = 0; k < 3; ++k) total[k] += sec[k];
    }
    ta.push_back(total[0] / static_cast<double>(queries.size()));
    rd.push_back(total[1] / total[0]);
    rm.push_back(total[2] / total[0]);
  }
  state.counters["astar_ms_per_query"] = 1e3 * median(ta);
  state.counters["dstar_ratio"] = median(rd);
  state.counters["mpdstar_ratio"] = median(rm);
  state.SetLabel(graphName(static_cast<int>(state.range(0))));
}

/// Path read-off after a search: MPD* Lite's pointers vs D* Lite's successor scan.
void BM_Readoff(benchmark::State& state) {
  const TestGraph& t = graphFor(static_cast<int>(state.range(0)));
  const bool mpd = state.range(1) == 2;
  const std::unique_ptr<Planner> planner =
      makePlanner(mpd ? PlannerKind::MPDStarLite : PlannerKind::DStarLite, t.graph, t.cost, t.start,
                  t.goal, euclideanHeuristic(t.points));
  auto& p = static_cast<DStarLiteSearch&>(*planner);
  (void)p.plan();
  std::vector<NodeId> path;
  for (auto _ : state) {
    path = p.extractPath();
    benchmark::DoNotOptimize(path.data());
  }
  state.SetLabel(std::string(graphName(static_cast<int>(state.range(0)))) + "/" + p.name());
  state.counters["path_nodes"] = static_cast<double>(path.size());
}

/// Robot at path[10% of the way]; block a patch near it (just ahead), near the goal, or far
/// from the path; time the replan. The block is undone (untimed) before the next iteration.
void BM_Replan(benchmark::State& state) {
  const TestGraph& t = graphFor(static_cast<int>(state.range(0)));
  const auto kind = static_cast<PlannerKind>(state.range(1));
  const int where = static_cast<int>(state.range(2));  // 0 near robot, 1 near goal, 2 far
  auto p = make(kind, t);
  const PlanResult first = p->plan();
  const bench::ReplanCase rc = bench::replanCase(t, first.path, where);
  const NodeId robot = rc.robot;
  const std::vector<NodeId>& patch = rc.patch;
  p->setStart(robot);
  (void)p->plan();
  PlanResult last;
  for (auto _ : state) {
    for (NodeId u : patch) p->blockNode(u);
    last = p->plan();
    benchmark::DoNotOptimize(last.cost);
    state.PauseTiming();
    for (NodeId u : patch) p->unblockNode(u);
    (void)p->plan();
    state.ResumeTiming();
  }
  static const char* wn[] = {"near_robot", "near_goal", "far"};
  state.SetLabel(std::string(graphName(static_cast<int>(state.range(0)))) + "/" + p->name() + "/" +
                 wn[where]);
  report(state, last, *p, t.graph.numNodes());
}

void firstArgs(benchmark::internal::Benchmark* b) {
  for (int g : {kThesis91, kThesis182, kThesis273, kPrm1e4, kPrm1e5, kGrid1000})
    for (int k : {0, 1, 2}) b->Args({g, k});
}
void ratioArgs(benchmark::internal::Benchmark* b) {
  for (int g : {kThesis91, kThesis182, kThesis273, kPrm1e4, kPrm1e5, kGrid1000}) b->Args({g});
}
void queryRatioArgs(benchmark::internal::Benchmark* b) {
  for (int g : {kThesis91, kThesis182, kThesis273, kPrm1e4}) b->Args({g});
}
void readoffArgs(benchmark::internal::Benchmark* b) {
  for (int g : {kThesis273, kPrm1e4, kPrm1e5, kGrid1000})
    for (int k : {1, 2}) b->Args({g, k});
}
void replanArgs(benchmark::internal::Benchmark* b) {
  for (int g : {kPrm1e4, kPrm1e5, kGrid1000})
    for (int k : {0, 1, 2})
      for (int w : {0, 1, 2}) b->Args({g, k, w});
}

}  // namespace

BENCHMARK(BM_FirstSearch)->Apply(firstArgs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FirstSearchRatio)->Apply(ratioArgs)->MinTime(2.0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FirstSearchRatioQueries)
    ->Apply(queryRatioArgs)
    ->MinTime(2.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Readoff)->Apply(readoffArgs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Replan)->Apply(replanArgs)->Unit(benchmark::kMillisecond);
