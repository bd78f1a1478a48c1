// The search's data structures: the indexed heap against a reference, the huge-page allocator,
// the directed graph's edge replacement against a fresh build, the heuristics' closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>

#include "armplan/error.hpp"
#include "armplan/search/detail/dstar_lite.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"
#include "armplan/search/detail/indexed_heap.hpp"

using namespace armplan;

TEST(IndexedHeap, RandomOperationsMatchReference) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const int cap = 1 + static_cast<int>(rng() % 200);
    IndexedHeap<double, 4> heap(cap);
    IndexedHeap<double, 2> binary(cap);
    std::map<int, double> ref;  // id → key
    std::multiset<double> keys;
    std::uniform_int_distribution<int> pick(0, cap - 1);
    std::uniform_int_distribution<int> small(0, 20);  // many equal keys
    for (int op = 0; op < 2000; ++op) {
      const int id = pick(rng);
      const double key = small(rng) * 0.5;
      switch (rng() % 5) {
        case 0:
        case 1:  // push or update (either direction)
          if (ref.count(id)) {
            keys.erase(keys.find(ref[id]));
            heap.update(id, key);
            binary.update(id, key);
          } else {
            heap.push(id, key);
            binary.push(id, key);
          }
          ref[id] = key;
          keys.insert(key);
          break;
        case 2:  // remove arbitrary
          if (ref.count(id)) {
            heap.remove(id);
            binary.remove(id);
            keys.erase(keys.find(ref[id]));
            ref.erase(id);
          }
          break;
        case 3:  // pop
          if (!ref.empty()) {
            const int top = heap.top().id;
            ASSERT_EQ(heap.top().key, *keys.begin());
            ASSERT_EQ(ref.at(top), heap.top().key);
            heap.pop();
            keys.erase(keys.find(ref[top]));
            ref.erase(top);
            binary.remove(top);
          }
          break;
        default:  // increase key of a present id
          if (ref.count(id)) {
            keys.erase(keys.find(ref[id]));
            ref[id] += 3.0;
            keys.insert(ref[id]);
            heap.update(id, ref[id]);
            binary.update(id, ref[id]);
          }
      }
      ASSERT_EQ(heap.size(), static_cast<int>(ref.size()));
      ASSERT_EQ(binary.size(), static_cast<int>(ref.size()));
      for (int i = 0; i < cap; i += 17) ASSERT_EQ(heap.contains(i), ref.count(i) == 1);
      if (!ref.empty()) {
        ASSERT_EQ(heap.top().key, *keys.begin());
        ASSERT_EQ(binary.top().key, *keys.begin());
      }
      if (op % 97 == 0) {
        ASSERT_TRUE(heap.valid());
        ASSERT_TRUE(binary.valid());
      }
    }
    heap.clear();
    EXPECT_TRUE(heap.empty());
    for (int i = 0; i < cap; ++i) EXPECT_FALSE(heap.contains(i));
  }
}

// A comparator that sees the ids (as D* Lite's does): keys tie often, and ties are broken by a
// secondary value looked up per id, which the caller keeps current for every queued id.
TEST(IndexedHeap, IdAwareComparatorMatchesReference) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    const int cap = 1 + static_cast<int>(rng() % 300);
    std::vector<int> secondary(static_cast<size_t>(cap), 0);
    struct Less {
      const std::vector<int>* sec;
      bool operator()(double a, std::int32_t ia, double b, std::int32_t ib) const {
        if (a != b) return a < b;
        return (*sec)[static_cast<size_t>(ia)] < (*sec)[static_cast<size_t>(ib)];
      }
    };
    IndexedHeap<double, 4, Less> heap(cap, Less{&secondary});
    std::set<std::pair<std::pair<double, int>, int>> ref;  // ((key, secondary), id)
    std::map<int, double> key_of;
    std::uniform_int_distribution<int> pick(0, cap - 1);
    std::uniform_int_distribution<int> small(0, 6);
    for (int op = 0; op < 3000; ++op) {
      const int id = pick(rng);
      auto erase = [&](int i) {
        ref.erase({{key_of.at(i), secondary[static_cast<size_t>(i)]}, i});
        key_of.erase(i);
      };
      const double key = small(rng);
      const int sec = small(rng);
      if (rng() % 3 != 0) {  // push or re-key (secondary set before the heap sees the id)
        const bool present = key_of.count(id) == 1;
        if (present) erase(id);
        secondary[static_cast<size_t>(id)] = sec;
        if (present)
          heap.update(id, key);
        else
          heap.push(id, key);
        key_of[id] = key;
        ref.insert({{key, sec}, id});
      } else if (!ref.empty()) {
        if (rng() % 2 == 0) {
          const int top = heap.top().id;
          ASSERT_EQ(ref.begin()->first,
                    std::make_pair(heap.top().key, secondary[static_cast<size_t>(top)]));
          heap.pop();
          erase(top);
        } else if (key_of.count(id)) {
          heap.remove(id);
          erase(id);
        }
      }
      ASSERT_EQ(heap.size(), static_cast<int>(ref.size()));
      if (!ref.empty()) {
        const int top = heap.top().id;
        ASSERT_EQ(ref.begin()->first,
                  std::make_pair(heap.top().key, secondary[static_cast<size_t>(top)]));
      }
      if (op % 61 == 0) {
        ASSERT_TRUE(heap.valid());
      }
    }
  }
}

