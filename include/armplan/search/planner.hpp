#pragma once
/// \file
/// The change-and-replan interface shared by A*, D* Lite and MPD* Lite.

#include <bit>
#include <chrono>
#include <climits>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/edge_costs.hpp"
#include "armplan/search/graph.hpp"
#include "armplan/search/heuristics.hpp"
#include "armplan/search/search_stats.hpp"

namespace armplan {

enum class PlannerKind { AStar, DStarLite, MPDStarLite };

/// A heap key's bits as an unsigned integer, for ordering. Search keys are sums that start from
/// a cost >= +0 (edge costs store -0 as +0, heuristics are >= +0), so they are never -0 or NaN,
/// and non-negative doubles (+inf included) order exactly like their bit patterns: one integer
/// compare decides both "different?" and "less?", where doubles need two (NaN checks).
[[nodiscard]] inline std::uint64_t keyBits(double key) {
  return std::bit_cast<std::uint64_t>(key);
}

/// A single-goal planner over a fixed graph whose edge costs change. Usage: construct, plan(),
/// then any number of {setStart, setEdgeCosts, blockNode, unblockNode} followed by plan().
/// The planner keeps its own copy of the costs; the graph must outlive it.
///
/// Thread safety: a planner is not thread-safe (every call, const ones included during a
/// plan, must come from one thread at a time); different planners may run concurrently on one
/// shared graph.
class ARMPLAN_API Planner {
 public:
  Planner(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
          Heuristic heuristic);
  virtual ~Planner() = default;
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  [[nodiscard]] virtual PlannerKind kind() const = 0;
  [[nodiscard]] std::string name() const;
  /// Computes (or incrementally repairs) the best path from the current start to the goal.
  [[nodiscard]] PlanResult plan();
  /// The same within `budget`, writing the path into `path` (cleared first; start ... goal, or
  /// empty). On BudgetExhausted the search state is kept and the next call resumes it, with
  /// any changes made in between applied (D* Lite and MPD* Lite always; A* when neither costs
  /// nor start changed, else it starts over). After reserveForReplanning(), and with `path`'s
  /// capacity at least the path's node count, it allocates nothing.
  /// Throws only armplan::Error for an internal inconsistency (a bug in armplan).
  [[nodiscard]] virtual PlanStatus plan(const SearchBudget& budget, std::vector<NodeId>& path) = 0;
  /// Statistics and path cost of the last plan call (cost +∞ unless Found / StartIsGoal; the
  /// stats of a resumed search count the resuming call only).
  [[nodiscard]] const SearchStats& lastStats() const { return last_stats_; }
  [[nodiscard]] double lastCost() const { return last_cost_; }
  /// Reserves the memory later searches and up to `changes` logged edge changes between two
  /// plan calls need, so that steady-state replanning allocates nothing.
  virtual void reserveForReplanning(size_t changes);
  /// Moves the start (the node the robot is at).
  void setStart(NodeId start);
  /// Changes base edge costs (up, down, to or from +∞). Transactional: throws armplan::Error,
  /// changing nothing, for a NaN or negative cost or an unknown edge.
  void setEdgeCosts(std::span<const EdgeCostChange> changes) { costs_.set(changes); }
  /// True if setEdgeCosts(changes) would accept every entry (never throws or allocates).
  [[nodiscard]] bool acceptsEdgeCosts(std::span<const EdgeCostChange> changes) const noexcept {
    return costs_.acceptable(changes);
  }
  /// Makes every edge into and out of u cost +∞ until unblocked.
  void blockNode(NodeId u) { costs_.block(u); }
  void unblockNode(NodeId u) { costs_.unblock(u); }

  [[nodiscard]] NodeId start() const { return start_; }
  [[nodiscard]] NodeId goal() const { return goal_; }
  [[nodiscard]] const DirectedGraph& graph() const { return graph_; }
  [[nodiscard]] double edgeCost(EdgeId e) const { return costs_.cost(e); }
  /// Heap memory of the planner's per-node search state (not the graph or edge costs) [bytes].
  [[nodiscard]] virtual size_t memoryBytes() const = 0;

 protected:
  [[nodiscard]] double h(NodeId from, NodeId to) const { return heuristic_(from, to); }
  /// Prefetches what a search is about to read for each of `nodes`: its slot in `state` and
  /// what the heuristic reads about it.
  template <typename State>
  ARMPLAN_ALWAYS_INLINE void prefetchNodes(const State* state,
                                           std::span<const NodeId> nodes) const {
    for (const NodeId u : nodes) ARMPLAN_PREFETCH(state + u, 1, 3);
    heuristic_.prefetch(nodes);
  }

  /// Graphs with fewer nodes are searched without software prefetches (see prefetch_).
  static constexpr int kPrefetchMinNodes = 1024;

  const DirectedGraph& graph_;
  /// Whether searches prefetch (see prefetchNodes): not on graphs small enough that the search
  /// data stays in the core's caches, where the prefetches are pure instruction overhead.
  bool prefetch_;
  EdgeCosts costs_;
  NodeId start_, goal_;
  Heuristic heuristic_;
  SearchStats last_stats_;
  double last_cost_ = kInfinity;
};

/// Counts expansions against a SearchBudget inside a search loop.
class ARMPLAN_API BudgetClock {
 public:
  explicit BudgetClock(const SearchBudget& b)
      : limit_(b.max_expansions > 0 ? b.max_expansions : INT64_MAX),
        deadline_(b.deadline),
        timed_(b.deadline != std::chrono::steady_clock::time_point::max()) {}
  /// True when `done` expansions exhaust the budget.
  [[nodiscard]] bool exhausted(std::int64_t done) const {
    if (done >= limit_) return true;
    return timed_ && (done & 3) == 0 && done > 0 && std::chrono::steady_clock::now() >= deadline_;
  }
  /// True when `done` > 0 units have been spent and the deadline has passed (checked before a
  /// read-off; a call that did no work yet always reads off, so every call makes progress).
  [[nodiscard]] bool pastDeadline(std::int64_t done) const {
    return timed_ && done > 0 && std::chrono::steady_clock::now() >= deadline_;
  }

 private:
  std::int64_t limit_;
  std::chrono::steady_clock::time_point deadline_;
  bool timed_;
};

/// Creates a planner of the given kind.
[[nodiscard]] ARMPLAN_API std::unique_ptr<Planner> makePlanner(PlannerKind kind,
                                                               const DirectedGraph& graph,
                                                               std::vector<double> costs,
                                                               NodeId start, NodeId goal,
                                                               Heuristic heuristic = {});

}  // namespace armplan
