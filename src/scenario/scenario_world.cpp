// The collision, obstacles and hazards sections of a scenario file, and the shapes they hold.
#include <algorithm>
#include <set>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/mesh_io.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/collision/point_cloud_io.hpp"
#include "sections.hpp"

namespace armplan::yaml {
namespace {

const std::vector<std::string> kShapeKeys = {
    "name",   "shape",    "xyz",       "rpy",  "size",  "radius",     "length", "polygon",
    "height", "vertices", "triangles", "file", "scale", "resolution", "points"};

}  // namespace

std::vector<Eigen::Vector3d> scanPoints(const Ctx& c, const MapNode& m) {
  if (m.has("file") == m.has("points"))
    c.fail(m.node(), m.path(), "give exactly one of file (.xyz, .ply) or points");
  std::vector<Eigen::Vector3d> points;
  if (m.has("file")) {
    try {
      points = loadPointCloud(c.path(string(c, m.get("file"), m.field("file"))));
    } catch (const Error& e) {
      c.fail(m.get("file"), m.field("file"), e.what());
    }
    return points;
  }
  const YAML::Node p = m.get("points");
  if (!p.IsSequence()) c.fail(p, m.field("points"), "expected a list of [x, y, z] points");
  for (size_t i = 0; i < p.size(); ++i)
    points.push_back(vec3(c, p[i], m.field("points") + "[" + std::to_string(i) + "]"));
  return points;
}

namespace {

/// Shape fields of an obstacle or zone mapping (keys checked by the caller); sensed shapes
/// (point_cloud, octomap) only where `sensed` (obstacles).
Shape shape(const Ctx& c, const MapNode& m, bool sensed = false) {
  Shape s;
  const std::string kind = string(c, m.required("shape"), m.field("shape"));
  if (kind == "box")
    s.kind = Shape::Kind::Box;
  else if (kind == "sphere")
    s.kind = Shape::Kind::Sphere;
  else if (kind == "cylinder")
    s.kind = Shape::Kind::Cylinder;
  else if (kind == "capsule")
    s.kind = Shape::Kind::Capsule;
  else if (kind == "prism")
    s.kind = Shape::Kind::Prism;
  else if (kind == "mesh")
    s.kind = Shape::Kind::Mesh;
  else if ((kind == "point_cloud" || kind == "octomap") && sensed)
    s.kind = Shape::Kind::Occupancy;
  else if (kind == "point_cloud" || kind == "octomap")
    c.fail(m.get("shape"), m.field("shape"),
           "'" + kind + "' is an obstacle shape (sensed occupancy), not one of a zone or the arm");
  else
    c.fail(m.get("shape"), m.field("shape"),
           "unknown shape '" + kind +
               "' (expected box, sphere, cylinder, capsule, prism, mesh, point_cloud or octomap)");
  s.pose = pose(c, m);
  auto need = [&](const char* key) { return m.required(key); };
  auto forbid = [&](std::initializer_list<const char*> keys) {
    for (const char* k : keys)
      if (m.has(k)) c.fail(m.get(k), m.field(k), "not used by shape '" + kind + "'");
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      s.size = vec3(c, need("size"), m.field("size"));
      for (int i = 0; i < 3; ++i)
        if (s.size[i] <= 0) c.fail(m.get("size"), m.field("size"), "every extent must be > 0");
      forbid({"radius", "length", "polygon", "height", "vertices", "triangles", "file", "scale",
              "resolution", "points"});
      break;
    case Shape::Kind::Sphere:
      s.radius = positiveNumber(c, need("radius"), m.field("radius"));
      forbid({"size", "length", "polygon", "height", "vertices", "triangles", "file", "scale",
              "resolution", "points"});
      break;
    case Shape::Kind::Cylinder:
    case Shape::Kind::Capsule:
      s.radius = positiveNumber(c, need("radius"), m.field("radius"));
      s.length = positiveNumber(c, need("length"), m.field("length"));
      forbid({"size", "polygon", "height", "vertices", "triangles", "file", "scale", "resolution",
              "points"});
      break;
    case Shape::Kind::Prism: {
      const YAML::Node poly = need("polygon");
      if (!poly.IsSequence() || poly.size() < 3)
        c.fail(poly, m.field("polygon"), "expected a list of at least 3 [x, y] points");
      for (size_t i = 0; i < poly.size(); ++i) {
        const auto p = numbers(c, poly[i], m.field("polygon") + "[" + std::to_string(i) + "]", 2);
        s.polygon.emplace_back(p[0], p[1]);
      }
      s.height = m.has("height") ? positiveNumber(c, m.get("height"), m.field("height")) : 1.0;
      forbid({"size", "radius", "length", "vertices", "triangles", "file", "scale", "resolution",
              "points"});
      break;
    }
    case Shape::Kind::Mesh: {
      forbid({"size", "radius", "length", "polygon", "height", "resolution", "points"});
      if (m.has("file")) {
        // A mesh file (STL, OBJ, DAE, ...) relative to the scenario file, scaled per axis.
        forbid({"vertices", "triangles"});
        Eigen::Vector3d scale = Eigen::Vector3d::Ones();
        if (m.has("scale")) {
          const YAML::Node sc = m.get("scale");
          scale = sc.IsSequence()
                      ? vec3(c, sc, m.field("scale"))
                      : Eigen::Vector3d::Constant(positiveNumber(c, sc, m.field("scale")));
          if ((scale.array() <= 0.0).any())
            c.fail(sc, m.field("scale"), "every factor must be > 0");
        }
        const Eigen::Isometry3d placed = s.pose;
        try {
          s = loadMesh(c.path(string(c, m.get("file"), m.field("file"))), scale);
        } catch (const Error& e) {
          c.fail(m.get("file"), m.field("file"), e.what());
        }
        s.pose = placed;
        break;
      }
      if (m.has("scale")) c.fail(m.get("scale"), m.field("scale"), "only used with file");
      const YAML::Node v = need("vertices"), t = need("triangles");
      if (!v.IsSequence() || !t.IsSequence())
        c.fail(m.node(), m.path(), "mesh vertices and triangles must be lists");
      for (size_t i = 0; i < v.size(); ++i)
        s.vertices.push_back(vec3(c, v[i], m.field("vertices") + "[" + std::to_string(i) + "]"));
      for (size_t i = 0; i < t.size(); ++i) {
        const std::string f = m.field("triangles") + "[" + std::to_string(i) + "]";
        if (!t[i].IsSequence() || t[i].size() != 3) c.fail(t[i], f, "expected 3 vertex indices");
        std::array<int, 3> tri{};
        for (size_t k = 0; k < 3; ++k)
          tri[k] = static_cast<int>(
              integer(c, t[i][k], f, 0, static_cast<long long>(s.vertices.size()) - 1));
        s.triangles.push_back(tri);
      }
      break;
    }
    case Shape::Kind::Occupancy: {
      // Sensed occupancy: a point cloud voxelized at `resolution`, or an OctoMap file's cells,
      // placed by xyz/rpy.
      forbid({"size", "radius", "length", "polygon", "height", "vertices", "triangles", "scale"});
      const Eigen::Isometry3d placed = s.pose;
      if (kind == "octomap") {
        forbid({"resolution", "points"});
        try {
          s = loadOctomap(c.path(string(c, need("file"), m.field("file"))));
        } catch (const Error& e) {
          c.fail(m.get("file"), m.field("file"), e.what());
        }
      } else {
        const double res = positiveNumber(c, need("resolution"), m.field("resolution"));
        const std::vector<Eigen::Vector3d> points = scanPoints(c, m);
        try {
          s = occupancyFromPoints(points, res);
        } catch (const Error& e) {
          c.fail(m.get(m.has("file") ? "file" : "points"), m.path(), e.what());
        }
      }
      s.pose = placed;
      break;
    }
  }
  try {
    validateShape(s, m.path());
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(m.path() + ": ", 0) == 0) what.erase(0, m.path().size() + 2);  // c.fail adds it
    c.fail(m.node(), m.path(), what);
  }
  return s;
}

}  // namespace

