#pragma once
/// \file
/// Mutable edge costs and node blocks over a DirectedGraph, with the change log planners consume.
/// Thread safety: const members may be called from many threads; set, block, unblock and the
/// change log need exclusive access.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/graph.hpp"

namespace armplan {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A requested change: edge `edge` now costs `cost` (>= 0, may be +∞).
struct ARMPLAN_API EdgeCostChange {
  EdgeId edge;
  double cost;
};

/// Base cost per edge plus a blocked flag per node; the effective cost of u→v is +∞ if u or v
/// is blocked, else the base cost. Effective costs are kept in the graph's successor-arc and
/// predecessor-arc orders, so a search's inner loop reads one contiguous cost per arc and needs
/// no block checks. Every change to an effective cost is logged with the value it had before,
/// until the log is taken.
class ARMPLAN_API EdgeCosts {
 public:
  struct Logged {
    EdgeId edge;
    double old_cost;  ///< effective cost before the first change since the log was last taken
  };

  EdgeCosts(const DirectedGraph& graph, std::vector<double> costs);

  /// Effective cost of edge e (+∞ if an end is blocked).
  [[nodiscard]] double cost(EdgeId e) const {
    return out_cost_[static_cast<size_t>(graph_->outArcOf(e))];
  }
  [[nodiscard]] double baseCost(EdgeId e) const { return base_[static_cast<size_t>(e)]; }
  [[nodiscard]] bool blocked(NodeId u) const { return blocked_[static_cast<size_t>(u)] != 0; }
  /// Hot-loop access: effective costs in the graph's successor-arc and predecessor-arc order,
  /// aligned with DirectedGraph::successorNodes / predecessorNodes from successorOffset /
  /// predecessorOffset (so a node's neighbours and their costs are contiguous).
  [[nodiscard]] const double* successorCosts() const { return out_cost_.data(); }
  [[nodiscard]] const double* predecessorCosts() const { return in_cost_.data(); }
  /// Prefetches u's successor (predecessor) ids and their costs: what expanding u in a forward
  /// (backward) search reads (see DirectedGraph::prefetchSuccessors, also on always_inline).
  ARMPLAN_ALWAYS_INLINE void prefetchSuccessors(NodeId u) const {
    const std::span<const NodeId> s = graph_->successorNodes(u);
    DirectedGraph::prefetchRange(s.data(), s.data() + s.size());
    const double* c = out_cost_.data() + graph_->successorOffset(u);
    DirectedGraph::prefetchRange(c, c + s.size());
  }
  ARMPLAN_ALWAYS_INLINE void prefetchPredecessors(NodeId u) const {
    const std::span<const NodeId> s = graph_->predecessorNodes(u);
    DirectedGraph::prefetchRange(s.data(), s.data() + s.size());
    const double* c = in_cost_.data() + graph_->predecessorOffset(u);
    DirectedGraph::prefetchRange(c, c + s.size());
  }

  /// Sets base costs. Transactional: throws armplan::Error, changing nothing, if any entry has
  /// a negative or NaN cost or an unknown edge.
  void set(std::span<const EdgeCostChange> changes);
  /// True if set(changes) would accept every entry. Never throws, never allocates.
  [[nodiscard]] bool acceptable(std::span<const EdgeCostChange> changes) const noexcept;
  /// Blocks (unblocks) u: every edge into or out of it becomes +∞ (gets its base cost back,
  /// unless its other end is blocked). Throws armplan::Error on an unknown node.
  void block(NodeId u);
  void unblock(NodeId u);

  /// Edges whose effective cost may have changed since the last call (each once, with the
  /// effective cost it had at the last call). Clears the log.
  [[nodiscard]] std::vector<Logged> takeChanges();
  /// Calls fn(const Logged&) for each logged edge as takeChanges would return it, then clears the
  /// log keeping its memory (no allocation).
  template <typename Fn>
  void consumeChanges(Fn&& fn) {
    for (const Logged& l : log_) {
      logged_[static_cast<size_t>(l.edge)] = 0;
      fn(l);
    }
    log_.clear();
  }
  /// The same, one logged edge at a time (latest first) while `stop()` is false; true if the
  /// log was emptied. The entries left stay logged for a later call.
  template <typename Fn, typename Stop>
  bool consumeChanges(Fn&& fn, Stop&& stop) {
    while (!log_.empty()) {
      if (stop()) return false;
      const Logged l = log_.back();
      log_.pop_back();
      logged_[static_cast<size_t>(l.edge)] = 0;
      fn(l);
    }
    return true;
  }
  /// Reserves room for `edges` logged edges, so that changes up to that many between two
  /// searches do not allocate.
  void reserveLog(size_t edges) { log_.reserve(edges); }
  [[nodiscard]] bool hasChanges() const { return !log_.empty(); }
  [[nodiscard]] size_t memoryBytes() const;

 private:
  void logEdge(EdgeId e);
  void checkNode(NodeId u, const char* what) const;
  /// Recomputes the effective cost of e from its base cost and the block flags of its ends.
  void refresh(EdgeId e);
  template <typename Fn>
  void forEachIncidentEdge(NodeId u, Fn fn) const;

  const DirectedGraph* graph_;
  LargeVector<double> base_;  ///< base cost per edge id
  LargeVector<double> out_cost_,
      in_cost_;  ///< effective cost per arc (successor / predecessor order)
  LargeVector<std::uint8_t> blocked_;
  std::vector<std::uint8_t> logged_;
  std::vector<Logged> log_;
};

}  // namespace armplan
