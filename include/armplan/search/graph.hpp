#pragma once
/// \file
/// Directed graph in compressed sparse row form, with successor and predecessor arcs.
/// Thread safety: a DirectedGraph is immutable after construction and safe to share.

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"

namespace armplan {

using NodeId = std::int32_t;
using EdgeId = std::int32_t;
inline constexpr NodeId kNoNode = -1;

/// One arc of a node's adjacency: the node at the other end and the directed edge's id.
struct ARMPLAN_API Arc {
  NodeId node;
  EdgeId edge;
};

/// A node's arcs: the neighbour ids and edge ids are stored in separate arrays (searches read
/// only the ids of the neighbours), and this view zips them back into Arc values.
class ARMPLAN_API ArcView {
 public:
  class iterator {
   public:
    using value_type = Arc;
    using difference_type = std::ptrdiff_t;
    iterator() = default;
    iterator(const NodeId* node, const EdgeId* edge) : node_(node), edge_(edge) {}
    Arc operator*() const { return Arc{*node_, *edge_}; }
    iterator& operator++() {
      ++node_;
      ++edge_;
      return *this;
    }
    iterator operator++(int) {
      iterator old = *this;
      ++*this;
      return old;
    }
    bool operator==(const iterator& o) const { return node_ == o.node_; }

   private:
    const NodeId* node_ = nullptr;
    const EdgeId* edge_ = nullptr;
  };

  ArcView(const NodeId* node, const EdgeId* edge, size_t size)
      : node_(node), edge_(edge), size_(size) {}
  [[nodiscard]] size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] Arc operator[](size_t k) const { return Arc{node_[k], edge_[k]}; }
  [[nodiscard]] iterator begin() const { return {node_, edge_}; }
  [[nodiscard]] iterator end() const { return {node_ + size_, edge_ + size_}; }
  /// The neighbour ids alone (what a search's inner loop reads).
  [[nodiscard]] std::span<const NodeId> nodes() const { return {node_, size_}; }

 private:
  const NodeId* node_;
  const EdgeId* edge_;
  size_t size_;
};

/// Immutable directed graph (topology only; costs live with the planners). Edge ids are the
/// indices of the edge list given to the constructor. Parallel edges are allowed.
class ARMPLAN_API DirectedGraph {
 public:
  DirectedGraph() = default;
  /// Builds the CSR from (source, target) pairs; throws armplan::Error on an out-of-range node.
  DirectedGraph(int num_nodes, std::span<const std::pair<NodeId, NodeId>> edges);
  /// Keeps edges [0, first), replaces the others by `tail` (ids first, first + 1, …) and gives
  /// the graph `num_nodes` nodes, reusing the arrays' storage; throws armplan::Error on an
  /// out-of-range node or `first`, and then leaves the graph as it was.
  void replaceEdges(int num_nodes, EdgeId first, std::span<const std::pair<NodeId, NodeId>> tail);

  [[nodiscard]] int numNodes() const { return num_nodes_; }
  [[nodiscard]] int numEdges() const { return static_cast<int>(source_.size()); }
  [[nodiscard]] NodeId source(EdgeId e) const { return source_[static_cast<size_t>(e)]; }
  [[nodiscard]] NodeId target(EdgeId e) const { return target_[static_cast<size_t>(e)]; }
  [[nodiscard]] std::span<const NodeId> sources() const { return source_; }
  [[nodiscard]] std::span<const NodeId> targets() const { return target_; }
  /// Outgoing arcs of u: (successor, edge u→successor).
  [[nodiscard]] ArcView successors(NodeId u) const {
    return arcs(out_node_, out_edge_, out_start_, u);
  }
  /// Incoming arcs of u: (predecessor, edge predecessor→u).
  [[nodiscard]] ArcView predecessors(NodeId u) const {
    return arcs(in_node_, in_edge_, in_start_, u);
  }
  /// Successor (predecessor) ids of u alone, in arc order: a search's inner loop reads these and
  /// the arc-ordered costs, never the edge ids.
  [[nodiscard]] std::span<const NodeId> successorNodes(NodeId u) const {
    return {out_node_.data() + out_start_[static_cast<size_t>(u)],
            out_node_.data() + out_start_[static_cast<size_t>(u) + 1]};
  }
  [[nodiscard]] std::span<const NodeId> predecessorNodes(NodeId u) const {
    return {in_node_.data() + in_start_[static_cast<size_t>(u)],
            in_node_.data() + in_start_[static_cast<size_t>(u) + 1]};
  }
  /// Index of u's first outgoing arc in the CSR arc order (arcs of u are [offset, offset+deg)).
  [[nodiscard]] std::int32_t successorOffset(NodeId u) const {
    return out_start_[static_cast<size_t>(u)];
  }
  [[nodiscard]] std::int32_t predecessorOffset(NodeId u) const {
    return in_start_[static_cast<size_t>(u)];
  }
  /// Position of edge e among the outgoing / incoming arcs (CSR arc order).
  [[nodiscard]] std::int32_t outArcOf(EdgeId e) const { return out_arc_[static_cast<size_t>(e)]; }
  [[nodiscard]] std::int32_t inArcOf(EdgeId e) const { return in_arc_[static_cast<size_t>(e)]; }
  /// Hints the CPU to fetch u's successor (or predecessor) ids into cache. Searches call it when
  /// they first reach a node, long before expanding it: on large graphs the expansion order
  /// defeats the hardware prefetcher and each node's arcs are otherwise a cold miss.
  /// The prefetch helpers are always_inline: GCC's IPA pure-const pass counts
  /// __builtin_prefetch as free of side effects, marks an out-of-line helper `const` and
  /// deletes the call, so without forced inlining the prefetches silently vanish.
  ARMPLAN_ALWAYS_INLINE void prefetchSuccessors(NodeId u) const {
    const std::span<const NodeId> s = successorNodes(u);
    prefetchRange(s.data(), s.data() + s.size());
  }
  ARMPLAN_ALWAYS_INLINE void prefetchPredecessors(NodeId u) const {
    const std::span<const NodeId> s = predecessorNodes(u);
    prefetchRange(s.data(), s.data() + s.size());
  }
  /// Prefetches the cache lines of [first, last) for reading (no-op for an empty range).
  template <typename T>
  ARMPLAN_ALWAYS_INLINE static void prefetchRange(const T* first, const T* last) {
    if (first == last) return;
    ARMPLAN_PREFETCH(first, 0, 2);
    ARMPLAN_PREFETCH(last - 1, 0, 2);
  }
  /// Heap memory held by the graph [bytes].
  [[nodiscard]] size_t memoryBytes() const;

 private:
  static ArcView arcs(const LargeVector<NodeId>& node, const LargeVector<EdgeId>& edge,
                      const LargeVector<std::int32_t>& start, NodeId u) {
    const auto b = static_cast<size_t>(start[static_cast<size_t>(u)]);
    const auto e = static_cast<size_t>(start[static_cast<size_t>(u) + 1]);
    return {node.data() + b, edge.data() + b, e - b};
  }

  void buildArcs();

  int num_nodes_ = 0;
  // Large arrays live on huge pages (see HugePageAllocator): searches visit them in graph order.
  LargeVector<NodeId> source_, target_;
  LargeVector<std::int32_t> out_start_, in_start_;
  LargeVector<NodeId> out_node_, in_node_;  ///< neighbour per arc, CSR order
  LargeVector<EdgeId> out_edge_, in_edge_;  ///< edge id per arc, CSR order
  LargeVector<std::int32_t> out_arc_, in_arc_;
};

}  // namespace armplan
