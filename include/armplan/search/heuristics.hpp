#pragma once
/// \file
/// Heuristics h(a, b): a lower bound on the cost of going from node a to node b.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "armplan/search/graph.hpp"

namespace armplan {

/// Lower bound on the cost from `from` to `to`. Must be consistent:
/// h(a, c) <= cost(a, b) + h(b, c) for every edge a→b, and h(a, a) = 0. An empty function means 0.
using Heuristic = std::function<double(NodeId from, NodeId to)>;

/// h = 0 (Dijkstra / uninformed D* Lite).
[[nodiscard]] Heuristic zeroHeuristic();

/// h = weight · ‖x_to − x_from‖₂ over node coordinates (columns of `points`, e.g. joint values).
/// Consistent when every edge costs at least weight times its straight-line length.
[[nodiscard]] Heuristic euclideanHeuristic(Eigen::MatrixXd points, double weight = 1.0);

/// The energy bound of DESIGN.md: h = w_E · κ · max(0, PE(to) − PE(from)) + w_L · ‖q_to − q_from‖,
/// with `potential` the arm's potential energy per node [J] and `configs` the joint values.
[[nodiscard]] Heuristic energyBoundHeuristic(std::vector<double> potential, Eigen::MatrixXd configs,
                                             double w_energy, double w_length, double kappa = 1.0);

}  // namespace armplan
