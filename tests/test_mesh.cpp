// Mesh files: closed meshes are solid and open ones surfaces, mesh links collide like the
// primitives they describe, and load errors name the file.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/mesh_io.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
#include "random_robot.hpp"
#include "urdf_files.hpp"

using namespace armplan;
using namespace armplan::test;
using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

const char* kBoxStl = R"(solid box
facet normal 0 0 -1
 outer loop
  vertex -1 -1 -1
  vertex -1 1 -1
  vertex 1 1 -1
 endloop
endfacet
facet normal 0 0 -1
 outer loop
  vertex -1 -1 -1
  vertex 1 1 -1
  vertex 1 -1 -1
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex -1 -1 1
  vertex 1 -1 1
  vertex 1 1 1
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex -1 -1 1
  vertex 1 1 1
  vertex -1 1 1
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex -1 -1 -1
  vertex 1 -1 -1
  vertex 1 -1 1
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex -1 -1 -1
  vertex 1 -1 1
  vertex -1 -1 1
 endloop
endfacet
facet normal 0 1 0
 outer loop
  vertex -1 1 -1
  vertex 1 1 1
  vertex 1 1 -1
 endloop
endfacet
facet normal 0 1 0
 outer loop
  vertex -1 1 -1
  vertex -1 1 1
  vertex 1 1 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex -1 -1 -1
  vertex -1 -1 1
  vertex -1 1 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex -1 -1 -1
  vertex -1 1 1
  vertex -1 1 -1
 endloop
endfacet
facet normal 1 0 0
 outer loop
  vertex 1 -1 -1
  vertex 1 1 -1
  vertex 1 1 1
 endloop
endfacet
facet normal 1 0 0
 outer loop
  vertex 1 -1 -1
  vertex 1 1 1
  vertex 1 -1 1
 endloop
endfacet
endsolid box
)";

}  // namespace

TEST(Mesh, ClosedMeshesAreSolidAndOpenOnesAreSurfaces) {
  const std::string dir = tempDir();
  write(dir + "/box.stl", kBoxStl);
  // Scaled to 0.3 x 0.2 x 0.4 (the file is the cube [-1, 1]³).
  Shape mesh = loadMesh(dir + "/box.stl", Vector3d(0.15, 0.1, 0.2));
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(mesh.vertices.size(), 8u);  // identical vertices merged
  EXPECT_TRUE(isClosedMesh(mesh.vertices, mesh.triangles));
  EXPECT_NEAR(std::abs(windingNumber(mesh.vertices, mesh.triangles, Vector3d(0.1, 0, 0.1))), 1.0,
              1e-12);
  EXPECT_NEAR(windingNumber(mesh.vertices, mesh.triangles, Vector3d(0.2, 0, 0)), 0.0, 1e-12);
  Shape open = mesh;
  open.triangles.pop_back();
  EXPECT_FALSE(isClosedMesh(open.vertices, open.triangles));

  // A planar 2-link arm (capsules) in a world holding the box as a mesh, as a primitive and as
  // an open mesh: the mesh agrees with the box everywhere, the arm entirely inside included;
  // the open mesh, a surface, never reports the arm entirely inside.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const RobotModel arm(planarArm({0.08, 0.08}, {1, 1}, 0.01));
  int inside = 0, hits = 0, open_misses = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Isometry3d where = Eigen::Translation3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng)) *
                             Eigen::AngleAxisd(u(rng), Vector3d(u(rng), u(rng), 1).normalized());
    World boxed, meshed, opened;
    Obstacle o{"fixture", {}};
    o.shape.kind = Shape::Kind::Box;
    o.shape.size = Vector3d(0.3, 0.2, 0.4);
    o.shape.pose = where;
    boxed.obstacles.push_back(o);
    o.shape = mesh;
    o.shape.pose = where;
    meshed.obstacles.push_back(o);
    o.shape = open;
    o.shape.pose = where;
    opened.obstacles.push_back(o);
    const CollisionChecker a(arm, boxed), b(arm, meshed), c(arm, opened);
    CollisionWorkspace wa(a), wb(b), wc(c);
    for (int s = 0; s < 10; ++s) {
      const VectorXd q = test::randomVector(rng, 2, 3.0);
      const bool box = a.inCollision(wa, q);
      EXPECT_EQ(b.inCollision(wb, q), box) << trial;
      EXPECT_EQ(b.clearance(wb, q) == 0.0, box) << trial;
      hits += box;
      // Entirely inside: both capsule segments' ends inside the box.
      forwardKinematics(arm, wa.robot, q);
      bool all_in = true;
      for (int f = 0; f <= 2; ++f) {
        const Vector3d p = where.inverse() * wa.robot.o[static_cast<size_t>(f)];
        all_in =
            all_in && std::abs(p.x()) < 0.14 && std::abs(p.y()) < 0.09 && std::abs(p.z()) < 0.19;
      }
      inside += all_in;
      if (all_in) {
        EXPECT_TRUE(box);
        open_misses += !c.inCollision(wc, q);
      }
      if (c.inCollision(wc, q)) {
        EXPECT_TRUE(box);  // the surface is part of the solid
      }
    }
  }
  EXPECT_GT(inside, 20);  // the sweep covered the arm entirely inside the fixture
  EXPECT_GT(hits, 200);
  EXPECT_EQ(open_misses, inside);  // an open mesh is a surface only
}

