// The planners against Dijkstra from scratch after random change sequences, budgets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "armplan/error.hpp"
#include "armplan/search/detail/astar.hpp"
#include "armplan/search/detail/dstar_lite.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"
#include "armplan/search/detail/indexed_heap.hpp"
#include "armplan/search/detail/mpd_star_lite.hpp"

using namespace armplan;

namespace {

/// Independent oracle: textbook Dijkstra with a lazy std::priority_queue, distances to `goal`
/// from every node (run on the reversed graph).
std::vector<double> oracleToGoal(int n, const std::vector<std::pair<NodeId, NodeId>>& edges,
                                 const std::vector<double>& cost, NodeId goal) {
  std::vector<std::vector<std::pair<int, double>>> rev(static_cast<size_t>(n));
  for (size_t e = 0; e < edges.size(); ++e)
    if (cost[e] < kInfinity)
      rev[static_cast<size_t>(edges[e].second)].push_back({edges[e].first, cost[e]});
  std::vector<double> d(static_cast<size_t>(n), kInfinity);
  using QE = std::pair<double, int>;
  std::priority_queue<QE, std::vector<QE>, std::greater<>> pq;
  d[static_cast<size_t>(goal)] = 0.0;
  pq.push({0.0, goal});
  while (!pq.empty()) {
    auto [du, u] = pq.top();
    pq.pop();
    if (du > d[static_cast<size_t>(u)]) continue;
    for (auto [p, c] : rev[static_cast<size_t>(u)])
      if (du + c < d[static_cast<size_t>(p)]) {
        d[static_cast<size_t>(p)] = du + c;
        pq.push({du + c, p});
      }
  }
  return d;
}

/// Checks that `path` is a real start→goal path over finite edges and returns its cheapest cost.
double realPathCost(const std::vector<NodeId>& path,
                    const std::vector<std::pair<NodeId, NodeId>>& edges,
                    const std::vector<double>& cost, NodeId start, NodeId goal) {
  EXPECT_FALSE(path.empty());
  if (path.empty()) return kInfinity;
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  double total = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    double best = kInfinity;
    for (size_t e = 0; e < edges.size(); ++e)
      if (edges[e].first == path[i] && edges[e].second == path[i + 1])
        best = std::min(best, cost[e]);
    EXPECT_LT(best, kInfinity) << "hop " << path[i] << " -> " << path[i + 1] << " is not an edge";
    total += best;
  }
  return total;
}

}  // namespace

