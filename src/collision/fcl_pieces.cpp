// FCL pieces of shapes: geometries, solid closed meshes, contact tests, padded shapes, and the
// placement of a link's pieces.
#include "fcl_pieces.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>

#include <algorithm>
#include <cmath>

#include "armplan/collision/world.hpp"
#include "checker_impl.hpp"

namespace armplan::detail {

namespace {

/// Convex prism over a polygon (CCW or CW) between z = ±h/2, as an FCL convex polyhedron.
GeometryPtr convexPrism(const std::vector<Eigen::Vector2d>& poly, double h) {
  std::vector<Eigen::Vector2d> p = poly;
  double area = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    area += p[i].x() * p[(i + 1) % p.size()].y() - p[(i + 1) % p.size()].x() * p[i].y();
  if (area < 0) std::reverse(p.begin(), p.end());
  const int n = static_cast<int>(p.size());
  auto verts = std::make_shared<std::vector<Eigen::Vector3d>>();
  for (const auto& v : p) verts->emplace_back(v.x(), v.y(), -0.5 * h);
  for (const auto& v : p) verts->emplace_back(v.x(), v.y(), 0.5 * h);
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);  // bottom, outward normal −z: clockwise seen from above
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);  // top
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {  // sides
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(verts, n + 2, faces);
}

}  // namespace

std::vector<std::pair<GeometryPtr, Eigen::Isometry3d>> fclGeometries(const Shape& s) {
  std::vector<std::pair<GeometryPtr, Eigen::Isometry3d>> out;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  switch (s.kind) {
    case Shape::Kind::Box:
      out.emplace_back(std::make_shared<fcl::Boxd>(s.size), I);
      break;
    case Shape::Kind::Sphere:
      out.emplace_back(std::make_shared<fcl::Sphered>(s.radius), I);
      break;
    case Shape::Kind::Cylinder:
      out.emplace_back(std::make_shared<fcl::Cylinderd>(s.radius, s.length), I);
      break;
    case Shape::Kind::Capsule:
      out.emplace_back(std::make_shared<fcl::Capsuled>(s.radius, s.length), I);
      break;
    case Shape::Kind::Prism:
      if (isConvexPolygon(s.polygon)) {
        out.emplace_back(convexPrism(s.polygon, s.height), I);
      } else {
        for (const auto& t : triangulatePolygon(s.polygon))
          out.emplace_back(convexPrism({s.polygon[static_cast<size_t>(t[0])],
                                        s.polygon[static_cast<size_t>(t[1])],
                                        s.polygon[static_cast<size_t>(t[2])]},
                                       s.height),
                           I);
      }
      break;
    case Shape::Kind::Mesh: {
      auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      for (const auto& t : s.triangles)
        tris.emplace_back(static_cast<size_t>(t[0]), static_cast<size_t>(t[1]),
                          static_cast<size_t>(t[2]));
      mesh->beginModel();
      mesh->addSubModel(s.vertices, tris);
      mesh->endModel();
      out.emplace_back(mesh, I);
      break;
    }
    case Shape::Kind::Occupancy: {
      if (s.voxels.empty()) break;  // nothing occupied: nothing to touch
      // OctoMap's grid is the shape's: cell k spans [k, k + 1) · voxel_size on each axis.
      auto tree = std::make_shared<octomap::OcTree>(s.voxel_size);
      for (const auto& c : s.voxels)
        tree->updateNode(octomap::point3d(c.x(), c.y(), c.z()), true, true);
      tree->updateInnerOccupancy();
      out.emplace_back(std::make_shared<fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree)),
                       I);
      break;
    }
  }
  for (auto& g : out) g.first->computeLocalAABB();
  return out;
}

Eigen::Vector3d referencePoint(const Shape& s) {
  if (s.kind == Shape::Kind::Mesh) return s.vertices.front();
  if (s.kind == Shape::Kind::Prism) {
    const auto t = triangulatePolygon(s.polygon).front();
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int k : t) c += s.polygon[static_cast<size_t>(k)] / 3.0;
    return {c.x(), c.y(), 0.0};
  }
  return Eigen::Vector3d::Zero();
}

