#pragma once
// Internal: exact tests of the link pieces the checker takes directly (segments with a radius:
// capsules and spheres; oriented boxes) against axis-aligned cell boxes of an occupancy map,
// all in the map's frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace armplan::detail {

/// A link piece placed in a map's frame: the segment a–b grown by `radius` (a sphere when
/// a = b), or the box centred at `centre` with axes R's columns and half-extents `half`.
struct CellPiece {
  bool box = false;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// Squared distance from x to the piece's core [m²]: its segment (the piece is the core grown
/// by its radius), or its box (radius 0).
inline double squaredCoreDistance(const CellPiece& p, const Eigen::Vector3d& x) {
  if (!p.box) {
    const Eigen::Vector3d d = p.b - p.a, w = x - p.a;
    const double dd = d.squaredNorm();
    const double t = dd > 0.0 ? std::clamp(w.dot(d) / dd, 0.0, 1.0) : 0.0;
    return (w - t * d).squaredNorm();
  }
  const Eigen::Vector3d local = p.R.transpose() * (x - p.centre);
  return (local.cwiseAbs() - p.half).cwiseMax(0.0).squaredNorm();
}

/// Distance from the segment a–b to the box [lo, hi] [m]: the squared distance along the
/// segment is convex and piecewise quadratic between the parameters where a coordinate crosses
/// a face's plane; each piece is minimised in closed form.
inline double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = b - a;
  std::array<double, 8> cuts{};  // 0, up to six plane crossings, 1; kept sorted
  size_t n = 1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (double plane : {lo[i], hi[i]}) {
      const double t = (plane - a[i]) / d[i];
      if (!(t > 0.0 && t < 1.0)) continue;
      size_t k = n++;
      for (; k > 0 && cuts[k - 1] > t; --k) cuts[k] = cuts[k - 1];
      cuts[k] = t;
    }
  }
  cuts[n++] = 1.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < n; ++k) {
    const double t0 = cuts[k], t1 = cuts[k + 1];
    const double tm = 0.5 * (t0 + t1);
    // On (t0, t1) each coordinate stays below, inside or above its slab: q(t) = A t² + B t + C.
    double A = 0.0, B = 0.0, C = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = a[i] + tm * d[i];
      const double plane = x < lo[i] ? lo[i] : x > hi[i] ? hi[i] : std::nan("");
      if (std::isnan(plane)) continue;
      const double e = a[i] - plane;  // coordinate minus plane at t = 0
      A += d[i] * d[i];
      B += 2.0 * e * d[i];
      C += e * e;
    }
    double t = A > 0.0 ? std::clamp(-B / (2.0 * A), t0, t1) : t0;
    best = std::min(best, A * t * t + B * t + C);
    t = t1;  // the piece's end (its quadratic is continuous there)
    best = std::min(best, A * t * t + B * t + C);
  }
  return std::sqrt(std::max(best, 0.0));
}

/// True if the oriented box (centre c, axes R's columns, half-extents e) and the axis-aligned
/// box (centre x, half-extents g) overlap: separating-axis test over the 15 axes.
inline bool boxesOverlap(const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& e, const Eigen::Vector3d& x,
                         const Eigen::Vector3d& g) {
  const Eigen::Vector3d t = c - x;  // in the axis-aligned frame
  const Eigen::Matrix3d absR = R.cwiseAbs().array() + 1e-12;
  for (int i = 0; i < 3; ++i)  // the axis-aligned box's axes
    if (std::abs(t[i]) > g[i] + absR.row(i).dot(e)) return false;
  for (int j = 0; j < 3; ++j)  // the oriented box's axes
    if (std::abs(t.dot(R.col(j))) > g.dot(absR.col(j)) + e[j]) return false;
  for (int i = 0; i < 3; ++i)  // cross products e_i × R_j
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double dist = std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j));
      const double ra = g[i1] * absR(i2, j) + g[i2] * absR(i1, j);
      const double rb = e[j1] * absR(i, j2) + e[j2] * absR(i, j1);
      if (dist > ra + rb) return false;
    }
  return true;
}

/// True if the piece touches the cell box centred at x with edge h.
inline bool pieceTouchesCell(const CellPiece& p, const Eigen::Vector3d& x, double h) {
  const Eigen::Vector3d g = Eigen::Vector3d::Constant(0.5 * h);
  if (p.box) return boxesOverlap(p.centre, p.R, p.half, x, g);
  return segmentBoxDistance(p.a, p.b, x - g, x + g) <= p.radius;
}

}  // namespace armplan::detail
