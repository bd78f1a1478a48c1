#pragma once
/// \file
/// Internal (detail/): not a stable API; plan through armplan/search/planner.hpp (makePlanner,
/// Planner).
/// A* (forward, closed set, memory reused between queries) and Dijkstra.
/// Thread safety: as Planner (one thread at a time per planner); dijkstra() is reentrant.

#include <cstdint>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/indexed_heap.hpp"
#include "armplan/search/planner.hpp"

namespace armplan {

/// Forward A* from the start; every plan() searches from scratch with the current costs (the
/// baseline a user would otherwise pick). The open list is keyed by f alone (16-byte heap
/// entries, one comparison per child: about 25 % faster on the 10^6-node grid than (f, g)
/// keys); ties on f are broken by heap order. With a consistent heuristic each node is
/// expanded at most once; an inconsistent one re-opens closed nodes, so the result stays
/// optimal for admissible h.
class ARMPLAN_API AStarPlanner final : public Planner {
 public:
  AStarPlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
               Heuristic heuristic = {});
  [[nodiscard]] PlannerKind kind() const override { return PlannerKind::AStar; }
  using Planner::plan;
  [[nodiscard]] PlanStatus plan(const SearchBudget& budget, std::vector<NodeId>& path) override;
  [[nodiscard]] size_t memoryBytes() const override;
  void reserveForReplanning(size_t changes) override;

 private:
  using Key = double;  ///< f = g + h [cost units]
  /// Per-node state in one 24-byte record (one cache miss per neighbour).
  struct NodeState {
    double g = kInfinity;
    double h = 0.0;  ///< heuristic to the goal, computed once per query on first touch
    NodeId parent = kNoNode;
    std::uint32_t seen = 0;  ///< generation stamp: g/h/parent valid iff seen == gen_
  };
  LargeVector<NodeState> node_;
  std::uint32_t gen_ = 0;
  /// f >= +0, so it orders like its bits (see keyBits).
  struct KeyLess {
    bool operator()(double a, double b) const { return keyBits(a) < keyBits(b); }
  };
  IndexedHeap<Key, 4, KeyLess> open_;
  bool suspended_ = false;  ///< the last call ran out of budget; its search can resume
  NodeId suspended_start_ = kNoNode;
  bool goal_reached_ = false;  ///< the suspended search had reached the goal (read-off left)
};

/// Single-source shortest-path costs from `source` over edges with `costs` (>= 0, +∞ allowed).
[[nodiscard]] ARMPLAN_API std::vector<double> dijkstra(const DirectedGraph& graph,
                                                       const std::vector<double>& costs,
                                                       NodeId source);

}  // namespace armplan
