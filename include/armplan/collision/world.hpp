#pragma once
/// \file
/// The robot's environment: named obstacles (shapes, see shape.hpp) and hazard zones. Plain
/// data; CollisionChecker turns it into FCL objects.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "armplan/collision/shape.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// A named obstacle.
struct ARMPLAN_API Obstacle {
  std::string name;
  Shape shape;
};

/// A region the arm may cross at a price (cost multiplier >= 1) or not at all (forbidden).
struct ARMPLAN_API HazardZone {
  std::string name;
  Shape shape;
  double multiplier = 2.0;  ///< edge cost factor when any link passes through the zone, >= 1
  bool forbidden = false;   ///< edges through the zone are blocked
};

/// Obstacles and hazard zones.
struct ARMPLAN_API World {
  std::vector<Obstacle> obstacles;
  std::vector<HazardZone> hazards;

  /// Index of the obstacle named `name`, or nullopt.
  [[nodiscard]] std::optional<size_t> findObstacle(const std::string& name) const;
};

/// Throws armplan::Error if two obstacles, or two hazard zones, share a name (names are how
/// updates find them).
ARMPLAN_API void validateNames(const World& world);

/// Splits a simple polygon into triangles (ear clipping); returns index triples into `polygon`.
/// Throws armplan::Error if the polygon is degenerate.
[[nodiscard]] ARMPLAN_API std::vector<std::array<int, 3>> triangulatePolygon(
    const std::vector<Eigen::Vector2d>& polygon);

/// True if the polygon is convex (collinear vertices allowed).
[[nodiscard]] ARMPLAN_API bool isConvexPolygon(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace armplan
