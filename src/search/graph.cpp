// The directed CSR graph with successor and predecessor arcs.
#include "armplan/search/graph.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "armplan/error.hpp"

namespace armplan {

namespace {

void checkCount(size_t edges) {
  // Arc offsets and edge ids are 32-bit.
  if (edges > static_cast<size_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error("DirectedGraph: " + std::to_string(edges) +
                " edges, more than the 2^31 - 1 that edge ids can name");
}

void checkEdge(size_t e, NodeId u, NodeId v, int num_nodes) {
  if (u < 0 || u >= num_nodes || v < 0 || v >= num_nodes)
    throw Error("DirectedGraph: edge " + std::to_string(e) + " (" + std::to_string(u) + " -> " +
                std::to_string(v) + ") has a node outside [0, " + std::to_string(num_nodes) + ")");
}

}  // namespace

DirectedGraph::DirectedGraph(int num_nodes, std::span<const std::pair<NodeId, NodeId>> edges) {
  replaceEdges(num_nodes, 0, edges);
}

namespace {

/// One side (successors or predecessors) of the CSR, updated in place when edges [first, m0)
/// with keys `old_key` (sources or targets) are replaced by `tail`: every row keeps its arcs of
/// edges below `first` (a prefix: arcs are in edge order), shifted in runs of rows, and gets the
/// new edges' arcs after them, the result equal to a full counting sort. plan() allocates
/// everything; apply() then cannot fail.
class CsrUpdate {
 public:
  CsrUpdate(LargeVector<std::int32_t>& start, LargeVector<NodeId>& node, LargeVector<EdgeId>& edge,
            LargeVector<std::int32_t>& arc)
      : start_(start), node_(node), edge_(edge), arc_(arc) {}

  using Pair = std::pair<NodeId, NodeId>;
  /// `side`: the member of a tail pair that is its row (first for successors).
  void plan(size_t n0, size_t n1, size_t first, std::span<const NodeId> old_key,
            std::span<const Pair> tail, NodeId Pair::*side) {
    n1_ = n1;
    first_ = first;
    added_ = tail.size();
    const size_t m1 = first + tail.size();
    // New row lengths, and the rows whose arcs change (sorted).
    len_.assign(n1, 0);
    for (size_t u = 0; u < n0; ++u) len_[u] = start_[u + 1] - start_[u];
    touched_.reserve(old_key.size() + tail.size());
    for (const NodeId u : old_key) {
      --len_[static_cast<size_t>(u)];
      touched_.push_back(u);
    }
    for (const Pair& edge : tail) {
      ++len_[static_cast<size_t>(edge.*side)];
      touched_.push_back(edge.*side);
    }
    std::sort(touched_.begin(), touched_.end());
    touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
    // Kept and new arcs per touched row.
    kept_.assign(touched_.size(), 0);
    fresh_.assign(touched_.size(), 0);
    for (size_t t = 0; t < touched_.size(); ++t) {
      const auto u = static_cast<size_t>(touched_[t]);
      kept_[t] = u < n0 ? start_[u + 1] - start_[u] : 0;
    }
    for (const NodeId u : old_key) --kept_[slot(u)];
    for (const Pair& edge : tail) ++fresh_[slot(edge.*side)];
    // Segments that move as one: runs of untouched rows, and each touched row's kept prefix.
    shift_.assign(n0 + 1, 0);
    std::int32_t at = 0;  // new start of the row
    size_t t = 0;
    for (size_t u = 0; u < n0;) {
      if (t < touched_.size() && static_cast<size_t>(touched_[t]) == u) {
        shift_[u] = at - start_[u];
        if (kept_[t] > 0) segments_.push_back({start_[u], at, kept_[t]});
        at += kept_[t] + fresh_[t];
        ++t;
        ++u;
        continue;
      }
      const size_t end = t < touched_.size() ? std::min<size_t>(touched_[t], n0) : n0;
      const std::int32_t d = at - start_[u];
      for (size_t v = u; v < end; ++v) shift_[v] = d;
      if (start_[end] > start_[u])
        segments_.push_back({start_[u], start_[u] + d, start_[end] - start_[u]});
      at += start_[end] - start_[u];
      u = end;
    }
    node_.reserve(m1);
    edge_.reserve(m1);
    arc_.reserve(m1);
    start_.reserve(n1 + 1);
  }

