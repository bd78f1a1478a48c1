#pragma once
/// \file
/// The robot's environment: named obstacles (boxes, spheres, cylinders, capsules, extruded
/// polygons, triangle meshes) and hazard zones. Plain data; CollisionChecker turns it into FCL
/// objects.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// One rigid shape placed in the world.
struct ARMPLAN_API Shape {
  enum class Kind { Box, Sphere, Cylinder, Capsule, Prism, Mesh };
  Kind kind = Kind::Box;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< world ← shape frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          ///< Box: full extents along x, y, z [m]
  double radius = 0.0;                                     ///< Sphere, Cylinder, Capsule [m]
  double length = 0.0;  ///< Cylinder, Capsule: along the shape's z, cap centre to cap centre [m]
  /// Prism: polygon in the shape's x-y plane (convex or not, either winding, no self
  /// intersection), extruded over z ∈ [−height/2, height/2] (the thesis's triangles and
  /// irregular shapes). Non-convex polygons are split into convex triangles.
  std::vector<Eigen::Vector2d> polygon;
  double height = 0.0;  ///< Prism [m]
  /// Mesh: vertices and triangles in the shape frame. A mesh is a surface: a link entirely
  /// inside a closed mesh does not touch it (use prisms or boxes for solids).
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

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

/// Largest shape dimension and coordinate [m]: FCL's narrow phase loses contacts with much
/// larger shapes.
inline constexpr double kMaxWorldExtent = 1e4;
/// Most polygon vertices of a prism: its simplicity test and ear clipping are quadratic in
/// them (under 0.1 s at this limit); finer outlines are meshes.
inline constexpr size_t kMaxPolygonVertices = 2000;
/// Most vertices and most triangles of a mesh.
inline constexpr size_t kMaxMeshElements = 1000000;

/// Throws armplan::Error naming `where` and the field for a non-finite or out-of-range
/// parameter (sizes not in (0, kMaxWorldExtent], positions or vertices beyond ±kMaxWorldExtent,
/// polygon with < 3 or more than kMaxPolygonVertices vertices or self-overlap, bad indices).
ARMPLAN_API void validateShape(const Shape& shape, const std::string& where);

/// World-frame bounding box of a shape.
[[nodiscard]] ARMPLAN_API Aabb shapeAabb(const Shape& shape);

/// Splits a simple polygon into triangles (ear clipping); returns index triples into `polygon`.
/// Throws armplan::Error if the polygon is degenerate.
[[nodiscard]] ARMPLAN_API std::vector<std::array<int, 3>> triangulatePolygon(
    const std::vector<Eigen::Vector2d>& polygon);

/// True if the polygon is convex (collinear vertices allowed).
[[nodiscard]] ARMPLAN_API bool isConvexPolygon(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace armplan