// A link given by shapes (a mesh box) collides where the same box as a primitive link does.
TEST(Mesh, MeshLinksCollideLikeTheirPrimitives) {
  const std::string dir = tempDir();
  write(dir + "/box.stl", kBoxStl);
  const Shape mesh = loadMesh(dir + "/box.stl", Vector3d(0.05, 0.02, 0.02));
  RobotSpec prim = planarArm({0.3, 0.3}, {1, 1}, 0.02);
  RobotSpec meshed = prim;
  for (auto* s : {&prim, &meshed})
    for (JointSpec& j : s->joints) {
      Shape box;
      box.kind = Shape::Kind::Box;
      box.size = Vector3d(0.1, 0.04, 0.04);
      box.pose = Eigen::Translation3d(-0.15, 0, 0) * Isometry3d::Identity();
      j.geometry.kind = LinkGeometry::Kind::Shapes;
      Shape m = mesh;
      m.pose = box.pose;
      j.geometry.shapes = {s == &prim ? box : m};
    }
  World w;
  Obstacle o{"ball", {}};
  o.shape.kind = Shape::Kind::Sphere;
  o.shape.radius = 0.05;
  o.shape.pose = Eigen::Translation3d(0.3, 0.2, 0) * Isometry3d::Identity();
  w.obstacles.push_back(o);
  o.name = "tiny";
  o.shape.radius = 0.005;  // fits inside a link box
  o.shape.pose = Eigen::Translation3d(-0.15 + 0.3, 0.0, 0) * Isometry3d::Identity();
  w.obstacles.push_back(o);
  const CollisionChecker a(RobotModel(prim), w), b(RobotModel(meshed), w);
  CollisionWorkspace wa(a), wb(b);
  std::mt19937_64 rng(3);
  int hits = 0;
  for (int s = 0; s < 2000; ++s) {
    const VectorXd q = test::randomVector(rng, 2, 3.2);
    const bool hit = a.inCollision(wa, q);
    hits += hit;
    EXPECT_EQ(b.inCollision(wb, q), hit) << q.transpose();
  }
  EXPECT_GT(hits, 50);
  EXPECT_TRUE(a.inCollision(wa, VectorXd::Zero(2)));  // the tiny ball inside link 1's box
  EXPECT_TRUE(b.inCollision(wb, VectorXd::Zero(2)));
}

TEST(Mesh, LoadErrorsNameTheFile) {
  const std::string dir = tempDir();
  auto has = [](const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << msg << "\n  lacks: " << part;
  };
  has(expectError([&] { (void)loadMesh(dir + "/none.stl"); }), "none.stl': no such file");
  write(dir + "/bad.obj", "v 1 2\nf 1 2 3\n");
  has(expectError([&] { (void)loadMesh(dir + "/bad.obj"); }), "bad.obj'");
  write(dir + "/box.stl", kBoxStl);
  has(expectError([&] { (void)loadMesh(dir + "/box.stl", Vector3d(1, 0, 1)); }), "scale");
  has(expectError([&] { (void)loadMesh(dir); }), "no such file");
}