  /// `key`, `other`: per edge (the new ones written) its row and its other end.
  void apply(const LargeVector<NodeId>& key, const LargeVector<NodeId>& other) {
    const size_t m1 = first_ + added_;
    if (m1 > node_.size()) {
      node_.resize(m1);
      edge_.resize(m1);
    }
    // Left moves in order, then right moves in reverse order: no move overwrites data not yet
    // moved (the new layout keeps the rows' order).
    auto move = [&](const Segment& g) {
      std::memmove(node_.data() + g.to, node_.data() + g.from, sizeof(NodeId) * g.count);
      std::memmove(edge_.data() + g.to, edge_.data() + g.from, sizeof(EdgeId) * g.count);
    };
    for (const Segment& g : segments_)
      if (g.to < g.from) move(g);
    for (size_t k = segments_.size(); k-- > 0;)
      if (segments_[k].to > segments_[k].from) move(segments_[k]);
    node_.resize(m1);
    edge_.resize(m1);
    // Row starts; the kept edges' arc positions follow their rows.
    start_.resize(n1_ + 1);
    start_[0] = 0;
    for (size_t u = 0; u < n1_; ++u) start_[u + 1] = start_[u] + len_[u];
    arc_.resize(m1);
    for (size_t e = 0; e < first_; ++e) arc_[e] += shift_[static_cast<size_t>(key[e])];
    // The new edges' arcs after each row's kept ones, in edge order.
    for (size_t e = first_; e < m1; ++e) {
      const NodeId u = key[e];
      const std::int32_t a = start_[static_cast<size_t>(u)] + kept_[slot(u)]++;
      node_[static_cast<size_t>(a)] = other[e];
      edge_[static_cast<size_t>(a)] = static_cast<EdgeId>(e);
      arc_[e] = a;
    }
  }

