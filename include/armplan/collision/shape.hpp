#pragma once
/// \file
/// Rigid shapes (boxes, spheres, cylinders, capsules, extruded polygons, triangle meshes) and
/// sensed occupancy (voxels): the geometry of obstacles, hazard zones and link collision
/// bodies. Plain data.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// One rigid shape placed in the world.
struct ARMPLAN_API Shape {
  enum class Kind { Box, Sphere, Cylinder, Capsule, Prism, Mesh, Occupancy };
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
  /// Mesh: vertices and triangles in the shape frame. A closed mesh (every edge shared by exactly
  /// two triangles) is a solid: a shape entirely inside it touches it. An open mesh is a surface
  /// of zero thickness: only shapes that cross it touch it.
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  /// Occupancy (obstacles only): the occupied cells of a voxel grid of edge `voxel_size` [m]
  /// aligned with the shape frame, by their centres (k + ½)·voxel_size, ascending (x, then y,
  /// then z) and distinct: a sensed occupancy map, checked as an FCL octree. It may be empty.
  std::vector<Eigen::Vector3d> voxels;
  double voxel_size = 0.0;
};

/// Calls f(field) for every field of `s` (a Shape or a const Shape): the one list that shape
/// equality and the setup hash use, so a field added to Shape is added here once.
template <class S, class F>
void forEachShapeField(S& s, F&& f) {
  f(s.kind);
  f(s.pose);
  f(s.size);
  f(s.radius);
  f(s.length);
  f(s.height);
  f(s.polygon);
  f(s.vertices);
  f(s.triangles);
  f(s.voxels);
  f(s.voxel_size);
}

/// The kind's name as scenario files spell it ("box", ..., "mesh"; "occupancy" for sensed maps).
[[nodiscard]] ARMPLAN_API const char* toString(Shape::Kind kind);

/// True if every field of the two shapes is equal (exact values).
[[nodiscard]] ARMPLAN_API bool operator==(const Shape& a, const Shape& b);

/// Largest shape dimension and coordinate [m]: FCL's narrow phase loses contacts with much
/// larger shapes.
inline constexpr double kMaxWorldExtent = 1e4;
/// Most polygon vertices of a prism: its simplicity test and ear clipping are quadratic in
/// them (under 0.1 s at this limit); finer outlines are meshes.
inline constexpr size_t kMaxPolygonVertices = 2000;
/// Most vertices and most triangles of a mesh.
inline constexpr size_t kMaxMeshElements = 1000000;
/// Most occupied voxels of an occupancy shape, and the range of its voxel size [m].
inline constexpr size_t kMaxOccupancyVoxels = 2000000;
inline constexpr double kMinVoxelSize = 0.001, kMaxVoxelSize = 1.0;

/// Throws armplan::Error naming `where` and the field for a non-finite or out-of-range
/// parameter (sizes not in (0, kMaxWorldExtent], positions or vertices beyond ±kMaxWorldExtent,
/// polygon with < 3 or more than kMaxPolygonVertices vertices or self-overlap, bad indices).
ARMPLAN_API void validateShape(const Shape& shape, const std::string& where);

/// Radius of a ball about the shape frame's origin that holds the shape [m] (pose ignored).
[[nodiscard]] ARMPLAN_API double shapeBoundingRadius(const Shape& shape);

/// True if the triangles form closed surfaces: every edge is shared by exactly two triangles
/// that traverse it in opposite directions (vertices at the same position count as one).
[[nodiscard]] ARMPLAN_API bool isClosedMesh(const std::vector<Eigen::Vector3d>& vertices,
                                            const std::vector<std::array<int, 3>>& triangles);

/// Generalized winding number of the triangles about point p (same frame), by summed solid
/// angles: ±1 inside a closed mesh (the sign is its orientation), 0 outside. O(triangles).
[[nodiscard]] ARMPLAN_API double windingNumber(const std::vector<Eigen::Vector3d>& vertices,
                                               const std::vector<std::array<int, 3>>& triangles,
                                               const Eigen::Vector3d& p);

/// World-frame bounding box of a shape.
[[nodiscard]] ARMPLAN_API Aabb shapeAabb(const Shape& shape);

}  // namespace armplan
