#pragma once
// The record of a configuration attached to a MotionPlanner's roadmap (its start or goal away
// from the roadmap's nodes): what the attachments unit writes into the roadmap's arrays.

#include <Eigen/Core>
#include <vector>

#include "armplan/planning/motion_planner.hpp"

namespace armplan {

/// An attached configuration: its node and edges as last written into the roadmap.
struct MotionPlanner::Attachment {
  Eigen::VectorXd q;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  double potential = 0.0;
  std::uint8_t node_free = 1;
  Aabb box;
  std::vector<NodeId> neighbours;  ///< base roadmap nodes
  struct Directed {
    double length = 0.0, duration = 0.0, energy = 0.0, hazard = 1.0, cost = 0.0;
    std::vector<double> joint_energy;
    EdgeStatus status = EdgeStatus::Ok;
    std::uint8_t free = 0;
    Aabb swept;
  };
  std::vector<Directed> out, in;  ///< to and from neighbours[k]
  std::vector<AabbF> link_swept;  ///< per neighbour k, link j at k·dof + j
  NodeId node = kNoNode;          ///< its id in the roadmap now
  EdgeId first_edge = -1;         ///< id of out[0]; in[k] is first_edge + 2k + 1
};

}  // namespace armplan
