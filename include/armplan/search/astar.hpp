#pragma once
/// \file
/// A* (forward, closed set, memory reused between queries) and Dijkstra.

#include <cstdint>
#include <vector>

#include "armplan/search/indexed_heap.hpp"
#include "armplan/search/planner.hpp"

namespace armplan {

/// Forward A* from the start; every plan() searches from scratch with the current costs (the
/// baseline a user would otherwise pick). Ties on f are broken toward smaller g, as D* Lite's
/// second key component does. With a consistent heuristic each node is expanded at most once;
/// an inconsistent one re-opens closed nodes, so the result stays optimal for admissible h.
class AStarPlanner final : public Planner {
 public:
  AStarPlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
               Heuristic heuristic = {});
  [[nodiscard]] PlannerKind kind() const override { return PlannerKind::AStar; }
  [[nodiscard]] PlanResult plan() override;
  [[nodiscard]] size_t memoryBytes() const override;

 private:
  struct Key {
    double f, g;
    bool operator<(const Key& o) const { return f < o.f || (f == o.f && g < o.g); }
  };
  /// Per-node state in one 16-byte record (one cache miss per neighbour).
  struct NodeState {
    double g = kInfinity;
    NodeId parent = kNoNode;
    std::uint32_t seen = 0;  ///< generation stamp: g/parent valid iff seen == gen_
  };
  std::vector<NodeState> node_;
  std::uint32_t gen_ = 0;
  IndexedHeap<Key> open_;
};

/// Single-source shortest-path costs from `source` over edges with `costs` (>= 0, +∞ allowed).
[[nodiscard]] std::vector<double> dijkstra(const DirectedGraph& graph,
                                           const std::vector<double>& costs, NodeId source);

}  // namespace armplan
