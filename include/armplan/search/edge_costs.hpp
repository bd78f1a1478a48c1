#pragma once
/// \file
/// Mutable edge costs and node blocks over a DirectedGraph, with the change log planners consume.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "armplan/search/graph.hpp"

namespace armplan {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A requested change: edge `edge` now costs `cost` (>= 0, may be +∞).
struct EdgeCostChange {
  EdgeId edge;
  double cost;
};

/// Base cost per edge plus a blocked flag per node; the effective cost of u→v is +∞ if u or v
/// is blocked, else the base cost. Every change to an effective cost is logged with the value it
/// had before, until the log is taken.
class EdgeCosts {
 public:
  struct Logged {
    EdgeId edge;
    double old_cost;  ///< effective cost before the first change since the log was last taken
  };

  EdgeCosts(const DirectedGraph& graph, std::vector<double> costs);

  [[nodiscard]] double cost(EdgeId e) const {
    const size_t i = static_cast<size_t>(e);
    return (blocked_[static_cast<size_t>(source_[i])] | blocked_[static_cast<size_t>(target_[i])])
               ? kInfinity
               : out_base_[static_cast<size_t>(graph_->outArcOf(e))];
  }
  [[nodiscard]] double baseCost(EdgeId e) const {
    return out_base_[static_cast<size_t>(graph_->outArcOf(e))];
  }
  [[nodiscard]] bool blocked(NodeId u) const { return blocked_[static_cast<size_t>(u)] != 0; }
  /// Hot-loop access: base costs in the graph's successor-arc order and predecessor-arc order
  /// (so a node's arcs and their costs are contiguous), and the per-node block flags. The
  /// effective cost of an arc between u and w is +∞ if blocked(u) or blocked(w).
  [[nodiscard]] const double* successorCosts() const { return out_base_.data(); }
  [[nodiscard]] const double* predecessorCosts() const { return in_base_.data(); }
  [[nodiscard]] const std::uint8_t* blockedFlags() const { return blocked_.data(); }
  /// Prefetches u's outgoing (incoming) arcs and their costs: what expanding u in a forward
  /// (backward) search reads (see DirectedGraph::prefetchSuccessors, also on always_inline).
  [[gnu::always_inline]] void prefetchSuccessors(NodeId u) const {
    graph_->prefetchSuccessors(u);
    const double* c = out_base_.data() + graph_->successorOffset(u);
    DirectedGraph::prefetchRange(c, c + graph_->successors(u).size());
  }
  [[gnu::always_inline]] void prefetchPredecessors(NodeId u) const {
    graph_->prefetchPredecessors(u);
    const double* c = in_base_.data() + graph_->predecessorOffset(u);
    DirectedGraph::prefetchRange(c, c + graph_->predecessors(u).size());
  }

  /// Sets base costs; throws armplan::Error on a negative or NaN cost or unknown edge.
  void set(std::span<const EdgeCostChange> changes);
  void block(NodeId u);
  void unblock(NodeId u);

  /// Edges whose effective cost may have changed since the last call (each once, with the
  /// effective cost it had at the last call). Clears the log.
  [[nodiscard]] std::vector<Logged> takeChanges();
  [[nodiscard]] bool hasChanges() const { return !log_.empty(); }
  [[nodiscard]] size_t memoryBytes() const;

 private:
  void logEdge(EdgeId e);
  void checkNode(NodeId u, const char* what) const;

  const DirectedGraph* graph_;
  std::span<const NodeId> source_, target_;
  std::vector<double> out_base_, in_base_;
  std::vector<std::uint8_t> blocked_;
  std::vector<std::uint8_t> logged_;
  std::vector<Logged> log_;
};

}  // namespace armplan
