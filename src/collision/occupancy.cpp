// Occupancy maps from point clouds and scans: voxel keys, exact ray traversal, mark and clear.
#include "armplan/collision/occupancy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_set>

#include <tbb/enumerable_thread_specific.h>

#include "../util/parallel.hpp"
#include "armplan/error.hpp"

namespace armplan {
namespace {

using Key = std::array<std::int64_t, 3>;

struct KeyHash {
  size_t operator()(const Key& k) const noexcept {
    std::uint64_t h = 1469598103934665603ull;
    for (std::int64_t v : k) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};
using KeySet = std::unordered_set<Key, KeyHash>;

void checkVoxelSize(double s, const char* who) {
  if (!(s >= kMinVoxelSize && s <= kMaxVoxelSize))
    throw Error(std::string(who) + ": voxel size must be in [" + std::to_string(kMinVoxelSize) +
                ", " + std::to_string(kMaxVoxelSize) + "] m, got " + std::to_string(s));
}

void checkPoint(const Eigen::Vector3d& p, const char* who, const char* what) {
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxWorldExtent)
    throw Error(std::string(who) + ": " + what + " must be finite and within ±" +
                std::to_string(kMaxWorldExtent) + " m");
}

Key keyOf(const Eigen::Vector3d& p, double s) {
  return {static_cast<std::int64_t>(std::floor(p.x() / s)),
          static_cast<std::int64_t>(std::floor(p.y() / s)),
          static_cast<std::int64_t>(std::floor(p.z() / s))};
}

Eigen::Vector3d centreOf(const Key& k, double s) {
  return {(static_cast<double>(k[0]) + 0.5) * s, (static_cast<double>(k[1]) + 0.5) * s,
          (static_cast<double>(k[2]) + 0.5) * s};
}

std::vector<Eigen::Vector3d> sortedCentres(const KeySet& keys, double s) {
  std::vector<Key> sorted(keys.begin(), keys.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<Eigen::Vector3d> out;
  out.reserve(sorted.size());
  for (const Key& k : sorted) out.push_back(centreOf(k, s));
  return out;
}

/// Cells the segment a → b crosses before the cell of b (Amanatides–Woo traversal) that are in
/// `occupied`, into `out` (only occupied cells can be cleared).
void rayCells(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s, const KeySet& occupied,
              KeySet& out) {
  Key k = keyOf(a, s);
  const Key end = keyOf(b, s);
  const Eigen::Vector3d d = b - a;
  std::array<std::int64_t, 3> step{};
  Eigen::Vector3d t_max, t_delta;
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<size_t>(i);
    if (d[i] > 0) {
      step[ui] = 1;
      t_max[i] = ((static_cast<double>(k[ui]) + 1.0) * s - a[i]) / d[i];
      t_delta[i] = s / d[i];
    } else if (d[i] < 0) {
      step[ui] = -1;
      t_max[i] = (static_cast<double>(k[ui]) * s - a[i]) / d[i];
      t_delta[i] = -s / d[i];
    } else {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
    }
  }
  // At most |Δk|₁ steps reach the end cell; the bound also stops rounding from looping.
  std::int64_t budget = 1;
  for (size_t i = 0; i < 3; ++i) budget += std::abs(end[i] - k[i]);
  while (k != end && budget-- > 0) {
    if (occupied.contains(k)) out.insert(k);
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (!(t_max[axis] <= 1.0)) break;  // past b (rounding at a cell boundary)
    k[static_cast<size_t>(axis)] += step[static_cast<size_t>(axis)];
    t_max[axis] += t_delta[axis];
  }
}

void checkMap(const Shape& map, const char* who) {
  if (map.kind != Shape::Kind::Occupancy) throw Error(std::string(who) + ": not an occupancy map");
  checkVoxelSize(map.voxel_size, who);
}

}  // namespace

Shape occupancyFromPoints(const std::vector<Eigen::Vector3d>& points, double voxel_size,
                          const Eigen::Isometry3d& pose) {
  checkVoxelSize(voxel_size, "occupancyFromPoints");
  if (points.size() > kMaxScanPoints)
    throw Error("occupancyFromPoints: " + std::to_string(points.size()) +
                " points, more than the limit of " + std::to_string(kMaxScanPoints));
  KeySet keys;
  for (const Eigen::Vector3d& p : points) {
    checkPoint(p, "occupancyFromPoints", "points");
    keys.insert(keyOf(p, voxel_size));
  }
  if (keys.size() > kMaxOccupancyVoxels)
    throw Error("occupancyFromPoints: " + std::to_string(keys.size()) +
                " occupied cells, more than the limit of " + std::to_string(kMaxOccupancyVoxels));
  Shape s;
  s.kind = Shape::Kind::Occupancy;
  s.pose = pose;
  s.voxel_size = voxel_size;
  s.voxels = sortedCentres(keys, voxel_size);
  return s;
}

ScanChange integrateScan(const Shape& map, const std::vector<Eigen::Vector3d>& points,
                         const Eigen::Vector3d& origin, double max_range, int threads) {
  checkMap(map, "integrateScan");
  checkPoint(origin, "integrateScan", "the sensor origin");
  if (points.size() > kMaxScanPoints)
    throw Error("integrateScan: " + std::to_string(points.size()) +
                " points, more than the limit of " + std::to_string(kMaxScanPoints));
  if (!(max_range > 0.0)) throw Error("integrateScan: max_range must be > 0");
  const double s = map.voxel_size;
  const Eigen::Isometry3d to_map = map.pose.inverse();
  const Eigen::Vector3d o = to_map * origin;
  KeySet before;
  for (const Eigen::Vector3d& c : map.voxels) before.insert(keyOf(c, s));
  for (const Eigen::Vector3d& p : points) checkPoint(p, "integrateScan", "points");
  // Per thread: the occupied cells its rays crossed, its returns' cells; unions after.
  struct Traced {
    KeySet cleared, hits;
    Key last_hit{};  // a scan's neighbouring returns mostly share a cell: inserted once
    bool any_hit = false;
  };
  tbb::enumerable_thread_specific<Traced> traced;
  detail::parallelFor(
      points.size(), threads,
      [&](const tbb::blocked_range<size_t>& range) {
        Traced& t = traced.local();
        for (size_t i = range.begin(); i != range.end(); ++i) {
          Eigen::Vector3d p = to_map * points[i];
          const double r = (p - o).norm();
          const bool hit = r <= max_range;
          if (!hit) p = o + (p - o) * (max_range / r);
          if (!before.empty()) rayCells(o, p, s, before, t.cleared);
          const Key k = keyOf(p, s);
          if (hit) {
            if (!t.any_hit || k != t.last_hit) t.hits.insert(k);
            t.last_hit = k;
            t.any_hit = true;
          } else if (before.contains(k)) {
            t.cleared.insert(k);
          }
        }
      },
      4096);
  KeySet cleared, hits;
  for (Traced& t : traced) {
    cleared.merge(t.cleared);
    hits.merge(t.hits);
  }
  KeySet after;
  for (const Key& k : before)
    if (!cleared.contains(k) || hits.contains(k)) after.insert(k);
  for (const Key& k : hits) after.insert(k);
  if (after.size() > kMaxOccupancyVoxels)
    throw Error("integrateScan: the map would hold " + std::to_string(after.size()) +
                " occupied cells, more than the limit of " + std::to_string(kMaxOccupancyVoxels));
  KeySet added, removed;
  for (const Key& k : after)
    if (!before.contains(k)) added.insert(k);
  for (const Key& k : before)
    if (!after.contains(k)) removed.insert(k);
  ScanChange c;
  c.map = map;
  c.map.voxels = sortedCentres(after, s);
  c.added = sortedCentres(added, s);
  c.removed = sortedCentres(removed, s);
  return c;
}

Shape occupancyCells(const Shape& map, std::vector<Eigen::Vector3d> centres) {
  Shape s = map;
  s.voxels = std::move(centres);
  return s;
}

}  // namespace armplan
