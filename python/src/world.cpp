// armplan.Shape and armplan.World: primitives, extruded polygons and triangle meshes (from
// arrays or files), posed by 4 × 4 matrices; obstacles and hazard zones by name.
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>

#include "armplan/collision/mesh_io.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/collision/shape.hpp"
#include "armplan/collision/world.hpp"
#include "bindings.hpp"

namespace armplan::python {

Eigen::Isometry3d poseFrom(const nb::object& matrix, const char* what) {
  if (matrix.is_none()) return Eigen::Isometry3d::Identity();
  const auto a = nb::cast<InArray>(matrix, true);
  requireShape(a, what, {4, 4});
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = at(a, r, c);
  const Eigen::Matrix3d R = pose.linear();
  if (!R.allFinite() || !pose.translation().allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
      at(a, 3, 0) != 0 || at(a, 3, 1) != 0 || at(a, 3, 2) != 0 || at(a, 3, 3) != 1)
    throw Error(std::string(what) +
                ": not a rigid transform (rotation orthonormal to 1e-6, last row 0 0 0 1)");
  return pose;
}

namespace {

Shape posed(Shape s, const nb::object& pose, const char* where) {
  s.pose = poseFrom(pose, where);
  validateShape(s, where);
  return s;
}

}  // namespace

void bindWorld(nb::module_& m) {
  nb::class_<Shape>(m, "Shape",
                    "A rigid shape posed in its parent frame (pose: parent ← shape, 4 × 4). Made "
                    "by the static constructors, which validate sizes and poses.")
      .def_static(
          "box",
          [](std::vector<double> size, nb::object pose) {
            if (size.size() != 3) throw Error("Shape.box: size must have 3 values");
            Shape s;
            s.kind = Shape::Kind::Box;
            s.size = Eigen::Vector3d(size[0], size[1], size[2]);
            return posed(s, pose, "Shape.box");
          },
          nb::arg("size"), nb::arg("pose") = nb::none(), "Box of full extents x, y, z [m].")
      .def_static(
          "sphere",
          [](double radius, nb::object pose) {
            Shape s;
            s.kind = Shape::Kind::Sphere;
            s.radius = radius;
            return posed(s, pose, "Shape.sphere");
          },
          nb::arg("radius"), nb::arg("pose") = nb::none(), "Sphere of `radius` [m].")
      .def_static(
          "cylinder",
          [](double radius, double length, nb::object pose) {
            Shape s;
            s.kind = Shape::Kind::Cylinder;
            s.radius = radius;
            s.length = length;
            return posed(s, pose, "Shape.cylinder");
          },
          nb::arg("radius"), nb::arg("length"), nb::arg("pose") = nb::none(),
          "Cylinder along its z axis, centred [m].")
      .def_static(
          "capsule",
          [](double radius, double length, nb::object pose) {
            Shape s;
            s.kind = Shape::Kind::Capsule;
            s.radius = radius;
            s.length = length;
            return posed(s, pose, "Shape.capsule");
          },
          nb::arg("radius"), nb::arg("length"), nb::arg("pose") = nb::none(),
          "Capsule along its z axis: `length` between the cap centres [m].")
      .def_static(
          "prism",
          [](InArray polygon, double height, nb::object pose) {
            requireShape(polygon, "Shape.prism: polygon", {-1, 2});
            Shape s;
            s.kind = Shape::Kind::Prism;
            for (size_t i = 0; i < polygon.shape(0); ++i)
              s.polygon.emplace_back(at(polygon, i, 0), at(polygon, i, 1));
            s.height = height;
            return posed(s, pose, "Shape.prism");
          },
          nb::arg("polygon"), nb::arg("height"), nb::arg("pose") = nb::none(),
          "A simple polygon in the x-y plane, (k, 2) [m], extruded over z ∈ [−h/2, h/2].")
      .def_static(
          "mesh",
          [](InArray vertices, InArray triangles, nb::object pose) {
            requireShape(vertices, "Shape.mesh: vertices", {-1, 3});
            requireShape(triangles, "Shape.mesh: triangles", {-1, 3});
            Shape s;
            s.kind = Shape::Kind::Mesh;
            for (size_t i = 0; i < vertices.shape(0); ++i)
              s.vertices.emplace_back(at(vertices, i, 0), at(vertices, i, 1), at(vertices, i, 2));
            for (size_t i = 0; i < triangles.shape(0); ++i) {
              std::array<int, 3> t{};
              for (int c = 0; c < 3; ++c) {
                const double v = at(triangles, i, static_cast<size_t>(c));
                if (!(v >= 0) || v >= static_cast<double>(s.vertices.size()) || v != std::floor(v))
                  throw Error("Shape.mesh: triangle " + std::to_string(i) +
                              " names a vertex out of range");
                t[static_cast<size_t>(c)] = static_cast<int>(v);
              }
              s.triangles.push_back(t);
            }
            return posed(s, pose, "Shape.mesh");
          },
          nb::arg("vertices"), nb::arg("triangles"), nb::arg("pose") = nb::none(),
          "Triangle mesh: vertices (n, 3) [m] and triangles (m, 3) of vertex indices. A closed "
          "mesh is a solid.")
      .def_static(
          "from_file",
          [](const std::string& path, double scale, nb::object pose) {
            Shape s;
            {
              nb::gil_scoped_release release;
              s = loadMesh(path, Eigen::Vector3d::Constant(scale));
            }
            return posed(s, pose, "Shape.from_file");
          },
          nb::arg("path"), nb::arg("scale") = 1.0, nb::arg("pose") = nb::none(),
          "A mesh read from an STL, OBJ or DAE file (assimp), in metres times `scale`.")
      .def_static(
          "occupancy",
          [](InArray points, double voxel_size, nb::object pose) {
            requireShape(points, "Shape.occupancy: points", {-1, 3});
            std::vector<Eigen::Vector3d> p;
            for (size_t i = 0; i < points.shape(0); ++i)
              p.emplace_back(at(points, i, 0), at(points, i, 1), at(points, i, 2));
            return occupancyFromPoints(p, voxel_size, poseFrom(pose, "Shape.occupancy"));
          },
          nb::arg("points"), nb::arg("voxel_size"), nb::arg("pose") = nb::none(),
          "Sensed occupancy: the cells of edge `voxel_size` [m] holding any of `points` (n, 3), "
          "in the shape frame; for MotionPlanner.integrate_scan. An obstacle shape only.")
      .def_prop_ro(
          "voxels",
          [](const Shape& s) {
            double* out = nullptr;
            OutArray a = newArray({s.voxels.size(), 3}, out);
            for (size_t i = 0; i < s.voxels.size(); ++i)
              for (int c = 0; c < 3; ++c) out[3 * i + static_cast<size_t>(c)] = s.voxels[i][c];
            return a;
          },
          "Occupancy: centres of the occupied cells (n, 3), shape frame.", nb::rv_policy::move)
      .def_prop_ro("kind", [](const Shape& s) { return std::string(toString(s.kind)); })
      .def_prop_ro(
          "pose", [](const Shape& s) { return poseArray(s.pose); }, nb::rv_policy::move)
      .def("__repr__",
           [](const Shape& s) { return std::string("<armplan.Shape ") + toString(s.kind) + ">"; });

  nb::class_<World>(m, "World", "Obstacles and hazard zones, each by a unique name.")
      .def(nb::init<>())
      .def(
          "add_obstacle",
          [](World& w, const std::string& name, const Shape& shape) {
            World next = w;
            next.obstacles.push_back({name, shape});
            validateNames(next);
            w = std::move(next);
          },
          nb::arg("name"), nb::arg("shape"))
      .def(
          "add_hazard",
          [](World& w, const std::string& name, const Shape& shape, double multiplier,
             bool forbidden) {
            if (!(multiplier >= 1.0) || !std::isfinite(multiplier))
              throw Error("World.add_hazard: multiplier must be finite and >= 1");
            World next = w;
            next.hazards.push_back({name, shape, multiplier, forbidden});
            validateNames(next);
            w = std::move(next);
          },
          nb::arg("name"), nb::arg("shape"), nb::arg("multiplier") = 2.0,
          nb::arg("forbidden") = false,
          "A zone whose crossing multiplies an edge's cost, or blocks it (forbidden).")
      .def_prop_ro("obstacles",
                   [](const World& w) {
                     std::vector<std::string> names;
                     for (const Obstacle& o : w.obstacles) names.push_back(o.name);
                     return names;
                   })
      .def_prop_ro("hazards",
                   [](const World& w) {
                     std::vector<std::string> names;
                     for (const HazardZone& z : w.hazards) names.push_back(z.name);
                     return names;
                   })
      .def(
          "obstacle",
          [](const World& w, const std::string& name) {
            const auto i = w.findObstacle(name);
            if (!i) throw Error("World.obstacle: no obstacle named '" + name + "'");
            return w.obstacles[*i].shape;
          },
          nb::arg("name"));
}

}  // namespace armplan::python
