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
  const double* arc_cost = costs_.successorCosts();  // +∞ into and out of blocked nodes
  NodeState& s0 = node_[static_cast<size_t>(start_)];
  s0 = NodeState{0.0, h(start_, goal_), kNoNode, gen_};
  open_.push(start_, s0.h);
  // Counters live in registers during the loop and are stored once at the end.
  std::int64_t expansions = 0, pushes = 1, updates = 0, touched = 1;
  std::int64_t max_open = 1;
  bool found = false;
  while (!open_.empty()) {
    const NodeId u = open_.top().id;
    const double gu = node_[static_cast<size_t>(u)].g;
    open_.pop();
    ++expansions;
    if (u == goal_) {
      found = true;
      break;
    }
    if (prefetch_ && !open_.empty()) {
      // The next expansion is most likely the new top: fetch its neighbours' state now, while
      // u is processed (its arcs were prefetched when it was first reached).
      prefetchNodes(node_.data(), graph_.successorNodes(open_.top().id));
      if (open_.size() > 1) costs_.prefetchSuccessors(open_.runnerUp().id);
    }
    const std::span<const NodeId> succ = graph_.successorNodes(u);
    const double* c = arc_cost + graph_.successorOffset(u);
    for (size_t k = 0; k < succ.size(); ++k) {
      const NodeId v = succ[k];
      if (c[k] == kInfinity) continue;  // includes every arc into or out of a blocked node
      const double gv = gu + c[k];
      NodeState& sv = node_[static_cast<size_t>(v)];
      if (sv.seen != gen_) {  // first reached in this query: not queued, never expanded
        ++touched;
        // Its arcs are needed when it is expanded, typically thousands of pops later; start
        // fetching them now so that expansion does not stall on memory.
        if (prefetch_) costs_.prefetchSuccessors(v);
        sv = NodeState{gv, h(v, goal_), u, gen_};
        open_.push(v, gv + sv.h);
        ++pushes;
        max_open = std::max<std::int64_t>(max_open, open_.size());
      } else if (gv < sv.g) {  // queued (decrease key), or closed and re-opened (inconsistent h)
        sv.g = gv;
        sv.parent = u;
        if (open_.pushOrUpdate(v, gv + sv.h)) {
          ++pushes;
          max_open = std::max<std::int64_t>(max_open, open_.size());
        } else {
          ++updates;
        }
      }
    }
  }
  SearchStats& st = r.stats;
  st.expansions = expansions;
  st.heap_pops = expansions;
  st.heap_pushes = pushes;
  st.heap_updates = updates;
  st.nodes_touched = touched;
  st.max_heap_size = max_open;
  const auto t1 = std::chrono::steady_clock::now();
  st.search_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (!found) {
    r.status = PlanStatus::NoPath;
    r.cost = kInfinity;
    return r;
  }
  for (NodeId u = goal_; u != kNoNode; u = node_[static_cast<size_t>(u)].parent)
    r.path.push_back(u);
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
