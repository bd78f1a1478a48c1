#pragma once
// The oracle of incremental roadmap updates: every node and edge re-checked from scratch by the
// roadmap's padded checker, endpoints included.
#include <gtest/gtest.h>

#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/roadmap/roadmap.hpp"

namespace armplan::test {

inline void expectFullRecheck(const Roadmap& rm, const CollisionChecker& padded, double resolution,
                              const std::string& what) {
  CollisionWorkspace ws(padded);
  for (NodeId u = 0; u < rm.numNodes(); ++u)
    ASSERT_EQ(rm.node_free[static_cast<size_t>(u)], padded.isValid(ws, rm.configs.col(u)) ? 1 : 0)
        << what << ": node " << u;
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const MotionCheck m = padded.checkMotion(ws, rm.configs.col(rm.graph.source(e)),
                                             rm.configs.col(rm.graph.target(e)), resolution, true);
    ASSERT_EQ(rm.collision_free[static_cast<size_t>(e)], m.valid ? 1 : 0) << what << ": edge " << e;
  }
}

}  // namespace armplan::test
