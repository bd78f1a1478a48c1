// A* and Dijkstra on directed graphs.
#include "armplan/search/detail/astar.hpp"

#include <algorithm>
#include <chrono>

namespace armplan {

AStarPlanner::AStarPlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start,
                           NodeId goal, Heuristic heuristic)
    : Planner(graph, std::move(costs), start, goal, std::move(heuristic)),
      node_(static_cast<size_t>(graph.numNodes())),
      open_(graph.numNodes()) {}

PlanStatus AStarPlanner::plan(const SearchBudget& budget, std::vector<NodeId>& path) {
  const auto t0 = std::chrono::steady_clock::now();
  path.clear();
  // A* needs no change log; a suspended search resumes only if nothing it read changed.
  const bool resume = suspended_ && !costs_.hasChanges() && start_ == suspended_start_;
  const bool reached = resume && goal_reached_;  // only the read-off was left
  costs_.consumeChanges([](const EdgeCosts::Logged&) {});
  suspended_ = false;
  last_stats_ = SearchStats{};
  last_cost_ = kInfinity;
  if (start_ == goal_) {
    path.push_back(start_);
    last_cost_ = 0.0;
    return PlanStatus::StartIsGoal;
  }
  // Counters live in registers during the loop and are stored once at the end.
  std::int64_t expansions = 0, pushes = 0, updates = 0, touched = 0;
  std::int64_t max_open = open_.size();
  if (!resume) {
    if (++gen_ == 0) {  // stamp wrapped: reset once every 2^32 queries
      for (NodeState& s : node_) s.seen = 0;
      gen_ = 1;
    }
    open_.clear();
    NodeState& s0 = node_[static_cast<size_t>(start_)];
    s0 = NodeState{0.0, h(start_, goal_), kNoNode, gen_};
    open_.push(start_, s0.h);
    pushes = touched = max_open = 1;
  }
  const double* arc_cost = costs_.successorCosts();  // +∞ into and out of blocked nodes
  const BudgetClock clock(budget);
  bool found = reached, exhausted = false;
  goal_reached_ = false;
  while (!found && !open_.empty()) {
    if (clock.exhausted(expansions)) [[unlikely]] {
      exhausted = true;
      break;
    }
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
  SearchStats& st = last_stats_;
  st.expansions = expansions;
  st.heap_pops = expansions;
  st.heap_pushes = pushes;
  st.heap_updates = updates;
  st.nodes_touched = touched;
  st.max_heap_size = max_open;
  const auto t1 = std::chrono::steady_clock::now();
  st.search_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (found && clock.pastDeadline(expansions)) {  // read off in the next call
    exhausted = true;
    goal_reached_ = true;
  }
  if (exhausted) {
    suspended_ = true;
    suspended_start_ = start_;
    return PlanStatus::BudgetExhausted;
  }
  if (!found) return PlanStatus::NoPath;
  for (NodeId u = goal_; u != kNoNode; u = node_[static_cast<size_t>(u)].parent) path.push_back(u);
  std::reverse(path.begin(), path.end());
  last_cost_ = node_[static_cast<size_t>(goal_)].g;
  st.readoff_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return PlanStatus::Found;
}

void AStarPlanner::reserveForReplanning(size_t changes) {
  Planner::reserveForReplanning(changes);
  open_.reserve(graph_.numNodes());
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
