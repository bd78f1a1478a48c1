#pragma once
// FCL pieces of shapes for the collision checker: geometries, what each FCL object stands for,
// and the contact test (closed meshes solid, prisms and meshes padded by a distance margin).

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "armplan/collision/shape.hpp"

namespace armplan::detail {

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

/// A closed triangle mesh in its geometry's frame, for the solid (containment) test.
struct ClosedMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// What an FCL object is (its user data): an obstacle piece or a link piece, the closed mesh it
/// bounds (if it is one), and a point of it in its frame. FCL's mesh tests are surface tests;
/// two shapes whose surfaces do not meet are apart unless one lies inside a closed mesh, which
/// the reference point of the other then tells (the shapes are connected).
/// `margin` is the padding of a link piece whose shape cannot be grown (prisms and meshes): it
/// touches what lies closer than `margin` to it, and its world box is grown by `margin`.
struct PieceTag {
  int obstacle = -1;  // index in World::obstacles, or -1 for a link
  std::shared_ptr<const ClosedMesh> mesh;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  double margin = 0.0;  // [m]
};

/// An FCL object of a geometry whose local box is already computed (fclGeometries does it),
/// whose world box can be grown by a margin after it is placed. Geometries are shared by every
/// workspace of a checker, and FCL's own constructors recompute the local box in place (a
/// convex's is reset before it is grown), which a workspace built at the same time on another
/// thread would read half-done: its object of that geometry would miss every contact. This
/// constructor only reads the geometry.
class PieceObject final : public fcl::CollisionObjectd {
 public:
  explicit PieceObject(GeometryPtr geometry,
                       const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity())
      : fcl::CollisionObjectd(nullptr) {
    cgeom_const = geometry;
    cgeom = std::move(geometry);
    setTransform(pose);
    computeAABB();
  }
  /// Sets the pose and recomputes the world box, grown by the piece's margin.
  void place(const Eigen::Isometry3d& pose) {
    setTransform(pose);
    computeAABB();
    grow();
  }
  /// Sets only the world box [lo, hi] (grown by the margin), leaving the pose as it was: for
  /// callers that need the box alone and place the piece again before any contact test.
  void setBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    aabb.min_ = lo;
    aabb.max_ = hi;
    grow();
  }
  /// Sets the pose and a world box [lo, hi] the caller knows to hold the piece (FCL's own box
  /// of a rotated piece is the cube about its bounding sphere), grown by the piece's margin.
  void place(const Eigen::Isometry3d& pose, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    setTransform(pose);
    aabb.min_ = lo;
    aabb.max_ = hi;
    grow();
  }

 private:
  void grow() {
    const double m = static_cast<const PieceTag*>(getUserData())->margin;
    if (m <= 0.0) return;
    aabb.min_.array() -= m;
    aabb.max_.array() += m;
  }
};

/// FCL's requests and results for one contact test.
struct ContactQuery {
  ContactQuery() {
    distance.gjk_solver_type = fcl::GST_INDEP;
    distance.distance_tolerance = 1e-9;
  }
  fcl::CollisionRequestd collision;
  fcl::CollisionResultd collision_result;
  fcl::DistanceRequestd distance;
  fcl::DistanceResultd distance_result;
};

/// FCL geometries of a shape with their poses in the shape frame (a non-convex prism yields one
/// convex prism per triangle).
std::vector<std::pair<GeometryPtr, Eigen::Isometry3d>> fclGeometries(const Shape& s);

/// A point of the shape in its geometry's frame: the centre of primitives, a vertex of meshes,
/// the centroid of the first triangle of prisms.
Eigen::Vector3d referencePoint(const Shape& s);

/// The closed mesh of a mesh shape, for the solid test; nullptr for other shapes and open meshes.
std::shared_ptr<const ClosedMesh> closedMesh(const Shape& s);

/// True if the reference point of `inner` lies inside the closed mesh `outer`.
bool insideMesh(const fcl::CollisionObjectd* outer, const fcl::CollisionObjectd* inner);

/// Contact test of two pieces, closed meshes solid: they touch if they intersect or, when their
/// margins add up to m > 0, if they come closer than m.
bool touches(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b, ContactQuery& q);

/// The shape grown by `pad` [m] on every side. Prisms and meshes are returned unchanged: their
/// pieces carry the padding as a distance margin (PieceTag::margin).
Shape padded(Shape s, double pad);

/// The distance margin a padded link shape's pieces carry [m] (see padded).
double marginOf(const Shape& s, double pad);

/// The piece an FCL object stands for (its user data).
inline const PieceTag& tagOf(const fcl::CollisionObjectd* o) {
  return *static_cast<const PieceTag*>(o->getUserData());
}

}  // namespace armplan::detail