Obstacle obstacle(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const MapNode m(c, n, field, kShapeKeys);
  Obstacle o;
  o.name = string(c, m.required("name"), m.field("name"));
  o.shape = shape(c, m, true);
  return o;
}

std::vector<Shape> carriedShapes(const Ctx& c, const MapNode& m) {
  std::vector<std::string> keys(kShapeKeys.begin() + 1, kShapeKeys.end());  // no name
  std::vector<Shape> out;
  if (m.has("shape")) out.push_back(shape(c, MapNode(c, m.get("shape"), m.field("shape"), keys)));
  if (m.has("shapes")) {
    const YAML::Node list = m.get("shapes");
    if (!list.IsSequence() || list.size() == 0)
      c.fail(list, m.field("shapes"), "expected a non-empty list of shape mappings");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string f = m.field("shapes") + "[" + std::to_string(i) + "]";
      out.push_back(shape(c, MapNode(c, list[i], f, keys)));
    }
  }
  return out;
}

HazardZone hazard(const Ctx& c, const YAML::Node& n, const std::string& field) {
  std::vector<std::string> keys = kShapeKeys;
  keys.push_back("multiplier");
  keys.push_back("forbidden");
  const MapNode m(c, n, field, keys);
  HazardZone z;
  z.name = string(c, m.required("name"), m.field("name"));
  z.shape = shape(c, m);
  if (m.has("multiplier")) {
    z.multiplier = number(c, m.get("multiplier"), m.field("multiplier"));
    if (z.multiplier < 1.0) c.fail(m.get("multiplier"), m.field("multiplier"), "must be >= 1");
  }
  if (m.has("forbidden")) z.forbidden = boolean(c, m.get("forbidden"), m.field("forbidden"));
  return z;
}

