// Occupancy maps for the direct cell tests: their cells in blocks, and link pieces against them.
#include <algorithm>
#include <cmath>
#include <limits>

#include "checker_impl.hpp"
#include "voxel_blocks.hpp"

namespace armplan::detail {

VoxelMap voxelMap(const Shape& s, size_t piece) {
  VoxelMap m;
  m.pose = s.pose;
  m.inverse = s.pose.inverse();
  m.identity = s.pose.matrix() == Eigen::Matrix4d::Identity();
  m.h = s.voxel_size;
  m.piece = piece;
  const detail::VoxelBlocks blocks = detail::voxelBlocks(s);
  m.centres = blocks.centres;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * m.h;
  for (int k = 0; k < blocks.blocks(); ++k) {
    VoxelMap::Block b;
    b.first = blocks.first[static_cast<size_t>(k)];
    b.count = blocks.first[static_cast<size_t>(k) + 1] - b.first;
    Aabb box;
    for (int c = b.first; c < b.first + b.count; ++c) box.extend(m.centres[static_cast<size_t>(c)]);
    b.centre = 0.5 * (box.lower + box.upper);
    for (int c = b.first; c < b.first + b.count; ++c)
      b.radius = std::max(b.radius, (m.centres[static_cast<size_t>(c)] - b.centre).norm());
    b.radius += half_diagonal;
    m.blocks.push_back(b);
  }
  std::vector<Aabb> balls;
  balls.reserve(m.blocks.size());
  for (const VoxelMap::Block& b : m.blocks)
    balls.push_back({b.centre.array() - b.radius, b.centre.array() + b.radius});
  m.tree = BoxTree(balls);
  return m;
}

Aabb transformedBox(const Aabb& b, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d c = T * (0.5 * (b.lower + b.upper));
  const Eigen::Vector3d h = T.linear().cwiseAbs() * (0.5 * (b.upper - b.lower));
  return {c - h, c + h};
}

Aabb coreBox(const CellPiece& p, double grow) {
  if (p.box) {
    const Eigen::Vector3d e = p.R.cwiseAbs() * p.half + Eigen::Vector3d::Constant(grow);
    return {p.centre - e, p.centre + e};
  }
  const Eigen::Vector3d g = Eigen::Vector3d::Constant(grow);
  return {p.a.cwiseMin(p.b) - g, p.a.cwiseMax(p.b) + g};
}

bool piecesTouchCells(const VoxelMap& vm, const CellPiece* pieces, int count, double enough,
                      double beyond, double* bound, std::vector<std::int32_t>& hits,
                      const Aabb* within) {
  const double half = 0.5 * vm.h, half_diagonal = 0.5 * std::sqrt(3.0) * vm.h;
  Aabb centres;  // where the centres of the cells that meet `within` lie
  if (within) centres = {within->lower.array() - half, within->upper.array() + half};
  beyond = std::max({beyond, enough, 0.0});
  double best = bound ? *bound : std::numeric_limits<double>::infinity();
  for (int p = 0; p < count; ++p) {
    const CellPiece& piece = pieces[p];
    const double hit = piece.radius + half, miss = piece.radius + half_diagonal;
    hits.clear();
    vm.tree.query(coreBox(piece, piece.radius + std::max(0.0, std::min(beyond, best))), hits);
    for (const std::int32_t id : hits) {
      const VoxelMap::Block& block = vm.blocks[static_cast<size_t>(id)];
      if (within && !centres.overlaps(
                        {block.centre.array() - block.radius, block.centre.array() + block.radius}))
        continue;  // none of its cells meets `within`
      // The blocks' and cells' tests compare squared distances; roots only where a bound drops.
      const double r = piece.radius + block.radius;
      const double s = squaredCoreDistance(piece, block.centre);
      if (best + r > 0.0 && s > (best + r) * (best + r)) continue;  // farther than the bound
      const double ball = std::sqrt(s) - r;                         // from the block's ball [m]
      if (ball > 0.0 && (ball >= best || ball >= enough)) {
        best = std::min(best, ball);
        continue;
      }
      for (int k = block.first; k < block.first + block.count; ++k) {
        const Eigen::Vector3d& c = vm.centres[static_cast<size_t>(k)];
        if (within &&
            ((c - centres.lower).minCoeff() < 0.0 || (centres.upper - c).minCoeff() < 0.0))
          continue;
        const double sc = squaredCoreDistance(piece, c);
        if (sc <= hit * hit) return true;  // it holds the cell's point nearest the piece
        if (sc > miss * miss) {
          const double lower = best + miss;  // the cell lowers the bound iff √sc < lower
          if (lower > 0.0 && sc < lower * lower) best = std::sqrt(sc) - miss;
          continue;
        }
        if (piece.box) {
          if (boxesOverlap(piece.centre, piece.R, piece.half, c, Eigen::Vector3d::Constant(half)))
            return true;
          best = std::min(best, 0.0);
        } else {
          const Eigen::Vector3d g = Eigen::Vector3d::Constant(half);
          const double d = segmentBoxDistance(piece.a, piece.b, c - g, c + g) - piece.radius;
          if (d <= 0.0) return true;
          best = std::min(best, d);
        }
      }
    }
  }
  if (bound) *bound = std::min(best, beyond);
  return false;
}

}  // namespace armplan::detail
