#pragma once
/// \file
/// Axis-aligned bounding box in world coordinates.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <utility>

#include "armplan/config.hpp"

namespace armplan {

/// Axis-aligned box [lower, upper] [m]; empty when lower > upper on any axis (the default).
struct ARMPLAN_API Aabb {
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());

  /// The box that holds all of space.
  [[nodiscard]] static Aabb everything() {
    Aabb b;
    std::swap(b.lower, b.upper);
    return b;
  }
  [[nodiscard]] bool empty() const { return (lower.array() > upper.array()).any(); }
  void extend(const Eigen::Vector3d& p) {
    lower = lower.cwiseMin(p);
    upper = upper.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    lower = lower.cwiseMin(b.lower);
    upper = upper.cwiseMax(b.upper);
  }
  void inflate(double margin) {
    lower.array() -= margin;
    upper.array() += margin;
  }
  [[nodiscard]] bool overlaps(const Aabb& b) const {
    return (lower.array() <= b.upper.array()).all() && (b.lower.array() <= upper.array()).all();
  }
  [[nodiscard]] bool contains(const Aabb& b, double tol = 0.0) const {
    return (lower.array() <= b.lower.array() + tol).all() &&
           (b.upper.array() <= upper.array() + tol).all();
  }
};

/// A box in single precision, rounded outward from the double box it was made from (so it
/// still contains it): compact storage for many boxes.
struct ARMPLAN_API AabbF {
  float lower[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::infinity()};
  float upper[3] = {-std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()};

  AabbF() = default;
  explicit AabbF(const Aabb& b) {
    for (int i = 0; i < 3; ++i) {
      lower[i] =
          std::nextafter(static_cast<float>(b.lower[i]), -std::numeric_limits<float>::infinity());
      upper[i] =
          std::nextafter(static_cast<float>(b.upper[i]), std::numeric_limits<float>::infinity());
    }
  }
  [[nodiscard]] bool overlaps(const Aabb& b) const {
    for (int i = 0; i < 3; ++i)
      if (!(lower[i] <= b.upper[i] && b.lower[i] <= upper[i])) return false;
    return true;
  }
};

}  // namespace armplan