std::set<std::string> worldSection(const Ctx& c, const MapNode& m, Scenario& s) {
  if (m.has("collision")) {
    const MapNode cm(c, m.get("collision"), "collision",
                     {"self_collision", "padding", "allowed_pairs"});
    if (cm.has("self_collision"))
      s.collision.self_collision = boolean(c, cm.get("self_collision"), "collision.self_collision");
    if (cm.has("padding"))
      s.collision.padding = nonNegativeNumber(c, cm.get("padding"), "collision.padding");
    if (cm.has("allowed_pairs")) {  // links by the joint that moves them (index or name), or base
      const YAML::Node ps = cm.get("allowed_pairs");
      if (!ps.IsSequence()) c.fail(ps, "collision.allowed_pairs", "expected a list of [a, b]");
      for (size_t i = 0; i < ps.size(); ++i) {
        const std::string f = "collision.allowed_pairs[" + std::to_string(i) + "]";
        if (!ps[i].IsSequence() || ps[i].size() != 2)
          c.fail(ps[i], f, "expected [a, b]: two links by their joint's index or name");
        auto link = [&](const YAML::Node& x) {
          if (x.IsScalar() && x.Scalar() == "base") return kBaseLink;
          return static_cast<int>(jointIndex(c, x, f, s.robot));
        };
        const int a = link(ps[i][0]), b = link(ps[i][1]);
        if (a == b) c.fail(ps[i], f, "a link cannot be allowed to touch itself");
        s.robot.allowed_collisions.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
  }
  std::set<std::string> names;
  if (m.has("obstacles")) {
    const YAML::Node os = m.get("obstacles");
    if (!os.IsSequence()) c.fail(os, "obstacles", "expected a list");
    for (size_t i = 0; i < os.size(); ++i) {
      const std::string f = "obstacles[" + std::to_string(i) + "]";
      s.world.obstacles.push_back(obstacle(c, os[i], f));
      if (!names.insert(s.world.obstacles.back().name).second)
        c.fail(os[i], f + ".name",
               "duplicate obstacle name '" + s.world.obstacles.back().name + "'");
    }
  }
  if (!s.robot.base_shapes.empty() && !s.world.obstacles.empty()) {
    // The robot's base is not an obstacle's place; a sensed map's cells on it are the
    // sensor's view of the base itself, and are left out.
    const RobotModel model(s.robot);
    for (size_t i = 0; i < s.world.obstacles.size(); ++i) {
      Obstacle& o = s.world.obstacles[i];
      if (o.shape.kind == Shape::Kind::Occupancy)
        o.shape = withoutBaseCells(model, std::move(o.shape));
      else if (overlapsBase(model, o.shape))
        c.fail(m.get("obstacles")[i], "obstacles[" + std::to_string(i) + "]",
               "obstacle '" + o.name +
                   "' overlaps the robot's base shapes (robot.base): an obstacle cannot be "
                   "inside the arm's own base");
    }
  }
  if (m.has("hazards")) {
    const YAML::Node hs = m.get("hazards");
    if (!hs.IsSequence()) c.fail(hs, "hazards", "expected a list");
    for (size_t i = 0; i < hs.size(); ++i)
      s.world.hazards.push_back(hazard(c, hs[i], "hazards[" + std::to_string(i) + "]"));
  }
  return names;
}

}  // namespace armplan::yaml