std::shared_ptr<const ClosedMesh> closedMesh(const Shape& s) {
  if (s.kind != Shape::Kind::Mesh || !isClosedMesh(s.vertices, s.triangles)) return nullptr;
  return std::make_shared<const ClosedMesh>(ClosedMesh{s.vertices, s.triangles});
}

bool insideMesh(const fcl::CollisionObjectd* outer, const fcl::CollisionObjectd* inner) {
  const PieceTag& t = tagOf(outer);
  if (!t.mesh) return false;
  const Eigen::Vector3d p =
      outer->getTransform().inverse() * (inner->getTransform() * tagOf(inner).ref);
  return std::abs(windingNumber(t.mesh->vertices, t.mesh->triangles, p)) > 0.5;
}

bool touches(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b, ContactQuery& q) {
  const double margin = tagOf(a).margin + tagOf(b).margin;
  if (margin > 0.0) {
    q.distance_result.clear();
    // FCL returns a negative distance (or 0) for intersecting pieces.
    if (fcl::distance(a, b, q.distance, q.distance_result) < margin) return true;
  } else {
    q.collision_result.clear();
    fcl::collide(a, b, q.collision, q.collision_result);
    if (q.collision_result.isCollision()) return true;
  }
  return insideMesh(a, b) || insideMesh(b, a);
}

Shape padded(Shape s, double pad) {
  switch (s.kind) {
    case Shape::Kind::Box:
      s.size += Eigen::Vector3d::Constant(2.0 * pad);
      break;
    case Shape::Kind::Sphere:
    case Shape::Kind::Capsule:
      s.radius += pad;
      break;
    case Shape::Kind::Cylinder:
      s.radius += pad;
      s.length += 2.0 * pad;
      break;
    case Shape::Kind::Prism:
    case Shape::Kind::Mesh:
    case Shape::Kind::Occupancy:  // obstacles only (RobotModel refuses it for links)
      break;
  }
  return s;
}

double marginOf(const Shape& s, double pad) {
  return s.kind == Shape::Kind::Prism || s.kind == Shape::Kind::Mesh ? pad : 0.0;
}

namespace {

/// Half-extents of the world box of a box, sphere, capsule or cylinder turned by R (false for
/// other geometries: FCL's box about their bounding sphere serves).
bool exactHalfExtent(const fcl::CollisionGeometryd& g, const Eigen::Matrix3d& R,
                     Eigen::Vector3d& half) {
  switch (g.getNodeType()) {
    case fcl::GEOM_BOX:
      half = R.cwiseAbs() * (0.5 * static_cast<const fcl::Boxd&>(g).side);
      return true;
    case fcl::GEOM_SPHERE:
      half = Eigen::Vector3d::Constant(static_cast<const fcl::Sphered&>(g).radius);
      return true;
    case fcl::GEOM_CAPSULE: {
      const auto& c = static_cast<const fcl::Capsuled&>(g);
      half = (0.5 * c.lz) * R.col(2).cwiseAbs() + Eigen::Vector3d::Constant(c.radius);
      return true;
    }
    case fcl::GEOM_CYLINDER: {
      const auto& c = static_cast<const fcl::Cylinderd&>(g);
      for (int i = 0; i < 3; ++i)
        half[i] = 0.5 * c.lz * std::abs(R(i, 2)) +
                  c.radius * std::sqrt(std::max(0.0, 1.0 - R(i, 2) * R(i, 2)));
      return true;
    }
    default:
      return false;
  }
}

}  // namespace

void placeShapeLink(const Workspace& robot, size_t i, const std::vector<LinkPiece>& pieces,
                    PieceObject* const* objects, bool boxes_only) {
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear() = robot.R[i + 1];
  frame.translation() = robot.o[i + 1];
  for (size_t k = 0; k < pieces.size(); ++k) {
    PieceObject& obj = *objects[k];
    const Eigen::Isometry3d pose = frame * pieces[k].local;
    Eigen::Vector3d half;
    if (!exactHalfExtent(*obj.collisionGeometry(), pose.linear(), half))
      obj.place(pose);
    else if (boxes_only)
      obj.setBox(pose.translation() - half, pose.translation() + half);
    else
      obj.place(pose, pose.translation() - half, pose.translation() + half);
  }
}

}  // namespace armplan::detail
