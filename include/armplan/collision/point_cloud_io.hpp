#pragma once
/// \file
/// Sensed data from files: point clouds (.xyz: one `x y z` per line; .ply: ASCII or binary
/// little-endian vertices with float or double x, y, z) and OctoMap files (.bt, .ot), read into
/// points or occupancy shapes (occupancy.hpp).
/// Thread safety: pure functions.

#include <string>
#include <vector>

#include "armplan/collision/shape.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// Largest point-cloud or OctoMap file read [bytes].
inline constexpr unsigned long long kMaxPointCloudFileBytes = 256ull << 20;

/// The points of a .xyz or .ply file [m]. Throws armplan::Error naming the file (and for .xyz
/// the line) for a missing, unreadable or larger than kMaxPointCloudFileBytes file, an unknown
/// extension, a malformed line or header, non-finite values or more than kMaxScanPoints points.
[[nodiscard]] ARMPLAN_API std::vector<Eigen::Vector3d> loadPointCloud(const std::string& path);

/// The occupied cells of an OctoMap file (.bt binary, .ot full) as an occupancy shape at the
/// tree's resolution (pruned inner cells expanded into their cells). Throws armplan::Error
/// naming the file for a missing, unreadable or malformed file, a tree that is not an OcTree,
/// a resolution outside [kMinVoxelSize, kMaxVoxelSize] or more than kMaxOccupancyVoxels cells.
[[nodiscard]] ARMPLAN_API Shape loadOctomap(const std::string& path);

}  // namespace armplan