// Vectors across the 2 MiB threshold: growth copies the contents, large blocks are 2 MiB-aligned
// (Linux), and every block goes back the way it came (ASan checks the pairing).
TEST(HugePageAllocator, VectorsGrowShrinkAndAlign) {
  LargeVector<std::int32_t> v;
  for (std::int32_t i = 0; i < 3'000'000; ++i) v.push_back(i * 7);
  for (std::int32_t i = 0; i < 3'000'000; i += 997) ASSERT_EQ(v[static_cast<size_t>(i)], i * 7);
  if (detail::hugePagesSupported()) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % detail::kHugePage, 0u);
  }
  LargeVector<double> copy(1'000'003, 2.5);
  copy = LargeVector<double>(10, 1.0);  // large block freed, small one allocated
  EXPECT_EQ(copy.size(), 10u);
  v.resize(5);
  v.shrink_to_fit();
  EXPECT_EQ(v[4], 28);
  LargeVector<char> small(100, 'x');
  EXPECT_EQ(small[99], 'x');
}

// The inline closed forms against their formulas in every dimension (2, 3, 6 and 7 are unrolled),
// user callables, and the default h = 0.
namespace {

/// Every array a DirectedGraph exposes equals `b`'s.
void expectSameGraph(const DirectedGraph& a, const DirectedGraph& b) {
  ASSERT_EQ(a.numNodes(), b.numNodes());
  ASSERT_EQ(a.numEdges(), b.numEdges());
  for (EdgeId e = 0; e < a.numEdges(); ++e) {
    ASSERT_EQ(a.source(e), b.source(e)) << "edge " << e;
    ASSERT_EQ(a.target(e), b.target(e)) << "edge " << e;
    ASSERT_EQ(a.outArcOf(e), b.outArcOf(e)) << "edge " << e;
    ASSERT_EQ(a.inArcOf(e), b.inArcOf(e)) << "edge " << e;
  }
  auto same = [](ArcView x, ArcView y) {
    if (x.size() != y.size()) return false;
    for (size_t k = 0; k < x.size(); ++k)
      if (x[k].node != y[k].node || x[k].edge != y[k].edge) return false;
    return true;
  };
  for (NodeId u = 0; u < a.numNodes(); ++u) {
    ASSERT_EQ(a.successorOffset(u), b.successorOffset(u)) << "node " << u;
    ASSERT_EQ(a.predecessorOffset(u), b.predecessorOffset(u)) << "node " << u;
    ASSERT_TRUE(same(a.successors(u), b.successors(u))) << "node " << u;
    ASSERT_TRUE(same(a.predecessors(u), b.predecessors(u))) << "node " << u;
  }
}

}  // namespace

