#include "armplan/search/astar.hpp"

#include <algorithm>
#include <chrono>

namespace armplan {

AStarPlanner::AStarPlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start,
                           NodeId goal, Heuristic heuristic)
    : Planner(graph, std::move(costs), start, goal, std::move(heuristic)),
      node_(static_cast<size_t>(graph.numNodes())),
      open_(graph.numNodes()) {}

PlanResult AStarPlanner::plan() {
  const auto t0 = std::chrono::steady_clock::now();
  (void)costs_.takeChanges();  // A* needs no change log: it always starts over
  PlanResult r;
  if (start_ == goal_) {
    r.status = PlanStatus::StartIsGoal;
    r.path = {start_};
    r.cost = 0.0;
    return r;
  }
  if (++gen_ == 0) {  // stamp wrapped: reset once every 2^32 queries
    for (NodeState& s : node_) s.seen = 0;
    gen_ = 1;
  }
  open_.clear();
  SearchStats& st = r.stats;
  const double* arc_cost = costs_.successorCosts();
  const std::uint8_t* blocked = costs_.blockedFlags();
  NodeState& s0 = node_[static_cast<size_t>(start_)];
  s0 = NodeState{0.0, kNoNode, gen_};
  st.nodes_touched = 1;
  open_.push(start_, Key{h(start_, goal_), 0.0});
  ++st.heap_pushes;
  st.max_heap_size = 1;
  bool found = false;
  while (!open_.empty()) {
    const NodeId u = open_.top().id;
    const double gu = open_.top().key.g;
    open_.pop();
    ++st.heap_pops;
    ++st.expansions;
    if (u == goal_) {
      found = true;
      break;
    }
    if (blocked[u]) continue;
    const std::span<const Arc> arcs = graph_.successors(u);
    const double* c = arc_cost + graph_.successorOffset(u);
    for (size_t k = 0; k < arcs.size(); ++k) {
      const NodeId v = arcs[k].node;
      if (blocked[v] || c[k] == kInfinity) continue;
      const double gv = gu + c[k];
      NodeState& sv = node_[static_cast<size_t>(v)];
      const bool fresh = sv.seen != gen_;
      if (fresh || gv < sv.g) {
        if (fresh) ++st.nodes_touched;
        sv = NodeState{gv, u, gen_};
        const Key key{gv + h(v, goal_), gv};
        if (open_.pushOrUpdate(v, key)) ++st.heap_pushes;
        else ++st.heap_updates;
        st.max_heap_size = std::max<std::int64_t>(st.max_heap_size, open_.size());
      }
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  st.search_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (!found) {
    r.status = PlanStatus::NoPath;
    r.cost = kInfinity;
    return r;
  }
  for (NodeId u = goal_; u != kNoNode; u = node_[static_cast<size_t>(u)].parent) r.path.push_back(u);
  std::reverse(r.path.begin(), r.path.end());
  r.status = PlanStatus::Found;
  r.cost = node_[static_cast<size_t>(goal_)].g;
  st.readoff_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return r;
}

size_t AStarPlanner::memoryBytes() const {
  return node_.capacity() * sizeof(NodeState) + open_.memoryBytes();
}

std::vector<double> dijkstra(const DirectedGraph& graph, const std::vector<double>& costs,
                             NodeId source) {
  std::vector<double> dist(static_cast<size_t>(graph.numNodes()), kInfinity);
  IndexedHeap<double> open(graph.numNodes());
  dist[static_cast<size_t>(source)] = 0.0;
  open.push(source, 0.0);
  while (!open.empty()) {
    const NodeId u = open.top().id;
    const double du = open.top().key;
    open.pop();
    for (const Arc& a : graph.successors(u)) {
      const double dv = du + costs[static_cast<size_t>(a.edge)];
      if (dv < dist[static_cast<size_t>(a.node)]) {
        dist[static_cast<size_t>(a.node)] = dv;
        open.pushOrUpdate(a.node, dv);
      }
    }
  }
  return dist;
}

}  // namespace armplan
