#pragma once
/// \file
/// Sensed occupancy: point clouds into voxels, and scans integrated into an occupancy map
/// (Shape::Kind::Occupancy) the way a depth sensor sees the world: the cell each return falls in
/// is occupied, the cells its ray crossed on the way are free.
/// Thread safety: pure functions.

#include <limits>
#include <vector>

#include "armplan/collision/shape.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// Most points of one scan or point-cloud file.
inline constexpr size_t kMaxScanPoints = 2000000;

/// An occupancy shape of the cells of edge `voxel_size` [m] that hold at least one of `points`
/// (given in the shape frame; `pose` places it). Throws armplan::Error for a voxel size outside
/// [kMinVoxelSize, kMaxVoxelSize], non-finite or out-of-world points, or more than
/// kMaxScanPoints points or kMaxOccupancyVoxels cells.
[[nodiscard]] ARMPLAN_API Shape
occupancyFromPoints(const std::vector<Eigen::Vector3d>& points, double voxel_size,
                    const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

/// What a scan changed.
struct ARMPLAN_API ScanChange {
  Shape map;                             ///< the map after the scan
  std::vector<Eigen::Vector3d> added;    ///< centres of cells that became occupied (shape frame)
  std::vector<Eigen::Vector3d> removed;  ///< centres of cells that became free (shape frame)
};

/// Integrates one scan into `map` (an occupancy shape): `points` (world frame [m]) are the
/// sensor's returns from `origin` (world frame). Every cell a ray crosses before its return's
/// cell becomes free, then every return's cell becomes occupied (a return wins over a ray of
/// the same scan). A return farther than `max_range` [m] from the origin only clears its ray,
/// up to that range. Deterministic; ray cells by exact grid traversal. Throws armplan::Error
/// for a map that is not an occupancy shape, non-finite or out-of-world input, more than
/// kMaxScanPoints points, or a map that would exceed kMaxOccupancyVoxels cells. The returns
/// are traced on `threads` threads (0: all cores); the result does not depend on it.
[[nodiscard]] ARMPLAN_API ScanChange integrateScan(
    const Shape& map, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
    double max_range = std::numeric_limits<double>::infinity(), int threads = 0);

/// An occupancy shape of just `centres` (cells of `map`'s grid, in its frame), e.g. the cells a
/// scan added, for checking what they block.
[[nodiscard]] ARMPLAN_API Shape occupancyCells(const Shape& map,
                                               std::vector<Eigen::Vector3d> centres);

}  // namespace armplan
