// The directed CSR graph with successor and predecessor arcs.
#include "armplan/search/graph.hpp"

#include <cstdint>
#include <limits>
#include <string>

#include "armplan/error.hpp"

namespace armplan {

DirectedGraph::DirectedGraph(int num_nodes, std::span<const std::pair<NodeId, NodeId>> edges)
    : num_nodes_(num_nodes) {
  if (num_nodes < 0) throw Error("DirectedGraph: negative node count");
  // Arc offsets and edge ids are 32-bit.
  if (edges.size() > static_cast<size_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error("DirectedGraph: " + std::to_string(edges.size()) +
                " edges, more than the 2^31 - 1 that edge ids can name");
  const size_t n = static_cast<size_t>(num_nodes);
  source_.reserve(edges.size());
  target_.reserve(edges.size());
  out_start_.assign(n + 1, 0);
  in_start_.assign(n + 1, 0);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [u, v] = edges[e];
    if (u < 0 || u >= num_nodes || v < 0 || v >= num_nodes)
      throw Error("DirectedGraph: edge " + std::to_string(e) + " (" + std::to_string(u) + " -> " +
                  std::to_string(v) + ") has a node outside [0, " + std::to_string(num_nodes) +
                  ")");
    source_.push_back(u);
    target_.push_back(v);
    ++out_start_[static_cast<size_t>(u) + 1];
    ++in_start_[static_cast<size_t>(v) + 1];
  }
  for (size_t i = 0; i < n; ++i) {
    out_start_[i + 1] += out_start_[i];
    in_start_[i + 1] += in_start_[i];
  }
  out_node_.resize(edges.size());
  out_edge_.resize(edges.size());
  in_node_.resize(edges.size());
  in_edge_.resize(edges.size());
  std::vector<std::int32_t> out_fill(out_start_.begin(), out_start_.end() - 1);
  std::vector<std::int32_t> in_fill(in_start_.begin(), in_start_.end() - 1);
  out_arc_.resize(edges.size());
  in_arc_.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [u, v] = edges[e];
    const std::int32_t oa = out_fill[static_cast<size_t>(u)]++,
                       ia = in_fill[static_cast<size_t>(v)]++;
    out_node_[static_cast<size_t>(oa)] = v;
    out_edge_[static_cast<size_t>(oa)] = static_cast<EdgeId>(e);
    in_node_[static_cast<size_t>(ia)] = u;
    in_edge_[static_cast<size_t>(ia)] = static_cast<EdgeId>(e);
    out_arc_[e] = oa;
    in_arc_[e] = ia;
  }
}

size_t DirectedGraph::memoryBytes() const {
  return (source_.capacity() + target_.capacity()) * sizeof(NodeId) +
         (out_start_.capacity() + in_start_.capacity()) * sizeof(std::int32_t) +
         (out_node_.capacity() + in_node_.capacity()) * sizeof(NodeId) +
         (out_edge_.capacity() + in_edge_.capacity()) * sizeof(EdgeId) +
         (out_arc_.capacity() + in_arc_.capacity()) * sizeof(std::int32_t);
}

}  // namespace armplan