// The randomized sweep: random directed graphs, random change batches, moving start; every
// planner's cost equals an independent Dijkstra's after every batch, and paths are real paths.
TEST(Planners, RandomChangeSequencesMatchDijkstra) {
  std::mt19937_64 rng(12345);
  int checks = 0, no_path = 0, zero_edges = 0, large_found = 0;
  std::int64_t sliced_calls = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    // Mostly small graphs; every 100th has over 1024 nodes, where the searches prefetch.
    const int n =
        trial % 100 == 99 ? 1024 + static_cast<int>(rng() % 512) : 2 + static_cast<int>(rng() % 60);
    const bool euclid = trial % 2 == 0;  // heuristic on, costs >= distance; else h = 0, zero costs
    Eigen::MatrixXd pts = Eigen::MatrixXd::Random(2, n);
    std::vector<std::pair<NodeId, NodeId>> edges;
    std::vector<double> cost;
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double density = 0.5 + 4.0 * u01(rng);
    auto draw = [&](NodeId a, NodeId b) {
      const double dist = (pts.col(b) - pts.col(a)).norm();
      if (euclid) return dist * (1.0 + 2.0 * u01(rng));
      const double r = u01(rng);
      return r < 0.15 ? 0.0 : std::round(5.0 * r * 4) / 4;  // quantized: many ties, zero edges
    };
    for (int k = 0; k < static_cast<int>(density * n); ++k) {
      const NodeId a = static_cast<NodeId>(rng() % static_cast<unsigned>(n));
      const NodeId b = static_cast<NodeId>(rng() % static_cast<unsigned>(n));
      if (a == b) continue;
      edges.push_back({a, b});
      cost.push_back(draw(a, b));
      zero_edges += cost.back() == 0.0;
    }
    const DirectedGraph graph(n, edges);
    const NodeId goal = static_cast<NodeId>(rng() % static_cast<unsigned>(n));
    NodeId start = static_cast<NodeId>(rng() % static_cast<unsigned>(n));
    // Built-in closed form, or a user callable: half the distance, or (every eighth trial)
    // half the distance minus 0.3, which goes negative and is clamped to max(0, h) (still
    // consistent, and h(a, a) = 0 again).
    Heuristic h = !euclid          ? Heuristic{}
                  : trial % 4 == 0 ? euclideanHeuristic(pts)
                  : trial % 8 == 2 ? Heuristic([&pts](NodeId a, NodeId b) {
                      return 0.5 * (pts.col(b) - pts.col(a)).norm() - 0.3;
                    })
                                   : Heuristic([&pts](NodeId a, NodeId b) {
                                       return 0.5 * (pts.col(b) - pts.col(a)).norm();
                                     });
    DStarLitePlanner dstar(graph, cost, start, goal, h);
    MPDStarLitePlanner mpd(graph, cost, start, goal, h);
    AStarPlanner astar(graph, cost, start, goal, h);
    // The same searches in budgeted slices, resumed until done; changes and start moves also
    // arrive while a search is suspended.
    DStarLitePlanner dstar_b(graph, cost, start, goal, h);
    MPDStarLitePlanner mpd_b(graph, cost, start, goal, h);
    AStarPlanner astar_b(graph, cost, start, goal, h);
    const std::initializer_list<Planner*> all{&dstar, &mpd, &astar, &dstar_b, &mpd_b, &astar_b};
    std::vector<NodeId> buffer;
    auto sliced = [&](Planner& p) {
      SearchBudget b;
      b.max_expansions = 1 + static_cast<std::int64_t>(rng() % 8);
      PlanResult r;
      int calls = 0;
      do {
        r.status = p.plan(b, buffer);
        EXPECT_LE(p.lastStats().expansions, b.max_expansions);
        ++calls;
      } while (r.status == PlanStatus::BudgetExhausted && calls < 100000);
      r.path = buffer;
      r.cost = p.lastCost();
      sliced_calls += calls;
      return r;
    };
    std::vector<double> base = cost;
    std::vector<char> blocked(static_cast<size_t>(n), 0);
    for (int batch = 0; batch < 8; ++batch) {
      std::vector<double> eff(base.size());
      for (size_t e = 0; e < base.size(); ++e)
        eff[e] = blocked[static_cast<size_t>(edges[e].first)] ||
                         blocked[static_cast<size_t>(edges[e].second)]
                     ? kInfinity
                     : base[e];
      const double truth = oracleToGoal(n, edges, eff, goal)[static_cast<size_t>(start)];
      const PlanResult rd = dstar.plan(), rm = mpd.plan(), ra = astar.plan();
      const PlanResult rdb = sliced(dstar_b), rmb = sliced(mpd_b), rab = sliced(astar_b);
      for (const PlanResult* r : {&rd, &rm, &ra, &rdb, &rmb, &rab}) {
        ++checks;
        if (truth == kInfinity) {
          EXPECT_EQ(r->status, PlanStatus::NoPath) << "trial " << trial << " batch " << batch;
          continue;
        }
        ASSERT_TRUE(r->found()) << "trial " << trial << " batch " << batch;
        EXPECT_NEAR(r->cost, truth, 1e-9) << "trial " << trial << " batch " << batch;
        EXPECT_NEAR(realPathCost(r->path, edges, eff, start, goal), truth, 1e-9)
            << "trial " << trial << " batch " << batch;
      }
      if (truth == kInfinity) ++no_path;
      if (truth < kInfinity && n >= 1024) ++large_found;
      // Move the start a few steps along the current path.
      if (rm.status == PlanStatus::Found && rm.path.size() > 1 && rng() % 2) {
        start = rm.path[std::min<size_t>(rm.path.size() - 1, 1 + rng() % 3)];
        for (Planner* p : all) p->setStart(start);
      }
      // A random batch of changes.
      std::vector<EdgeCostChange> changes;
      const int m = static_cast<int>(edges.size());
      for (int k = 0; m > 0 && k < 1 + static_cast<int>(rng() % 6); ++k) {
        const EdgeId e = static_cast<EdgeId>(rng() % static_cast<unsigned>(m));
        double c;
        switch (rng() % 4) {
          case 0:
            c = base[static_cast<size_t>(e)] * (1.0 + 3.0 * u01(rng));
            break;  // increase
          case 1:
            c = euclid ? (pts.col(edges[static_cast<size_t>(e)].second) -
                          pts.col(edges[static_cast<size_t>(e)].first))
                             .norm()
                       : 0.0;
            break;  // decrease
          case 2:
            c = kInfinity;
            break;  // to +∞
          default:
            c = draw(edges[static_cast<size_t>(e)].first,
                     edges[static_cast<size_t>(e)].second);  // from +∞ too
        }
        changes.push_back({e, c});
        base[static_cast<size_t>(e)] = c;
      }
      for (Planner* p : all) p->setEdgeCosts(changes);
      // One slice with the new costs, leaving the budgeted searches suspended (usually) for
      // the blocks below and the next batch's start move.
      SearchBudget one;
      one.max_expansions = 1;
      for (Planner* p : std::initializer_list<Planner*>{&dstar_b, &mpd_b, &astar_b})
        (void)p->plan(one, buffer);
      if (rng() % 3 == 0) {
        const NodeId b = static_cast<NodeId>(rng() % static_cast<unsigned>(n));
        if (b != goal && b != start) {
          blocked[static_cast<size_t>(b)] ^= 1;
          for (Planner* p : all)
            blocked[static_cast<size_t>(b)] ? p->blockNode(b) : p->unblockNode(b);
        }
      }
    }
  }
  EXPECT_GT(checks, 30000);
  EXPECT_GT(no_path, 100);                      // the sweep really covers unreachable goals
  EXPECT_GT(zero_edges, 1000);                  // and zero-cost edges
  EXPECT_GT(large_found, 20);                   // and paths on graphs where the searches prefetch
  EXPECT_GT(sliced_calls, checks / 2 + 15000);  // budgeted searches really were cut into slices
}

