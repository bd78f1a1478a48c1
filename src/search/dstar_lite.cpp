// D* Lite and MPD* Lite: the backward incremental search and its repairs.
#include "armplan/search/detail/dstar_lite.hpp"

#include <algorithm>
#include <chrono>

#include "armplan/error.hpp"

namespace armplan {

DStarLiteSearch::DStarLiteSearch(const DirectedGraph& graph, std::vector<double> costs,
                                 NodeId start, NodeId goal, Heuristic heuristic,
                                 bool store_best_successor)
    : Planner(graph, std::move(costs), start, goal, std::move(heuristic)),
      store_best_(store_best_successor),
      state_(static_cast<size_t>(graph.numNodes()),
             NodeState{kInfinity, kInfinity, 0, 0, kNoNode, 0}),
      open_(graph.numNodes(), KeyLess{state_.data()}) {
  static_assert(sizeof(decltype(open_)::Entry) == 16, "D* Lite heap entries should be 16 bytes");
}

[[gnu::always_inline]] inline DStarLiteSearch::Key DStarLiteSearch::calculateKey(NodeId u) const {
  const Cost gu = gOf(u);
  const Cost ru = rhsOf(u);
  const Cost m = ru < gu ? ru : gu;
  if (m.cost == kInfinity) return Key{kInfinity, 0};
  return Key{m.cost + h(start_, u) + km_, m.hops};
}

[[gnu::always_inline]] inline void DStarLiteSearch::touch(NodeId u) {
  std::uint32_t& stamp = state_[static_cast<size_t>(u)].stamp;
  if (stamp != stamp_) {
    stamp = stamp_;
    ++stats_.nodes_touched;
  }
}

[[gnu::always_inline]] inline void DStarLiteSearch::updateVertex(NodeId u) {
  const bool consistent = gOf(u) == rhsOf(u);
  const bool queued = open_.contains(u);
  if (!consistent) {
    if (queued) {
      open_.update(u, calculateKey(u));
      ++stats_.heap_updates;
    } else {
      open_.push(u, calculateKey(u));
      // Its predecessors are scanned when it is expanded, usually many pops later: start
      // fetching them now (see EdgeCosts::prefetchSuccessors).
      if (prefetch_) costs_.prefetchPredecessors(u);
      ++stats_.heap_pushes;
      stats_.max_heap_size = std::max<std::int64_t>(stats_.max_heap_size, open_.size());
    }
  } else if (queued) {
    open_.remove(u);
    ++stats_.heap_pops;
  }
}

void DStarLiteSearch::recomputeRhs(NodeId u) {
  if (u == goal_) return;
  touch(u);
  Cost best = kInf;
  NodeId arg = kNoNode;
  const std::span<const NodeId> succ = graph_.successorNodes(u);
  const double* c = costs_.successorCosts() + graph_.successorOffset(u);
  for (size_t k = 0; k < succ.size(); ++k) {
    const Cost cand = extend(c[k], gOf(succ[k]));  // +∞ through a blocked node
    if (cand < best) {
      best = cand;
      arg = succ[k];
    }
  }
  setRhs(u, best);
  if (store_best_) state_[static_cast<size_t>(u)].best = arg;
}

// Flattened: the heap operations and the heuristic are inlined into this one loop (about 6 %
// fewer instructions on the thesis-sized graphs, the call overhead of h and update).
[[gnu::flatten]] bool DStarLiteSearch::firstSearch(const BudgetClock& clock) {
  // Runs ComputeShortestPath from the initial state (only the goal queued, k_m = 0, every key
  // exact) up to the moment the start reaches the top of the queue, and does exactly what the
  // general loop would do there, with less bookkeeping:
  // - Costs only ever decrease from the initial +infinity, so every popped node is
  //   over-consistent (rhs < g) and only the settle branch can run.
  // - The general termination test cannot fire before the start is popped: a reached start is
  //   inconsistent (rhs < g = +infinity) and an unreached one has key +infinity, above every
  //   queued key (all finite).
  // - A relaxed predecessor's rhs falls below its g, so it is inconsistent and is pushed or
  //   re-keyed; its key is rhs + h + 0.
  // The general loop then takes over at the start (and settles it), so the state afterwards
  // is the one the general loop alone would have produced.
  const NodeId s = start_;
  const std::uint32_t stamp = stamp_;
  NodeState* st = state_.data();
  std::int64_t expansions = 0, pops = 0, pushes = 0, updates = 0, touched = 0;
  std::int64_t max_open = stats_.max_heap_size;
  const std::int64_t before = stats_.expansions;
  bool exhausted = false;
  while (!open_.empty()) {
    const NodeId u = open_.top().id;
    if (u == s) break;
    if (clock.exhausted(before + expansions)) [[unlikely]] {
      exhausted = true;
      break;
    }
    ++expansions;
    NodeState& su = st[static_cast<size_t>(u)];
    su.g = su.rhs;
    su.g_hops = su.rhs_hops;
    const double gu = su.g;
    const std::int32_t hops = su.g_hops + 1;
    open_.pop();
    ++pops;
    if (prefetch_ && !open_.empty()) {  // see computeShortestPath
      prefetchNodes(st, graph_.predecessorNodes(open_.top().id));
      if (open_.size() > 1) costs_.prefetchPredecessors(open_.runnerUp().id);
    }
    const std::span<const NodeId> pred = graph_.predecessorNodes(u);
    const double* pc = costs_.predecessorCosts() + graph_.predecessorOffset(u);
    for (size_t k = 0; k < pred.size(); ++k) {
      if (pc[k] == kInfinity) continue;  // includes every arc into or out of a blocked node
      const NodeId p = pred[k];
      NodeState& sp = st[static_cast<size_t>(p)];
      const double c = pc[k] + gu;
      // Cost{c, hops} < rhs, spelled out: through the Cost structs GCC emits 1.4 % more
      // instructions per plan here.
      if (!(c <= sp.rhs && (c < sp.rhs || hops < sp.rhs_hops))) continue;
      sp.rhs = c;
      sp.rhs_hops = hops;
      sp.best = u;
      const Key key{c + h(s, p), hops};
      const bool first_reached = sp.stamp != stamp;  // then certainly not queued
      if (first_reached) {
        sp.stamp = stamp;
        ++touched;
        if (prefetch_) costs_.prefetchPredecessors(p);  // see updateVertex
      }
      if (!first_reached && open_.contains(p)) {
        open_.update(p, key);
        ++updates;
      } else {  // new, or settled and now with a better rhs (rounding, or an inconsistent h)
        open_.push(p, key);
        ++pushes;
        max_open = std::max<std::int64_t>(max_open, open_.size());
      }
    }
  }
  stats_.expansions += expansions;
  stats_.heap_pops += pops;
  stats_.heap_pushes += pushes;
  stats_.heap_updates += updates;
  stats_.nodes_touched += touched;
  stats_.max_heap_size = max_open;
  return exhausted;
}

bool DStarLiteSearch::computeShortestPath(const BudgetClock& clock) {
  const NodeId s = start_;
  for (;;) {
    if (open_.empty()) break;
    // calculateKey(start) with h(start, start) = 0 (a heuristic requirement).
    const Cost gs = gOf(s), rs = rhsOf(s);
    const Cost ms = rs < gs ? rs : gs;
    const Key k_start = ms.cost == kInfinity ? Key{kInfinity, 0} : Key{ms.cost + km_, ms.hops};
    const Key k_old = open_.top().key;
    const NodeId u = open_.top().id;
    if (!keyLess(k_old, u, k_start, s) && rhsOf(s) == gOf(s)) break;
    if (clock.exhausted(stats_.expansions + stats_.changes_applied)) [[unlikely]]
      return true;
    if (keys_may_be_stale_) {
      const Key k_new = calculateKey(u);
      if (keyLess(k_old, u, k_new, u)) {
        open_.update(u, k_new);
        ++stats_.heap_updates;
        continue;
      }
    }
    ++stats_.expansions;
    touch(u);
    const Cost gu_old = gOf(u);
    const Cost ru = rhsOf(u);
    const std::span<const NodeId> pred = graph_.predecessorNodes(u);
    // Effective costs: +∞ into and out of blocked nodes, so no block checks are needed.
    const double* pc = costs_.predecessorCosts() + graph_.predecessorOffset(u);
    if (ru < gu_old) {  // over-consistent: settle
      const Cost gu = ru;
      setG(u, gu);
      open_.pop();
      ++stats_.heap_pops;
      if (prefetch_ && !open_.empty()) {
        // The next expansion is most likely the new top: fetch its neighbours' state now
        // (see AStarPlanner::plan).
        prefetchNodes(state_.data(), graph_.predecessorNodes(open_.top().id));
        if (open_.size() > 1) costs_.prefetchPredecessors(open_.runnerUp().id);
      }
      // Relax every predecessor p: rhs(p) = min(rhs(p), c(p→u) + g(u)). The goal needs no
      // check: rhs(goal) = (0, 0) is below any candidate (cost >= 0, hops >= 1).
      const std::int32_t hops = gu.hops + 1;
      for (size_t k = 0; k < pred.size(); ++k) {
        if (pc[k] == kInfinity) continue;  // includes every arc into or out of a blocked node
        const NodeId p = pred[k];
        const Cost c{pc[k] + gu.cost, hops};
        // A predecessor whose rhs did not change keeps its queue state (a stale key after a
        // k_m bump is repaired lazily when it reaches the top), so it needs no update.
        if (c < rhsOf(p)) {
          touch(p);
          setRhs(p, c);
          if (store_best_) state_[static_cast<size_t>(p)].best = u;
          updateVertex(p);
        }
      }
    } else {  // under-consistent: raise to +∞ and let predecessors look elsewhere
      const Cost g_old = gu_old;
      setG(u, kInf);
      updateVertex(u);  // re-key at once: queued keys must match g and rhs (see Key)
      for (size_t k = 0; k < pred.size(); ++k) {
        const NodeId p = pred[k];
        if (p == goal_) continue;
        const bool depended = store_best_ ? state_[static_cast<size_t>(p)].best == u
                                          : rhsOf(p) == extend(pc[k], g_old);
        if (depended) {
          recomputeRhs(p);
          updateVertex(p);
        }
      }
    }
  }
  return false;
}

bool DStarLiteSearch::applyChanges(const BudgetClock& clock) {
  // Each change only re-derives rhs(u) from g(v), which no change alters: any order, and any
  // split over several calls, gives the same state.
  const auto stop = [&] { return clock.exhausted(stats_.expansions + stats_.changes_applied); };
  return !costs_.consumeChanges(
      [this](const EdgeCosts::Logged& ch) {
        ++stats_.changes_applied;
        const NodeId u = graph_.source(ch.edge), v = graph_.target(ch.edge);
        if (u == goal_) return;
        const double c_new = costs_.cost(ch.edge);
        if (c_new == ch.old_cost) return;
        if (c_new < ch.old_cost) {
          const Cost c = extend(c_new, gOf(v));
          if (c < rhsOf(u)) {
            touch(u);
            setRhs(u, c);
            if (store_best_) state_[static_cast<size_t>(u)].best = v;
          }
        } else {
          const bool depended = store_best_ ? state_[static_cast<size_t>(u)].best == v
                                            : rhsOf(u) == extend(ch.old_cost, gOf(v));
          if (depended) recomputeRhs(u);
        }
        updateVertex(u);
      },
      stop);
}

PlanStatus DStarLiteSearch::plan(const SearchBudget& budget, std::vector<NodeId>& path) {
  const auto t0 = std::chrono::steady_clock::now();
  path.clear();
  stats_ = SearchStats{};
  last_cost_ = kInfinity;
  if (++stamp_ == 0) {  // stamp wrapped: reset once every 2^32 plans
    for (NodeState& st : state_) st.stamp = 0;
    stamp_ = 1;
  }
  const BudgetClock clock(budget);
  bool exhausted = false;
  if (!initialized_) {
    costs_.consumeChanges([](const EdgeCosts::Logged&) {});  // these are the initial costs
    setRhs(goal_, Cost{0.0, 0});
    touch(goal_);
    open_.push(goal_, calculateKey(goal_));
    ++stats_.heap_pushes;
    stats_.max_heap_size = 1;
    last_ = start_;
    initialized_ = true;
    exhausted = firstSearch(clock);
  } else if (costs_.hasChanges() || last_ != start_) {
    if (last_ != start_) keys_may_be_stale_ = true;
    km_ += h(last_, start_);
    last_ = start_;
    exhausted = applyChanges(clock);
  }
  if (!exhausted) exhausted = computeShortestPath(clock);
  if (!exhausted && g(start_) != kInfinity && start_ != goal_)
    exhausted = clock.pastDeadline(stats_.expansions + stats_.changes_applied);
  const auto t1 = std::chrono::steady_clock::now();
  last_stats_ = stats_;
  SearchStats& st = last_stats_;
  st.max_heap_size = std::max<std::int64_t>(stats_.max_heap_size, open_.size());
  st.search_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (exhausted) return PlanStatus::BudgetExhausted;
  if (start_ == goal_) {
    path.push_back(start_);
    last_cost_ = 0.0;
    return PlanStatus::StartIsGoal;
  }
  if (g(start_) == kInfinity) return PlanStatus::NoPath;
  if (!readOff(path))
    throw Error("D* Lite: path read-off failed at node " + std::to_string(path.back()) +
                " (internal inconsistency)");
  last_cost_ = g(start_);  // equals the sum of edge costs along the path (up to summation order)
  st.readoff_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return PlanStatus::Found;
}

std::vector<NodeId> DStarLiteSearch::extractPath() const {
  std::vector<NodeId> path;
  if (!readOff(path))
    throw Error("D* Lite: path read-off failed at node " + std::to_string(path.back()) +
                " (internal inconsistency)");
  return path;
}

bool DStarLiteSearch::readOff(std::vector<NodeId>& path) const {
  path.clear();
  if (start_ == goal_) {
    path.push_back(start_);
    return true;
  }
  if (g(start_) == kInfinity) return true;
  const size_t limit = static_cast<size_t>(graph_.numNodes());
  // g(start)'s hop count is the number of edges on the path read off below (each step goes to
  // a successor that gives the lexicographic minimum, one hop fewer), so one reservation does.
  const size_t want = std::min(limit, static_cast<size_t>(gOf(start_).hops)) + 1;
  if (path.capacity() < want) path.reserve(want);
  path.push_back(start_);
  NodeId u = start_;
  while (u != goal_) {
    NodeId next = kNoNode;
    if (store_best_) {
      next = state_[static_cast<size_t>(u)].best;
    } else {
      Cost best = kInf;
      const std::span<const NodeId> succ = graph_.successorNodes(u);
      const double* c = costs_.successorCosts() + graph_.successorOffset(u);
      for (size_t k = 0; k < succ.size(); ++k) {
        const Cost cand = extend(c[k], gOf(succ[k]));
        if (cand < best) {
          best = cand;
          next = succ[k];
        }
      }
    }
    if (next == kNoNode || path.size() > limit) return false;
    path.push_back(next);
    u = next;
  }
  return true;
}

void DStarLiteSearch::reserveForReplanning(size_t changes) {
  Planner::reserveForReplanning(changes);
  open_.reserve(graph_.numNodes());
}

size_t DStarLiteSearch::memoryBytes() const {
  return state_.capacity() * sizeof(NodeState) + open_.memoryBytes();
}

}  // namespace armplan
