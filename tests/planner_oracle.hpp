#pragma once
// The oracle of a MotionPlanner's state: every node and edge re-checked from scratch, hazards
// and costs recomputed from the roadmap data, the planner's costs equal to the roadmap's, and
// Dijkstra from scratch for the plan.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/search/detail/astar.hpp"
#include "roadmap_oracle.hpp"

namespace armplan::test {

/// Every check a fresh roadmap in the planner's world would make, and the costs from scratch.
inline void expectLikeFresh(const MotionPlanner& s, const std::string& what) {
  const Roadmap& rm = s.roadmap();
  expectFullRecheck(rm, s.roadmapChecker(), s.options().roadmap.resolution, what);
  Roadmap copy = rm;
  std::vector<EdgeId> all(static_cast<size_t>(rm.numEdges()));
  std::iota(all.begin(), all.end(), 0);
  updateHazards(copy, s.model(), s.roadmapChecker().options().padding, s.world().hazards, all,
                s.options().roadmap.resolution);
  computeCosts(copy, s.options().costs, s.kappa());
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    ASSERT_EQ(copy.hazard[i], rm.hazard[i]) << what << ": hazard of edge " << e;
    ASSERT_EQ(copy.cost[i], rm.cost[i]) << what << ": cost of edge " << e;
    ASSERT_EQ(s.planner().edgeCost(e), rm.cost[i]) << what << ": planner cost of edge " << e;
    if (s.simulator() && rm.collision_free[i] && rm.energy_status[i] == EdgeStatus::Ok) {
      ASSERT_TRUE(std::isfinite(rm.energy[i])) << what << ": free edge " << e << " has no energy";
    }
  }
}

/// Dijkstra from scratch from the planner's start, to its goal.
inline double dijkstraCost(const MotionPlanner& s) {
  return dijkstra(s.roadmap().graph, s.roadmap().cost, s.start())[static_cast<size_t>(s.goal())];
}

}  // namespace armplan::test