// Sec. 2.5.1 worked example: 12 nodes on a 4 x 3 grid, orthogonal cost 1.0, diagonal 1.4,
// no heuristic, goal node 1, start node 12; nodes 4 and 9 are obstacles. The robot moves to
// node 8, then node 5 turns out blocked (fig. 2.13) and the path is repaired from node 8.
//   row 0:  1  2  3
//   row 1:  4  5  6        (4 = obstacle)
//   row 2:  7  8  9        (9 = obstacle)
//   row 3: 10 11 12
TEST(Planners, ThesisTwelveNodeExample) {
  std::vector<std::pair<NodeId, NodeId>> edges;
  std::vector<double> cost;
  auto id = [](int r, int c) { return static_cast<NodeId>(r * 3 + c); };  // node k is id k-1
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c)
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dr == 0 && dc == 0) || r + dr < 0 || r + dr > 3 || c + dc < 0 || c + dc > 2)
            continue;
          edges.push_back({id(r, c), id(r + dr, c + dc)});
          cost.push_back(dr != 0 && dc != 0 ? 1.4 : 1.0);
        }
  const DirectedGraph graph(12, edges);
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar}) {
    auto planner = makePlanner(kind, graph, cost, /*start=*/11, /*goal=*/0);
    planner->blockNode(3);  // node 4
    planner->blockNode(8);  // node 9
    const PlanResult first = planner->plan();
    ASSERT_EQ(first.status, PlanStatus::Found);
    EXPECT_EQ(first.path, (std::vector<NodeId>{11, 7, 4, 0})) << planner->name();  // 12 → 8 → 5 → 1
    EXPECT_NEAR(first.cost, 3.8, 1e-12);
    planner->setStart(7);   // robot reached node 8
    planner->blockNode(4);  // node 5 is not accessible
    const PlanResult second = planner->plan();
    ASSERT_EQ(second.status, PlanStatus::Found);
    EXPECT_EQ(second.path, (std::vector<NodeId>{7, 5, 1, 0})) << planner->name();  // 8 → 6 → 2 → 1
    EXPECT_NEAR(second.cost, 3.8, 1e-12);
    if (kind != PlannerKind::AStar) {
      EXPECT_LT(second.stats.expansions, 12) << "repair touches part of the graph only";
    }
  }
}