 private:
  struct Segment {
    std::int32_t from, to, count;
  };
  size_t slot(NodeId u) const {
    return static_cast<size_t>(std::lower_bound(touched_.begin(), touched_.end(), u) -
                               touched_.begin());
  }
  LargeVector<std::int32_t>& start_;
  LargeVector<NodeId>& node_;
  LargeVector<EdgeId>& edge_;
  LargeVector<std::int32_t>& arc_;
  size_t n1_ = 0, first_ = 0, added_ = 0;
  std::vector<std::int32_t> len_, kept_, fresh_, shift_;
  std::vector<NodeId> touched_;
  std::vector<Segment> segments_;
};

}  // namespace

void DirectedGraph::replaceEdges(int num_nodes, EdgeId first,
                                 std::span<const std::pair<NodeId, NodeId>> tail) {
  if (num_nodes < 0) throw Error("DirectedGraph: negative node count");
  if (first < 0 || first > numEdges())
    throw Error("DirectedGraph::replaceEdges: first edge " + std::to_string(first) +
                " outside [0, " + std::to_string(numEdges()) + "]");
  const auto kept = static_cast<size_t>(first);
  checkCount(kept + tail.size());
  if (num_nodes < num_nodes_)  // the kept edges must stay inside the graph
    for (size_t e = 0; e < kept; ++e) checkEdge(e, source_[e], target_[e], num_nodes);
  for (size_t k = 0; k < tail.size(); ++k)
    checkEdge(kept + k, tail[k].first, tail[k].second, num_nodes);
  // Everything that allocates comes first: a failure leaves the graph as it was.
  const size_t m1 = kept + tail.size();
  const auto n0 = static_cast<size_t>(num_nodes_), n1 = static_cast<size_t>(num_nodes);
  source_.reserve(m1);
  target_.reserve(m1);
  // In place when few edges change on a graph that does not shrink; else a full sort.
  const size_t replaced = source_.size() - kept;
  const bool in_place = num_nodes >= num_nodes_ && !out_start_.empty() &&
                        (replaced + tail.size()) * 16 < source_.size();
  CsrUpdate out(out_start_, out_node_, out_edge_, out_arc_);
  CsrUpdate in(in_start_, in_node_, in_edge_, in_arc_);
  if (in_place) {
    using Pair = CsrUpdate::Pair;
    out.plan(n0, n1, kept, std::span<const NodeId>(source_).subspan(kept), tail, &Pair::first);
    in.plan(n0, n1, kept, std::span<const NodeId>(target_).subspan(kept), tail, &Pair::second);
  } else {
    for (auto* a : {&out_start_, &in_start_}) a->reserve(n1 + 1);
    for (auto* a : {&out_node_, &in_node_}) a->reserve(m1);
    for (auto* a : {&out_edge_, &in_edge_}) a->reserve(m1);
    for (auto* a : {&out_arc_, &in_arc_}) a->reserve(m1);
  }
  num_nodes_ = num_nodes;
  source_.resize(kept);
  target_.resize(kept);
  for (const auto& [u, v] : tail) {  // within the reserved capacity
    source_.push_back(u);
    target_.push_back(v);
  }
  if (!in_place) {
    buildArcs();
    return;
  }
  out.apply(source_, target_);
  in.apply(target_, source_);
}

void DirectedGraph::buildArcs() {
  // Counting sort of the edges by source and by target, into the arrays' existing storage.
  const auto n = static_cast<size_t>(num_nodes_);
  const size_t m = source_.size();
  out_start_.assign(n + 1, 0);
  in_start_.assign(n + 1, 0);
  for (size_t e = 0; e < m; ++e) {
    ++out_start_[static_cast<size_t>(source_[e]) + 1];
    ++in_start_[static_cast<size_t>(target_[e]) + 1];
  }
  for (size_t i = 0; i < n; ++i) {
    out_start_[i + 1] += out_start_[i];
    in_start_[i + 1] += in_start_[i];
  }
  out_node_.resize(m);
  out_edge_.resize(m);
  in_node_.resize(m);
  in_edge_.resize(m);
  out_arc_.resize(m);
  in_arc_.resize(m);
  // Fill cursors: the starts shifted by one node, then restored.
  for (size_t e = 0; e < m; ++e) {
    const NodeId u = source_[e], v = target_[e];
    const std::int32_t oa = out_start_[static_cast<size_t>(u)]++,
                       ia = in_start_[static_cast<size_t>(v)]++;
    out_node_[static_cast<size_t>(oa)] = v;
    out_edge_[static_cast<size_t>(oa)] = static_cast<EdgeId>(e);
    in_node_[static_cast<size_t>(ia)] = u;
    in_edge_[static_cast<size_t>(ia)] = static_cast<EdgeId>(e);
    out_arc_[e] = oa;
    in_arc_[e] = ia;
  }
  for (size_t i = n; i > 0; --i) {
    out_start_[i] = out_start_[i - 1];
    in_start_[i] = in_start_[i - 1];
  }
  out_start_[0] = 0;
  in_start_[0] = 0;
}

size_t DirectedGraph::memoryBytes() const {
  return (source_.capacity() + target_.capacity()) * sizeof(NodeId) +
         (out_start_.capacity() + in_start_.capacity()) * sizeof(std::int32_t) +
         (out_node_.capacity() + in_node_.capacity()) * sizeof(NodeId) +
         (out_edge_.capacity() + in_edge_.capacity()) * sizeof(EdgeId) +
         (out_arc_.capacity() + in_arc_.capacity()) * sizeof(std::int32_t);
}

}  // namespace armplan
