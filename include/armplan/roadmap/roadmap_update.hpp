#pragma once
/// \file
/// Incremental roadmap updates after a world change: a spatial index of the nodes' link boxes
/// and the edges' swept boxes, re-checks of everything a change can reach (by the same checker
/// and padding as a fresh build, nodes included), hazard multipliers and energies of a subset.
/// After recheckRegion over the region a change touched, every node and edge flag equals what
/// a full re-check of the roadmap in the new world gives.

#include <vector>

#include "armplan/collision/box_tree.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/config.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// Spatial index of a roadmap's node boxes and swept boxes (one per undirected connection).
/// Immutable; valid while the roadmap's nodes and edges are (boxes do not depend on the world).
/// Thread-safe for concurrent queries.
class ARMPLAN_API RoadmapIndex {
 public:
  RoadmapIndex() = default;
  explicit RoadmapIndex(const Roadmap& roadmap);

  /// Appends the nodes whose link box overlaps `box`.
  void nodes(const Aabb& box, std::vector<NodeId>& out) const;
  /// Appends the connections whose swept box overlaps `box`, each as the lower of its two
  /// directed edge ids.
  void connections(const Aabb& box, std::vector<EdgeId>& out) const;
  /// Also reports the nodes from `first_node` and the connections from `first_edge` on that
  /// the roadmap has now (appended after the index was built), by a scan of their boxes.
  void setExtras(const Roadmap& roadmap, NodeId first_node, EdgeId first_edge);

 private:
  BoxTree nodes_, connections_;
  std::vector<EdgeId> connection_edge_;
  std::vector<std::pair<NodeId, Aabb>> extra_nodes_;
  std::vector<std::pair<EdgeId, Aabb>> extra_connections_;
};

/// What `checker` holds in recheckRegion, and so which items can change.
enum class RecheckScope {
  World,  ///< the whole new world: every node and connection in the region is re-checked
  /// Only obstacles just added (or an obstacle's new shape): only valid nodes and free edges
  /// whose boxes meet an added obstacle's box are checked, and they can only become invalid. At
  /// each check point a cheap lower bound on the clearance (links as segments and spheres, the
  /// added obstacles that the item's boxes meet as bounding balls, an occupancy map as one ball
  /// per block of 4 × 4 × 4 cells) certifies that point and as many following ones as the arm's
  /// motion bound allows; only the other points get an exact check.
  Added,
  /// The whole new world after obstacles were removed from the region (or an obstacle's old
  /// shape): only invalid nodes and blocked edges are checked, and they can only become valid.
  Removed,
};

/// A change of obstacles is covered by: Added over the new shapes' boxes with a checker of the
/// new shapes, then Removed over the old shapes' boxes with a checker of the whole new world
/// (either pass is skipped when it has no shapes); or World over both boxes.

/// What a re-check found.
struct ARMPLAN_API RoadmapRecheck {
  std::vector<NodeId> nodes_checked;  ///< ascending
  std::vector<NodeId> nodes_changed;  ///< nodes whose validity flipped, ascending
  std::vector<EdgeId> edges_checked;  ///< directed edges re-evaluated, ascending
  std::vector<EdgeId> edges_changed;  ///< directed edges whose collision_free flipped, ascending
};

/// Re-checks the nodes and connections whose boxes overlap `region` (world [m]): a node is
/// valid iff checker.isValid, a connection is free iff both its nodes are valid and every
/// interior check point at `resolution` is valid. `checker` must carry the roadmap's padding
/// (makeRoadmapChecker). Updates node_free and collision_free of both directions.
ARMPLAN_API RoadmapRecheck recheckRegion(Roadmap& roadmap, const CollisionChecker& checker,
                                         const RoadmapIndex& index, const Aabb& region,
                                         double resolution,
                                         RecheckScope scope = RecheckScope::World, int threads = 0);

/// Hazard multiplier of the given edges (1 outside every zone, the largest multiplier of the
/// zones any link crosses, +∞ for a forbidden zone), from the swept boxes and exact checks.
/// The links are padded by `padding` [m], the roadmap's padding (user + motion padding, as
/// makeRoadmapChecker), so a zone that a motion crosses between two check points is found as an
/// obstacle would be.
ARMPLAN_API void updateHazards(Roadmap& roadmap, const RobotModel& model, double padding,
                               const std::vector<HazardZone>& zones,
                               const std::vector<EdgeId>& edges, double resolution,
                               int threads = 0);

/// Collision-free edges that have no energy yet and whose simulation has not failed.
[[nodiscard]] ARMPLAN_API std::vector<EdgeId> edgesMissingEnergy(const Roadmap& roadmap);

/// Simulates the energies of the listed edges (collision-free ones; the others get +∞).
ARMPLAN_API void fillEdgeEnergies(Roadmap& roadmap, const EdgeSimulator& sim,
                                  const std::vector<EdgeId>& edges, int threads = 0,
                                  const BuildProgress& progress = {});

}  // namespace armplan
