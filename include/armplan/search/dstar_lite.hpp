#pragma once
/// \file
/// D* Lite (Koenig & Likhachev 2002, optimized version) and MPD* Lite (the thesis's variant that
/// keeps each node's best successor so the path is read off pointer by pointer).

#include <cstdint>
#include <vector>

#include "armplan/search/indexed_heap.hpp"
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
/// `store_best_successor` false: D* Lite, path read off by scanning successors for argmin c + g.
/// true: MPD* Lite, each node's rhs-giving successor is stored and kept right on cost increases,
/// decreases and blocks, and the path is followed pointer by pointer in O(path length).
class DStarLitePlanner final : public Planner {
 public:
  DStarLitePlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start,
                   NodeId goal, Heuristic heuristic = {}, bool store_best_successor = true);
  [[nodiscard]] PlannerKind kind() const override {
    return store_best_ ? PlannerKind::MPDStarLite : PlannerKind::DStarLite;
  }
  [[nodiscard]] PlanResult plan() override;
  [[nodiscard]] size_t memoryBytes() const override;

  /// Path from the current start after plan(): pointer by pointer (MPD* Lite, O(length)) or by
  /// scanning successors for argmin c + g (D* Lite, O(length · degree)). Empty if no path.
  [[nodiscard]] std::vector<NodeId> extractPath() const;

  /// Current g and rhs cost of a node (for tests and reports).
  [[nodiscard]] double g(NodeId u) const { return g_cost_[static_cast<size_t>(u)]; }
  [[nodiscard]] double rhs(NodeId u) const { return rhs_cost_[static_cast<size_t>(u)]; }
  /// Stored best successor (MPD* Lite only; kNoNode if none).
  [[nodiscard]] NodeId bestSuccessor(NodeId u) const {
    return store_best_ ? best_[static_cast<size_t>(u)] : kNoNode;
  }

 private:
  /// Lexicographic path cost: (sum of edge costs, number of edges). All infinite values are equal.
  struct Cost {
    double cost;
    std::int32_t hops;
    bool operator==(const Cost& o) const { return cost == o.cost && hops == o.hops; }
    bool operator<(const Cost& o) const { return cost < o.cost || (cost == o.cost && hops < o.hops); }
  };
  /// Key [min(g,rhs) + h + k_m ; min(g,rhs)] with min(g,rhs) a Cost.
  struct Key {
    double k1;
    double k2;
    std::int32_t hops;
    bool operator<(const Key& o) const {
      if (k1 != o.k1) return k1 < o.k1;
      if (hops != o.hops) return hops < o.hops;
      return k2 < o.k2;
    }
  };
  static constexpr Cost kInf{kInfinity, 0};
  static Cost extend(double c, const Cost& g) {
    return (c == kInfinity || g.cost == kInfinity) ? kInf : Cost{c + g.cost, g.hops + 1};
  }

  [[nodiscard]] Cost gOf(NodeId u) const {
    return {g_cost_[static_cast<size_t>(u)], g_hops_[static_cast<size_t>(u)]};
  }
  [[nodiscard]] Cost rhsOf(NodeId u) const {
    return {rhs_cost_[static_cast<size_t>(u)], rhs_hops_[static_cast<size_t>(u)]};
  }
  void setG(NodeId u, Cost c) {
    g_cost_[static_cast<size_t>(u)] = c.cost;
    g_hops_[static_cast<size_t>(u)] = c.hops;
  }
  void setRhs(NodeId u, Cost c) {
    rhs_cost_[static_cast<size_t>(u)] = c.cost;
    rhs_hops_[static_cast<size_t>(u)] = c.hops;
  }
  [[nodiscard]] Key calculateKey(NodeId u) const;
  void updateVertex(NodeId u);
  void recomputeRhs(NodeId u);
  void computeShortestPath();
  void applyChanges();
  void touch(NodeId u);

  bool store_best_;
  // g and rhs as (cost, hops), stored in separate arrays to keep per-node memory small.
  std::vector<double> g_cost_, rhs_cost_;
  std::vector<std::int32_t> g_hops_, rhs_hops_;
  std::vector<NodeId> best_;              ///< MPD* Lite: successor that gives rhs
  std::vector<std::uint64_t> touched_;    ///< bitset of nodes touched in this plan()
  std::vector<std::int32_t> touched_words_;  ///< words of touched_ to clear at the next plan()
  IndexedHeap<Key> open_;
  double km_ = 0.0;
  NodeId last_ = kNoNode;
  bool initialized_ = false;
  SearchStats stats_;
};

}  // namespace armplan
