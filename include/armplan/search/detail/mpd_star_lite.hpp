#pragma once
/// \file
/// Internal (detail/): not a stable API; plan through armplan/search/planner.hpp (makePlanner,
/// Planner).
/// MPD* Lite, the thesis's D* Lite variant: every node keeps its best successor (the one that
/// gives its rhs), kept right on cost increases, decreases and blocks, so the path is read off
/// pointer by pointer in O(path length) instead of scanning successors at every step.

#include <utility>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/dstar_lite.hpp"

namespace armplan {

/// MPD* Lite. Same search, statistics and thread-safety rules as DStarLitePlanner.
class ARMPLAN_API MPDStarLitePlanner final : public DStarLiteSearch {
 public:
  MPDStarLitePlanner(const DirectedGraph& graph, std::vector<double> costs, NodeId start,
                     NodeId goal, Heuristic heuristic = {})
      : DStarLiteSearch(graph, std::move(costs), start, goal, std::move(heuristic), true) {}
};

}  // namespace armplan