TEST(Planners, EdgeCases) {
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar}) {
    {  // graph of one node
      const DirectedGraph g(1, std::vector<std::pair<NodeId, NodeId>>{});
      auto p = makePlanner(kind, g, {}, 0, 0);
      const PlanResult r = p->plan();
      EXPECT_EQ(r.status, PlanStatus::StartIsGoal);
      EXPECT_EQ(r.path, std::vector<NodeId>{0});
      EXPECT_EQ(r.cost, 0.0);
    }
    const std::vector<std::pair<NodeId, NodeId>> edges{{0, 1}, {1, 2}, {0, 3}, {3, 2}, {2, 4}};
    const DirectedGraph g(5, edges);
    {  // goal unreachable (edges point away from it), then a change reopens a path
      auto p = makePlanner(kind, g, {1, 1, 1, 1, kInfinity}, 0, 4);
      EXPECT_EQ(p->plan().status, PlanStatus::NoPath);
      EXPECT_EQ(p->plan().status, PlanStatus::NoPath);  // idempotent
      const EdgeCostChange ch{4, 2.0};
      p->setEdgeCosts({&ch, 1});
      const PlanResult r = p->plan();
      ASSERT_EQ(r.status, PlanStatus::Found);
      EXPECT_NEAR(r.cost, 4.0, 1e-12);
    }
    {  // all successors of the start blocked, then one unblocked
      auto p = makePlanner(kind, g, {1, 1, 2, 2, 1}, 0, 4);
      EXPECT_NEAR(p->plan().cost, 3.0, 1e-12);
      p->blockNode(1);
      p->blockNode(3);
      EXPECT_EQ(p->plan().status, PlanStatus::NoPath);
      p->unblockNode(3);
      const PlanResult r = p->plan();
      EXPECT_EQ(r.path, (std::vector<NodeId>{0, 3, 2, 4}));
      EXPECT_NEAR(r.cost, 5.0, 1e-12);
    }
    {  // start == goal on a bigger graph, then moving the start away
      auto p = makePlanner(kind, g, {1, 1, 1, 1, 1}, 2, 2);
      EXPECT_EQ(p->plan().status, PlanStatus::StartIsGoal);
      p->setStart(0);
      EXPECT_NEAR(p->plan().cost, 2.0, 1e-12);  // 0 → 1 → 2
    }
    EXPECT_THROW(makePlanner(kind, g, {1, 1, 1, 1}, 0, 4), Error);      // wrong cost count
    EXPECT_THROW(makePlanner(kind, g, {1, -1, 1, 1, 1}, 0, 4), Error);  // negative cost
    EXPECT_THROW(makePlanner(kind, g, {1, 1, 1, 1, 1}, 0, 7), Error);   // unknown goal
  }
}

TEST(Planners, MPDStarBestSuccessorsFormTheTree) {
  // After planning, every consistent node's stored successor attains its rhs.
  std::mt19937_64 rng(77);
  const int n = 300;
  std::vector<std::pair<NodeId, NodeId>> edges;
  std::vector<double> cost;
  for (int k = 0; k < 6 * n; ++k) {
    const NodeId a = static_cast<NodeId>(rng() % n), b = static_cast<NodeId>(rng() % n);
    if (a == b) continue;
    edges.push_back({a, b});
    cost.push_back(1.0 + static_cast<double>(rng() % 100) / 10.0);
  }
  const DirectedGraph graph(n, edges);
  MPDStarLitePlanner mpd(graph, cost, 0, 1, {});
  (void)mpd.plan();
  for (int round = 0; round < 20; ++round) {
    std::vector<EdgeCostChange> ch;
    for (int k = 0; k < 10; ++k)
      ch.push_back({static_cast<EdgeId>(rng() % edges.size()),
                    rng() % 4 == 0 ? kInfinity : 1.0 + static_cast<double>(rng() % 100) / 10.0});
    mpd.setEdgeCosts(ch);
    (void)mpd.plan();
    for (NodeId u = 0; u < n; ++u) {
      if (u == 1 || mpd.rhs(u) == kInfinity) continue;
      const NodeId b = mpd.bestSuccessor(u);
      ASSERT_NE(b, kNoNode);
      double best = kInfinity;
      for (const Arc& a : graph.successors(u))
        if (a.node == b) best = std::min(best, mpd.edgeCost(a.edge) + mpd.g(b));
      EXPECT_DOUBLE_EQ(best, mpd.rhs(u)) << "node " << u;
    }
  }
}
