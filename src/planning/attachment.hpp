#pragma once
// The record of a configuration attached to a MotionPlanner's roadmap (its start or goal away
// from the roadmap's nodes): what the attachments unit writes into the roadmap's arrays.

#include <vector>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap.hpp"

namespace armplan {

/// An attached configuration: its node and edges as last written into the roadmap, kept as a
/// roadmap of its own (node 0; edges 2k to and 2k + 1 from neighbours[k]) with every array of
/// the layout, so nothing is lost when the roadmap's arrays are rebuilt.
struct MotionPlanner::Attachment {
  Roadmap part;
  std::vector<NodeId> neighbours;  ///< base roadmap nodes
  NodeId node = kNoNode;           ///< its id in the roadmap now
  EdgeId first_edge = -1;          ///< its first edge's id in the roadmap now

  [[nodiscard]] int edges() const { return 2 * static_cast<int>(neighbours.size()); }
};

}  // namespace armplan
