#pragma once
// Internal: an occupancy shape's occupied cells grouped in blocks of its grid, for the bounds
// of the world-update re-check and the checker's direct capsule test.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/collision/shape.hpp"

namespace armplan::detail {

/// Cells per block edge: small enough that a block's bounding ball stays close to its cells,
/// large enough that a scan gives tens of blocks, not thousands.
inline constexpr double kVoxelBlockCells = 4.0;

/// The centres (shape frame) of `s`'s occupied cells, block by block of kVoxelBlockCells³ grid
/// cells; block b holds centres[first[b] … first[b + 1]).
struct VoxelBlocks {
  std::vector<Eigen::Vector3d> centres;
  std::vector<int> first;  ///< blocks + 1 entries
  [[nodiscard]] int blocks() const { return static_cast<int>(first.size()) - 1; }
};

/// The world boxes of an occupancy shape's cells: a cell's centre's image ± |R|·h/2 (R the
/// shape's rotation, h its voxel size).
class CellWorldBox {
 public:
  explicit CellWorldBox(const Shape& s)
      : pose_(s.pose),
        half_(s.pose.linear().cwiseAbs() * Eigen::Vector3d::Constant(0.5 * s.voxel_size)) {}
  /// The world box of the cell centred at `centre` (shape frame).
  [[nodiscard]] Aabb operator()(const Eigen::Vector3d& centre) const {
    const Eigen::Vector3d w = pose_ * centre;
    return {w - half_, w + half_};
  }

 private:
  Eigen::Isometry3d pose_;
  Eigen::Vector3d half_;
};

inline VoxelBlocks voxelBlocks(const Shape& s) {
  const double edge = kVoxelBlockCells * s.voxel_size;
  std::map<std::array<std::int64_t, 3>, std::vector<Eigen::Vector3d>> blocks;
  for (const Eigen::Vector3d& v : s.voxels)
    blocks[{static_cast<std::int64_t>(std::floor(v.x() / edge)),
            static_cast<std::int64_t>(std::floor(v.y() / edge)),
            static_cast<std::int64_t>(std::floor(v.z() / edge))}]
        .push_back(v);
  VoxelBlocks out;
  out.centres.reserve(s.voxels.size());
  out.first.push_back(0);
  for (const auto& [key, cells] : blocks) {
    out.centres.insert(out.centres.end(), cells.begin(), cells.end());
    out.first.push_back(static_cast<int>(out.centres.size()));
  }
  return out;
}

}  // namespace armplan::detail