// replaceEdges (in place for small tails, a full sort otherwise) against a graph built from
// scratch on the same edge list, over random sequences that grow, shrink and rewire the tail.
TEST(DirectedGraph, ReplacedEdgesEqualAFreshBuild) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 40; ++trial) {
    const int base_nodes = 1 + static_cast<int>(rng() % 300);
    std::vector<std::pair<NodeId, NodeId>> edges;
    const int base_edges = static_cast<int>(rng() % (8 * static_cast<unsigned>(base_nodes)));
    for (int e = 0; e < base_edges; ++e)
      edges.emplace_back(static_cast<NodeId>(rng() % static_cast<unsigned>(base_nodes)),
                         static_cast<NodeId>(rng() % static_cast<unsigned>(base_nodes)));
    DirectedGraph g(base_nodes, edges);
    int nodes = base_nodes;
    for (int step = 0; step < 30; ++step) {
      const auto first = static_cast<EdgeId>(
          rng() % 4 == 0 ? rng() % (edges.size() + 1)
                         : edges.size() - std::min<size_t>(edges.size(), rng() % 30));
      const int extra = static_cast<int>(rng() % 4);  // nodes past the kept edges' largest
      NodeId largest = -1;
      for (EdgeId e = 0; e < first; ++e)
        largest = std::max(
            {largest, edges[static_cast<size_t>(e)].first, edges[static_cast<size_t>(e)].second});
      nodes = std::max(largest + 1, 1) + extra + (rng() % 3 == 0 ? 0 : base_nodes / 2);
      std::vector<std::pair<NodeId, NodeId>> tail;
      const int count = static_cast<int>(rng() % 25);
      for (int k = 0; k < count; ++k)
        tail.emplace_back(static_cast<NodeId>(rng() % static_cast<unsigned>(nodes)),
                          static_cast<NodeId>(rng() % static_cast<unsigned>(nodes)));
      edges.resize(static_cast<size_t>(first));
      edges.insert(edges.end(), tail.begin(), tail.end());
      g.replaceEdges(nodes, first, tail);
      expectSameGraph(g, DirectedGraph(nodes, edges));
      if (HasFatalFailure()) return;
    }
  }
  // Bad input leaves the graph as it was.
  DirectedGraph g(3, std::vector<std::pair<NodeId, NodeId>>{{0, 1}, {1, 2}});
  const std::vector<std::pair<NodeId, NodeId>> bad{{0, 3}};
  EXPECT_THROW(g.replaceEdges(3, 1, bad), Error);
  EXPECT_THROW(g.replaceEdges(3, 3, {}), Error);
  EXPECT_THROW(g.replaceEdges(1, 2, {}), Error);  // kept edge 1 -> 2 outside one node
  expectSameGraph(g, DirectedGraph(3, std::vector<std::pair<NodeId, NodeId>>{{0, 1}, {1, 2}}));
}

TEST(Heuristics, ClosedFormsMatchTheirFormulas) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int dim = 1; dim <= 9; ++dim) {
    const int n = 40;
    Eigen::MatrixXd x(dim, n);
    std::vector<double> pe(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      for (int d = 0; d < dim; ++d) x(d, i) = u(rng);
      pe[static_cast<size_t>(i)] = 10.0 * u(rng);
    }
    const double w = 0.5 + std::abs(u(rng)), we = 0.3, wl = 1.7, kappa = 0.8;
    const Heuristic e = euclideanHeuristic(x, w);
    const Heuristic eb = energyBoundHeuristic(pe, x, we, wl, kappa);
    const Heuristic copy = eb;  // copies share the data
    Heuristic source = e;
    const Heuristic moved = std::move(source);  // a move is a copy: both stay usable
    EXPECT_EQ(moved(0, n - 1), e(0, n - 1));
    EXPECT_EQ(source(0, n - 1), e(0, n - 1));  // NOLINT(bugprone-use-after-move)
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; b += 3) {
        const double dist = (x.col(b) - x.col(a)).norm();
        const double rise = std::max(0.0, pe[static_cast<size_t>(b)] - pe[static_cast<size_t>(a)]);
        EXPECT_NEAR(e(a, b), w * dist, 1e-12) << "dim " << dim;
        EXPECT_NEAR(eb(a, b), we * kappa * rise + wl * dist, 1e-12) << "dim " << dim;
        EXPECT_EQ(copy(a, b), eb(a, b));
      }
    EXPECT_EQ(e(3, 3), 0.0);
    EXPECT_FALSE(e.isZero());
  }
  const Heuristic zero;
  EXPECT_TRUE(zero.isZero());
  EXPECT_EQ(zero(1, 2), 0.0);
  EXPECT_TRUE(zeroHeuristic().isZero());
  const Heuristic user([](NodeId a, NodeId b) { return 10.0 * a + b; });
  EXPECT_FALSE(user.isZero());
  EXPECT_EQ(user(3, 4), 34.0);
  const Heuristic negative([](NodeId a, NodeId b) { return a == b ? -0.0 : -1.0 * (a + b); });
  EXPECT_EQ(negative(2, 5), 0.0);              // clamped to max(0, h)
  EXPECT_FALSE(std::signbit(negative(2, 2)));  // and -0 is +0
  EXPECT_THROW((void)euclideanHeuristic(Eigen::MatrixXd::Constant(2, 3, NAN)), Error);
  EXPECT_THROW((void)euclideanHeuristic(Eigen::MatrixXd::Zero(2, 3), kInfinity), Error);
  EXPECT_THROW((void)energyBoundHeuristic({1.0, NAN, 0.0}, Eigen::MatrixXd::Zero(2, 3), 1.0, 1.0),
               Error);
  EXPECT_THROW((void)euclideanHeuristic(Eigen::MatrixXd::Zero(2, 3), -1.0), Error);
  EXPECT_THROW((void)energyBoundHeuristic({1.0}, Eigen::MatrixXd::Zero(2, 3), 1.0, 1.0), Error);
}
