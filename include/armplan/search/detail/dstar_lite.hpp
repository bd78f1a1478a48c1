#pragma once
/// \file
/// Internal (detail/): not a stable API; plan through armplan/search/planner.hpp (makePlanner,
/// Planner).
/// D* Lite (Koenig & Likhachev 2002, optimized version), and the search it shares with MPD* Lite
/// (search/detail/mpd_star_lite.hpp).
/// Thread safety: as Planner (one thread at a time per planner; planners may share a graph).

#include <cstdint>
#include <utility>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/indexed_heap.hpp"
#include "armplan/search/planner.hpp"

namespace armplan {

/// Backward incremental search from the goal with a moving start.
///
/// Path costs are ordered lexicographically by (cost, number of edges). The edge count is a
/// tie-break that makes every edge strictly positive, which D* Lite's correctness needs: with
/// plain non-negative costs, zero-cost cycles let two nodes keep vouching for each other's stale
/// g after the path behind them gets dearer. Among equal-cost paths the one with fewer edges
/// wins; returned costs are the plain sums.
///
/// The search of both planners: `store_best_successor` false is D* Lite (path read off by
/// scanning successors for argmin c + g); true is MPD* Lite (each node's rhs-giving successor
/// is stored and kept right on cost increases, decreases and blocks, and the path is followed
/// pointer by pointer in O(path length)). Use DStarLitePlanner or MPDStarLitePlanner.
class ARMPLAN_API DStarLiteSearch : public Planner {
 protected:
  DStarLiteSearch(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
                  Heuristic heuristic, bool store_best_successor);

 public:
  [[nodiscard]] PlannerKind kind() const override {
    return store_best_ ? PlannerKind::MPDStarLite : PlannerKind::DStarLite;
  }
  using Planner::plan;
  [[nodiscard]] PlanStatus plan(const SearchBudget& budget, std::vector<NodeId>& path) override;
  [[nodiscard]] size_t memoryBytes() const override;
  void reserveForReplanning(size_t changes) override;

  /// Path from the current start after plan(): pointer by pointer (MPD* Lite, O(length)) or by
  /// scanning successors for argmin c + g (D* Lite, O(length · degree)). Empty if no path.
  /// Throws armplan::Error on an internal inconsistency (a bug).
  [[nodiscard]] std::vector<NodeId> extractPath() const;

  /// Current g and rhs cost of a node (for tests and reports).
  [[nodiscard]] double g(NodeId u) const { return state_[static_cast<size_t>(u)].g; }
  [[nodiscard]] double rhs(NodeId u) const { return state_[static_cast<size_t>(u)].rhs; }
  /// Stored best successor (MPD* Lite only; kNoNode if none).
  [[nodiscard]] NodeId bestSuccessor(NodeId u) const {
    return store_best_ ? state_[static_cast<size_t>(u)].best : kNoNode;
  }

 private:
  /// Lexicographic path cost: (sum of edge costs, number of edges). All infinite values are equal.
  struct Cost {
    double cost;
    std::int32_t hops;
    bool operator==(const Cost& o) const { return cost == o.cost && hops == o.hops; }
    bool operator<(const Cost& o) const {
      return cost <= o.cost && (cost < o.cost || hops < o.hops);
    }
  };
  static constexpr Cost kInf{kInfinity, 0};
  static Cost extend(double c, const Cost& g) {
    return (c == kInfinity || g.cost == kInfinity) ? kInf : Cost{c + g.cost, g.hops + 1};
  }

