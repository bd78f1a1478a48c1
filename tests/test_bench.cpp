// The benchmark harness: its statistics, the phases it replays against an ordinary execution,
// the planners' agreement check, the generated graphs, and `arm_plan bench` end to end with
// its JSON checked against docs/bench.schema.json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "bench_harness.hpp"
#include "search_graphs.hpp"
#include "shell.hpp"

using namespace armplan;
using namespace armplan::harness;
namespace fs = std::filesystem;

namespace {

std::string scenario(const std::string& name) {
  return std::string(ARMPLAN_SCENARIO_DIR) + "/" + name + ".yaml";
}

BenchOptions fastOptions() {
  BenchOptions o;
  o.repetitions = 3;
  o.edge_runs_per_sample = 1e3;
  o.node_runs_per_sample = 1e3;
  o.scaling_max_nodes = 1000;
  o.quick = true;
  return o;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Bench, SpreadIsTheOrderStatistics) {
  const Spread s = spreadOf({5.0, 1.0, 3.0, 2.0, 4.0});
  EXPECT_EQ(s.samples, 5);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.q1, 2.0);
  EXPECT_DOUBLE_EQ(s.q3, 4.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
  const Spread e = spreadOf({4.0, 1.0, 2.0, 3.0});  // interpolated between order statistics
  EXPECT_DOUBLE_EQ(e.median, 2.5);
  EXPECT_DOUBLE_EQ(e.q1, 1.75);
  EXPECT_DOUBLE_EQ(e.q3, 3.25);
  EXPECT_EQ(spreadOf({}).samples, 0);
}

TEST(Bench, PhasesAreTheExecutionsAndEveryPlannerFindsItsCosts) {
  // The harness replays the scenario's events at the nodes where they fired; each phase's cost
  // must be what an ordinary execution with the same planner found there.
  for (const char* name : {"cmp3_91_nodes", "case7_new_obstacle"}) {
    const Scenario s = loadScenario(scenario(name));
    const auto setup = prepare(s);
    const ScenarioBench b = benchScenario(s, *setup, fastOptions());
    ASSERT_TRUE(b.costs_agree) << b.disagreement;
    for (PlannerKind k : {PlannerKind::AStar, PlannerKind::DStarLite, PlannerKind::MPDStarLite}) {
      const RunResult r = execute(s, *setup, k);
      ASSERT_EQ(b.phases.size(), 1 + r.replans.size()) << name;
      for (size_t f = 0; f < b.phases.size(); ++f) {
        const Phase& ph = b.phases[f];
        ASSERT_EQ(ph.planners.size(), 3u);
        const PlannerPhase* p = nullptr;
        for (const PlannerPhase& q : ph.planners)
          if (q.planner == k) p = &q;
        ASSERT_NE(p, nullptr);
        const double expect = f == 0 ? r.initial_cost : r.replans[f - 1].cost;
        EXPECT_NEAR(p->cost, expect, 1e-9 * expect) << name << " " << ph.name;
        if (f > 0) {
          EXPECT_EQ(ph.start, r.replans[f - 1].at);
          EXPECT_EQ(ph.events, r.replans[f - 1].events);
          EXPECT_GT(p->update.median, 0.0);
        }
        EXPECT_GT(p->stats.expansions, 0);
        EXPECT_GT(p->stats.max_heap_size, 0);
        EXPECT_GT(p->memory_bytes, 0u);
        EXPECT_EQ(p->plan.samples, 3);
        EXPECT_GT(p->plan.median, 0.0);
        EXPECT_LE(p->search.median, p->plan.median * 1.5);
        if (k == PlannerKind::AStar) {
          EXPECT_DOUBLE_EQ(p->vs_astar.median, 1.0);
        }
      }
    }
    EXPECT_EQ(b.best_path_nodes,
              static_cast<int>(execute(s, *setup, PlannerKind::AStar).initial_path.size()));
    EXPECT_GE(b.phases.size(), 2u) << name;  // both have a replanning event
  }
}

TEST(Bench, ThousandsOfPlannersAndWorldUpdatesHoldBoundedMemory) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine holds freed memory";
#endif
  auto resident = [] {  // [bytes], 0 where /proc is missing
    std::ifstream statm("/proc/self/statm");
    long pages = 0, rss = 0;
    return statm >> pages >> rss ? rss * sysconf(_SC_PAGESIZE) : 0L;
  };
  if (resident() == 0) GTEST_SKIP() << "no /proc/self/statm";
  // Every replay creates a motion planner and re-checks the roadmap around a new obstacle in
  // parallel (all cores), as a controller does at its rate: the process must not grow with the
  // number of planners and updates.
  const Scenario s = loadScenario(scenario("cmp2_91_nodes"));
  const auto setup = prepare(s);
  BenchOptions o;
  o.repetitions = 6;
  o.edge_runs_per_sample = 3e4;
  (void)benchScenario(s, *setup, o);
  const long before = resident();
  o.repetitions = 60;
  const ScenarioBench b = benchScenario(s, *setup, o);
  const long grown = resident() - before;
  ASSERT_GE(b.samples * b.runs_per_sample * 3, 5000) << "too few updates to tell";
  EXPECT_LT(grown, 6L << 20) << "resident memory grew by " << grown << " bytes";
}

