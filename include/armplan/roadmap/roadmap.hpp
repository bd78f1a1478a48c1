#pragma once
/// \file
/// A probabilistic roadmap: node configurations, directed CSR graph and per-edge data (length,
/// duration, energy per joint, collision status, swept box, cost).
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.
/// computeCosts writes the roadmap.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/config.hpp"
#include "armplan/search/graph.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// Edge cost c = (w_E·E + w_L·‖Δq‖ + w_T·T)·(hazard multiplier); blocked edges cost +∞.
struct ARMPLAN_API CostWeights {
  double energy = 1.0;  ///< w_E [1/J]
  double length = 0.0;  ///< w_L [1/rad]
  double time = 0.0;    ///< w_T [1/s]
};

/// What one entry of a roadmap array belongs to.
enum class RoadmapItem {
  Node,        ///< one per node
  Edge,        ///< one per directed edge
  Connection,  ///< one per connection (edges 2c and 2c + 1)
};

/// Roadmap data. Every undirected connection is two directed edges, 2c and 2c + 1 (each the
/// other's reverse), each with its own energy and cost.
///
/// The arrays and their layout are listed once, in forEachRoadmapArray: resize sizes and fills
/// them, checkLayout checks them, and the roadmap file stores them, all from that list.
struct ARMPLAN_API Roadmap {
  int dof = 0;
  Eigen::MatrixXd configs;        ///< dof × nodes [rad|m]
  Eigen::Matrix3Xd tips;          ///< tool-frame origin per node, world [m]
  std::vector<double> potential;  ///< potential energy of the arm per node [J]
  /// Node validity in the current world, by the roadmap's checker (motion padding included);
  /// an edge is collision-free only if both its nodes are.
  std::vector<std::uint8_t> node_free;
  std::vector<Aabb> node_box;  ///< links' box at each node, roadmap padding included (world)
  DirectedGraph graph;
  std::vector<EdgeId> reverse;   ///< the opposite directed edge of each edge: e ^ 1
  std::vector<double> length;    ///< ‖q_to − q_from‖₂ [rad|m]
  std::vector<double> duration;  ///< duration T of the quintic reference [s] (w_T weighs it)
  /// Time after T until the joints lock in an RK4-simulated edge (0 for nominal energies) [s].
  std::vector<double> settle;
  std::vector<double> energy;        ///< total electrical energy [J] (+∞ on failure, NaN if
                                     ///< energies were not computed)
  std::vector<double> joint_energy;  ///< edge e, joint j at e·dof + j [J]
  std::vector<EdgeStatus> energy_status;
  /// 1 where the energy is an RK4 simulation's, 0 where it is the nominal energy
  /// (EnergyEvaluation::Fast / Lazy).
  std::vector<std::uint8_t> energy_simulated;
  /// Motion check in the current world: both nodes and every check point between them valid
  /// by the roadmap's checker.
  std::vector<std::uint8_t> collision_free;
  std::vector<double> hazard;  ///< cost multiplier from hazard zones (+∞: forbidden)
  std::vector<Aabb> swept;     ///< links' box over the motion (for world changes)
  /// Each link's own swept box: connection c (edges 2c and 2c + 1), link j at c·dof + j.
  std::vector<AabbF> link_swept;
  std::vector<double> cost;  ///< planner cost (+∞: blocked)
  bool has_energy = false;

  /// Sizes every array for `nodes` nodes and `edges` directed edges (even), keeping the
  /// entries there are; new entries get the layout's fill values (forEachRoadmapArray), and
  /// `reverse` is e ^ 1 throughout. The graph is not changed.
  void resize(int nodes, int edges);
  /// Throws armplan::Error("<where>: the roadmap's <array> ...") if an array's size does not
  /// fit the dof, the graph's node and edge counts and its item, or if edges 2c and 2c + 1 are
  /// not each other's reverse.
  void checkLayout(const std::string& where) const;