  /// g and rhs of one node, packed so an expansion touches one cache line per neighbour.
  struct NodeState {
    double g;
    double rhs;
    std::int32_t g_hops;
    std::int32_t rhs_hops;
    NodeId best;          ///< MPD* Lite: the successor that gives rhs (unused by D* Lite)
    std::uint32_t stamp;  ///< == stamp_ iff the node was touched in the current plan()
  };
  /// The key [min(g,rhs) + h + k_m ; min(g,rhs)], with min(g,rhs) a Cost, is ordered
  /// lexicographically by (k1, hops, k2). Only k1 and hops are stored: for a queued node, k2 is
  /// its current min(g, rhs).cost, because every change of a queued node's g or rhs re-keys it
  /// (a start move makes k1 stale, never k2). So a heap entry is 16 bytes, as in A*, and the
  /// comparator reads k2 from the node state on the rare ties of k1 and hops. Packed to 12
  /// bytes, so that key + id is 16 (see IndexedHeap::Entry).
#pragma pack(push, 4)
  struct Key {
    double k1;
    std::int32_t hops;
  };
#pragma pack(pop)
  struct KeyLess {
    const NodeState* state;
    [[nodiscard]] double k2(NodeId u) const {
      const NodeState& s = state[static_cast<size_t>(u)];
      return (s.rhs < s.g || (s.rhs == s.g && s.rhs_hops < s.g_hops)) ? s.rhs : s.g;
    }
    bool operator()(const Key& a, NodeId ia, const Key& b, NodeId ib) const {
      const std::uint64_t ka = keyBits(a.k1), kb = keyBits(b.k1);  // k1 >= +0 (see keyBits)
      if (ka != kb) [[likely]]
        return ka < kb;
      return a.hops != b.hops ? a.hops < b.hops : k2(ia) < k2(ib);
    }
  };
  [[nodiscard]] Cost gOf(NodeId u) const {
    const NodeState& s = state_[static_cast<size_t>(u)];
    return {s.g, s.g_hops};
  }
  [[nodiscard]] Cost rhsOf(NodeId u) const {
    const NodeState& s = state_[static_cast<size_t>(u)];
    return {s.rhs, s.rhs_hops};
  }
  void setG(NodeId u, Cost c) {
    NodeState& s = state_[static_cast<size_t>(u)];
    s.g = c.cost;
    s.g_hops = c.hops;
  }
  void setRhs(NodeId u, Cost c) {
    NodeState& s = state_[static_cast<size_t>(u)];
    s.rhs = c.cost;
    s.rhs_hops = c.hops;
  }
  /// Lexicographic key order, k2 included (see Key).
  [[nodiscard]] bool keyLess(const Key& a, NodeId ia, const Key& b, NodeId ib) const {
    return KeyLess{state_.data()}(a, ia, b, ib);
  }
  [[nodiscard]] Key calculateKey(NodeId u) const;
  void updateVertex(NodeId u);
  void recomputeRhs(NodeId u);
  /// Both return true when the budget ran out before the search finished.
  bool computeShortestPath(const BudgetClock& clock);
  /// The first computeShortestPath up to the start's expansion, specialised (see the .cpp).
  bool firstSearch(const BudgetClock& clock);
  /// Path from the start into `path`; false on an internal inconsistency.
  bool readOff(std::vector<NodeId>& path) const;
  /// Applies logged cost changes within the budget; true if it ran out with some left.
  bool applyChanges(const BudgetClock& clock);
  void touch(NodeId u);

  bool store_best_;
  LargeVector<NodeState> state_;
  std::uint32_t stamp_ = 0;  ///< current plan()'s touch stamp
  IndexedHeap<Key, 4, KeyLess> open_;
  double km_ = 0.0;
  /// True once the start has moved: queued keys may then be stale (h(start, ·) and k_m
  /// changed) and are re-checked lazily when popped. Before that every key is exact.
  bool keys_may_be_stale_ = false;
  NodeId last_ = kNoNode;
  bool initialized_ = false;
  SearchStats stats_;
};

/// D* Lite: backward incremental search; the path is read off by scanning successors.
class ARMPLAN_API DStarLitePlanner final : public DStarLiteSearch {
 public:
  DStarLitePlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
                   Heuristic heuristic = {})
      : DStarLiteSearch(graph, std::move(costs), start, goal, std::move(heuristic), false) {}
};

}  // namespace armplan
