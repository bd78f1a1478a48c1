#pragma once
/// \file
/// Directed graph in compressed sparse row form, with successor and predecessor arcs.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace armplan {

using NodeId = std::int32_t;
using EdgeId = std::int32_t;
inline constexpr NodeId kNoNode = -1;

/// One arc of a node's adjacency: the node at the other end and the directed edge's id.
struct Arc {
  NodeId node;
  EdgeId edge;
};

/// Immutable directed graph (topology only; costs live with the planners). Edge ids are the
/// indices of the edge list given to the constructor. Parallel edges are allowed.
class DirectedGraph {
 public:
  DirectedGraph() = default;
  /// Builds the CSR from (source, target) pairs; throws armplan::Error on an out-of-range node.
  DirectedGraph(int num_nodes, std::span<const std::pair<NodeId, NodeId>> edges);

  [[nodiscard]] int numNodes() const { return num_nodes_; }
  [[nodiscard]] int numEdges() const { return static_cast<int>(source_.size()); }
  [[nodiscard]] NodeId source(EdgeId e) const { return source_[static_cast<size_t>(e)]; }
  [[nodiscard]] NodeId target(EdgeId e) const { return target_[static_cast<size_t>(e)]; }
  [[nodiscard]] std::span<const NodeId> sources() const { return source_; }
  [[nodiscard]] std::span<const NodeId> targets() const { return target_; }
  /// Outgoing arcs of u: (successor, edge u→successor).
  [[nodiscard]] std::span<const Arc> successors(NodeId u) const {
    return {out_.data() + out_start_[static_cast<size_t>(u)],
            out_.data() + out_start_[static_cast<size_t>(u) + 1]};
  }
  /// Incoming arcs of u: (predecessor, edge predecessor→u).
  [[nodiscard]] std::span<const Arc> predecessors(NodeId u) const {
    return {in_.data() + in_start_[static_cast<size_t>(u)],
            in_.data() + in_start_[static_cast<size_t>(u) + 1]};
  }
  /// Index of u's first outgoing arc in the CSR arc order (arcs of u are [offset, offset+deg)).
  [[nodiscard]] std::int32_t successorOffset(NodeId u) const { return out_start_[static_cast<size_t>(u)]; }
  [[nodiscard]] std::int32_t predecessorOffset(NodeId u) const { return in_start_[static_cast<size_t>(u)]; }
  /// Position of edge e among the outgoing / incoming arcs (CSR arc order).
  [[nodiscard]] std::int32_t outArcOf(EdgeId e) const { return out_arc_[static_cast<size_t>(e)]; }
  [[nodiscard]] std::int32_t inArcOf(EdgeId e) const { return in_arc_[static_cast<size_t>(e)]; }
  /// Hints the CPU to fetch u's outgoing (or incoming) arcs into cache. Searches call it when
  /// they first reach a node, long before expanding it: on large graphs the expansion order
  /// defeats the hardware prefetcher and each node's arcs are otherwise a cold miss.
  /// The prefetch helpers are always_inline: GCC's IPA pure-const pass counts
  /// __builtin_prefetch as free of side effects, marks an out-of-line helper `const` and
  /// deletes the call, so without forced inlining the prefetches silently vanish.
  [[gnu::always_inline]] void prefetchSuccessors(NodeId u) const {
    prefetchRange(out_.data() + out_start_[static_cast<size_t>(u)],
                  out_.data() + out_start_[static_cast<size_t>(u) + 1]);
  }
  [[gnu::always_inline]] void prefetchPredecessors(NodeId u) const {
    prefetchRange(in_.data() + in_start_[static_cast<size_t>(u)],
                  in_.data() + in_start_[static_cast<size_t>(u) + 1]);
  }
  /// Prefetches the cache lines of [first, last) for reading (no-op for an empty range).
  template <typename T>
  [[gnu::always_inline]] static void prefetchRange(const T* first, const T* last) {
    if (first == last) return;
    __builtin_prefetch(first, 0, 2);
    __builtin_prefetch(last - 1, 0, 2);
  }
  /// Heap memory held by the graph [bytes].
  [[nodiscard]] size_t memoryBytes() const;

 private:
  int num_nodes_ = 0;
  std::vector<NodeId> source_, target_;
  std::vector<std::int32_t> out_start_, in_start_;
  std::vector<Arc> out_, in_;
  std::vector<std::int32_t> out_arc_, in_arc_;
};

}  // namespace armplan
