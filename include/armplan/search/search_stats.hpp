#pragma once
/// \file
/// Planner results and search statistics.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include <chrono>
#include <cstdint>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/graph.hpp"

namespace armplan {

/// Work done by one plan() call.
struct ARMPLAN_API SearchStats {
  std::int64_t expansions = 0;  ///< nodes popped and processed
  std::int64_t heap_pushes = 0;
  std::int64_t heap_pops = 0;        ///< pops and removals
  std::int64_t heap_updates = 0;     ///< key changes of queued nodes
  std::int64_t max_heap_size = 0;    ///< the thesis's "open list" size
  std::int64_t nodes_touched = 0;    ///< distinct nodes whose g/rhs was written
  std::int64_t changes_applied = 0;  ///< logged edge-cost changes applied to the search state
  double search_seconds = 0.0;       ///< wall time of the search [s]
  double readoff_seconds = 0.0;      ///< wall time of the path read-off [s]
};

/// Limits of one plan call. The default is unbounded. Work is counted in units: one node
/// expansion, or one logged edge-cost change applied to the search state (D* Lite, MPD* Lite).
/// A call that ran out resumes where it stopped, changes not yet applied included.
struct ARMPLAN_API SearchBudget {
  std::int64_t max_expansions = 0;  ///< units of work allowed (0: no limit)
  /// Wall-clock deadline, checked every 4 units and before the path read-off (a call that has
  /// done work already returns BudgetExhausted rather than read a path off past it).
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  [[nodiscard]] bool unlimited() const {
    return max_expansions <= 0 && deadline == std::chrono::steady_clock::time_point::max();
  }
};

enum class PlanStatus {
  Found,        ///< a path from start to goal
  NoPath,       ///< goal unreachable from start with the current costs
  StartIsGoal,  ///< start == goal: path is that one node, cost 0
  /// The search budget ran out first; the next plan call resumes the search (see SearchBudget).
  BudgetExhausted,
};

/// Outcome of a plan() call. "No path" is a status, not an exception.
struct [[nodiscard]] ARMPLAN_API PlanResult {
  PlanStatus status = PlanStatus::NoPath;
  std::vector<NodeId> path;  ///< start ... goal (empty for NoPath)
  double cost = 0.0;         ///< sum of edge costs along path (+∞ for NoPath)
  SearchStats stats;
  [[nodiscard]] bool found() const {
    return status == PlanStatus::Found || status == PlanStatus::StartIsGoal;
  }
};

[[nodiscard]] ARMPLAN_API const char* toString(PlanStatus s);

}  // namespace armplan