TEST(Bench, DifferentCostsAreADisagreement) {
  ScenarioBench b;
  b.phases.push_back({"initial", {}, 0, 0, {}});
  b.phases.push_back({"replan 1", {"x"}, 3, 2, {}});
  for (PlannerKind k : {PlannerKind::AStar, PlannerKind::DStarLite}) {
    PlannerPhase p;
    p.planner = k;
    p.cost = 2.0;
    b.phases[0].planners.push_back(p);
    p.cost = std::numeric_limits<double>::infinity();
    b.phases[1].planners.push_back(p);
  }
  checkAgreement(b);
  EXPECT_TRUE(b.costs_agree);
  b.phases[1].planners[1].cost = 7.5;
  checkAgreement(b);
  EXPECT_FALSE(b.costs_agree);
  EXPECT_NE(b.disagreement.find("replan 1"), std::string::npos) << b.disagreement;
  BenchReport r;
  r.scenarios.push_back(b);
  EXPECT_FALSE(r.ok());
}

TEST(Bench, GeneratedGraphsAgreeAndGrow) {
  const std::vector<ScalingPoint> pts = benchScaling(fastOptions());
  ASSERT_EQ(pts.size(), 2u);  // 10^2 and 10^3 nodes
  EXPECT_EQ(pts[0].nodes, 100);
  EXPECT_EQ(pts[1].nodes, 1000);
  for (const ScalingPoint& g : pts) {
    EXPECT_TRUE(g.costs_agree);
    EXPECT_GT(g.path_nodes, 2);
    EXPECT_GT(g.blocked_nodes, 0);
    ASSERT_EQ(g.planners.size(), 3u);
    for (const ScalingResult& p : g.planners) {
      EXPECT_TRUE(std::isfinite(p.cost));
      EXPECT_GT(p.first.median, 0.0);
      for (int w = 0; w < 3; ++w) {
        EXPECT_TRUE(std::isfinite(p.replan_cost[w]));
        EXPECT_GE(p.replan_cost[w], 0.0);
      }
    }
  }
  // A larger graph needs more work for the first search.
  EXPECT_GT(pts[1].planners[0].first_stats.expansions, pts[0].planners[0].first_stats.expansions);
}

TEST(Bench, CommandWritesEveryOutputAndItsJsonMatchesTheSchema) {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("armplan_bench_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::string cli = ARMPLAN_CLI;
  const test::Output o =
      test::sh(cli + " bench " + scenario("cmp1_91_nodes") + " " + scenario("cmp2_91_nodes") +
               " --quick --repetitions 2 --scaling 1000 --out " + (d / "out").string());
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("identical path costs: yes"), std::string::npos) << o.text;
  for (const char* f :
       {"bench.json", "bench.csv", "scaling.csv", "report.md", "fig4_4_open_list.svg",
        "fig4_5_time.svg", "scaling_first_search.svg", "scaling_replan.svg"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  const std::string report = readFile(d / "out" / "report.md");
  for (const char* s : {"Table 4.3", "Table 4.4", "2450.375", "43806", "Scaling with roadmap size",
                        "cmp1_91_nodes", "## Machine"})
    EXPECT_NE(report.find(s), std::string::npos) << s;
  // One CSV row per scenario, phase and planner (each cmp scenario has one replan).
  const std::string csv = readFile(d / "out" / "bench.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 2 * 3) << csv;
  // Nothing is overwritten without --force.
  const test::Output again = test::sh(cli + " bench " + scenario("cmp1_91_nodes") +
                                      " --quick --scaling 0 --out " + (d / "out").string());
  EXPECT_EQ(again.code, 2) << again.text;
  // The schema check (python3-jsonschema; installed by scripts/deps.sh).
  const test::Output py = test::sh("python3 -c 'import jsonschema'");
  if (py.code != 0) GTEST_SKIP() << "python3-jsonschema is not installed";
  const test::Output check =
      test::sh("python3 " + std::string(ARMPLAN_SOURCE_DIR) + "/scripts/check_bench_json.py " +
               (d / "out" / "bench.json").string());
  EXPECT_EQ(check.code, 0) << check.text;
  fs::remove_all(d);
}

TEST(Bench, GeneratedGraphIsTheExactKnnGraph) {
  // Brute force: each point's k nearest (ties by index), symmetrized, both directions.
  for (const int dim : {2, 3, 6}) {
    const int n = 1500, k = 10;
    const bench::TestGraph t = bench::knnGraph(n, dim, k, 7 + static_cast<unsigned>(dim));
    std::set<std::pair<NodeId, NodeId>> expect;
    for (int i = 0; i < n; ++i) {
      std::vector<std::pair<double, int>> d;
      for (int j = 0; j < n; ++j)
        if (j != i) d.push_back({(t.points.col(j) - t.points.col(i)).squaredNorm(), j});
      std::sort(d.begin(), d.end());
      for (int m = 0; m < k; ++m) {
        expect.insert({i, d[static_cast<size_t>(m)].second});
        expect.insert({d[static_cast<size_t>(m)].second, i});
      }
    }
    std::set<std::pair<NodeId, NodeId>> got;
    for (NodeId u = 0; u < t.graph.numNodes(); ++u)
      for (const Arc& a : t.graph.successors(u)) got.insert({u, a.node});
    EXPECT_EQ(got, expect) << "dim " << dim;
    EXPECT_EQ(t.cost.size(), expect.size());
  }
}
