#pragma once
/// \file
/// Axis-aligned bounding box in world coordinates.

#include <Eigen/Core>
#include <limits>

namespace armplan {

/// Axis-aligned box [lower, upper] [m]; empty when lower > upper on any axis (the default).
struct Aabb {
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());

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

}  // namespace armplan