  [[nodiscard]] int numNodes() const { return static_cast<int>(configs.cols()); }
  [[nodiscard]] int numEdges() const { return graph.numEdges(); }
  /// Joint-space length of a node path [rad|m].
  [[nodiscard]] double pathLength(const std::vector<NodeId>& path) const;
  /// True if some link's swept box of edge e overlaps `box` (the whole-arm box when no link
  /// boxes are stored).
  [[nodiscard]] bool linksMayTouch(EdgeId e, const Aabb& box) const;
  /// Directed edge from u to v, or -1.
  [[nodiscard]] EdgeId findEdge(NodeId u, NodeId v) const;
  /// Heap memory held by every array and the graph [bytes] (capacities: what is allocated).
  [[nodiscard]] size_t memoryBytes() const;
};

/// Calls f(array, item, width, fill, name) for every per-node and per-edge array of `rm` (a
/// Roadmap or a const Roadmap), in the order the roadmap file stores them: `array` is a
/// std::vector or an Eigen matrix (configs and tips: one column per node), `width` the entries
/// per item, `fill` what new entries get. `reverse` is derived (e ^ 1) and not listed. Unknown
/// data (boxes) fills conservatively: a box that holds everything.
template <class R, class F>
void forEachRoadmapArray(R& rm, F&& f) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  const int n = rm.dof;
  f(rm.configs, RoadmapItem::Node, n, nan, "configs");
  f(rm.tips, RoadmapItem::Node, 3, nan, "tips");
  f(rm.potential, RoadmapItem::Node, 1, nan, "potential");
  f(rm.node_free, RoadmapItem::Node, 1, std::uint8_t{1}, "node_free");
  f(rm.node_box, RoadmapItem::Node, 1, Aabb::everything(), "node_box");
  f(rm.length, RoadmapItem::Edge, 1, nan, "length");
  f(rm.duration, RoadmapItem::Edge, 1, nan, "duration");
  f(rm.settle, RoadmapItem::Edge, 1, 0.0, "settle");
  f(rm.energy, RoadmapItem::Edge, 1, nan, "energy");
  f(rm.joint_energy, RoadmapItem::Edge, n, nan, "joint_energy");
  f(rm.energy_status, RoadmapItem::Edge, 1, EdgeStatus::Ok, "energy_status");
  f(rm.energy_simulated, RoadmapItem::Edge, 1, std::uint8_t{1}, "energy_simulated");
  f(rm.collision_free, RoadmapItem::Edge, 1, std::uint8_t{0}, "collision_free");
  f(rm.hazard, RoadmapItem::Edge, 1, 1.0, "hazard");
  f(rm.swept, RoadmapItem::Edge, 1, Aabb::everything(), "swept");
  f(rm.link_swept, RoadmapItem::Connection, n, AabbF(Aabb::everything()), "link_swept");
  f(rm.cost, RoadmapItem::Edge, 1, inf, "cost");
}

/// Copies every listed array's entries of `nodes` nodes from `from_node` on and of `edges`
/// directed edges from `from_edge` on (with their connections; edge ids and counts even) of
/// `from` into `to` at `to_node` and `to_edge`. The graphs are not touched; both roadmaps have
/// the same dof and are large enough.
ARMPLAN_API void copyRoadmapItems(const Roadmap& from, Roadmap& to, NodeId from_node,
                                  NodeId to_node, int nodes, EdgeId from_edge, EdgeId to_edge,
                                  int edges);

/// Recomputes roadmap.cost from the stored edge data: the energy term uses
/// max(E, κ·max(0, PE(v) − PE(u))) so the energy-bound heuristic (search/heuristics.hpp) is
/// consistent on every edge; a failed energy, a collision or a forbidden zone gives +∞.
/// The weights are effectiveWeights(weights, roadmap.has_energy): without energies w_E is
/// ignored, and a roadmap priced by nothing else is priced by length.
ARMPLAN_API void computeCosts(Roadmap& roadmap, const CostWeights& weights, double kappa);

/// The weights costs are computed with when the roadmap has energies (`energies`) or not:
/// without them w_E is dropped, and if neither length nor time is weighted the length is
/// (w_L = 1 /rad), so costs never all vanish.
[[nodiscard]] ARMPLAN_API CostWeights effectiveWeights(CostWeights weights, bool energies);

/// Cost of one edge by the rule of computeCosts.
[[nodiscard]] ARMPLAN_API double edgeCost(const Roadmap& roadmap, EdgeId e,
                                          const CostWeights& weights, double kappa);

}  // namespace armplan
