// Collision world and checker: closed-form clearances, motion checks, self-collision, swept
// boxes, validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <tuple>
#include <type_traits>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "random_robot.hpp"

using namespace armplan;

namespace {

Obstacle box(const std::string& name, Eigen::Vector3d centre, Eigen::Vector3d size) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::Box;
  o.shape.pose = Eigen::Translation3d(centre) * Eigen::Isometry3d::Identity();
  o.shape.size = size;
  return o;
}

RobotModel twoLink() {
  return RobotModel(planarArm({1.0, 1.0}, {1.0, 1.0}, 0.05));
}

/// A triangular prism over (1.2, 0.5), (1.8, 0.5), (1.5, 1.0), 1 m high: twoLink's first link
/// at q = (atan2(0.6, 1.5), 0) passes through it.
Obstacle trianglePrism() {
  Obstacle tri;
  tri.name = "triangle";
  tri.shape.kind = Shape::Kind::Prism;
  tri.shape.polygon = {{1.2, 0.5}, {1.8, 0.5}, {1.5, 1.0}};
  tri.shape.height = 1.0;
  return tri;
}

}  // namespace

TEST(Collision, PlanarArmAgainstBoxClosedForm) {
  const RobotModel arm = twoLink();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(2);  // along +x, y ∈ [−0.05, 0.05]
  for (double gap : {0.3, 0.05, 0.01}) {
    World w;
    w.obstacles.push_back(box("b", {1.5, 0.05 + gap + 0.2, 0.0}, {0.2, 0.4, 1.0}));
    const CollisionChecker c(arm, w);
    CollisionWorkspace ws(c);
    EXPECT_TRUE(c.isValid(ws, q0)) << gap;
    EXPECT_NEAR(c.clearance(ws, q0), gap, 1e-6) << gap;
  }
  World w;
  w.obstacles.push_back(box("b", {1.5, 0.04 + 0.2, 0.0}, {0.2, 0.4, 1.0}));  // overlaps 0.01
  const CollisionChecker c(arm, w);
  CollisionWorkspace ws(c);
  EXPECT_TRUE(c.inCollision(ws, q0));
  EXPECT_EQ(c.firstObstacleHit(ws, q0), 0);
  EXPECT_EQ(c.clearance(ws, q0), 0.0);
  // Rotating the arm down by 0.3 rad clears it: the tip is at y = −2 sin 0.3.
  Eigen::VectorXd q = q0;
  q[0] = -0.3;
  EXPECT_TRUE(c.isValid(ws, q));
  // Joint limits are part of validity.
  q[0] = 4.0;
  EXPECT_FALSE(c.isValid(ws, q));
}

TEST(Collision, ThinWallIsCaughtByTheMotionCheck) {
  const RobotModel arm = twoLink();
  World w;
  w.obstacles.push_back(box("wall", {1.5, 0.0, 0.0}, {0.6, 0.01, 1.0}));
  const CollisionChecker c(arm, w);
  CollisionWorkspace ws(c);
  Eigen::VectorXd q0(2), q1(2);
  q0 << 0.5, 0.0;
  q1 << -0.5, 0.0;
  EXPECT_TRUE(c.isValid(ws, q0));
  EXPECT_TRUE(c.isValid(ws, q1));
  const MotionCheck m = c.checkMotion(ws, q0, q1, 0.05);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.samples, 21);
  EXPECT_LT(m.checked, m.samples);  // bisection order finds the midpoint hit early
  EXPECT_EQ(m.checked, 3);          // endpoints, then the midpoint (angle 0)
  // The same motion above the wall is free.
  q0 << 1.0, 0.0;
  q1 << 0.4, 0.3;
  EXPECT_TRUE(c.checkMotion(ws, q0, q1, 0.05).valid);
}

TEST(Collision, SelfCollisionOfAFoldedArm) {
  const RobotModel arm(planarArm({1.0, 1.0, 1.0, 1.0}, {1, 1, 1, 1}, 0.05));
  CheckerOptions self;
  self.self_collision = true;
  const CollisionChecker with(arm, {}, self), without(arm, {});
  CollisionWorkspace ws1(with), ws2(without);
  Eigen::VectorXd folded(4), straight = Eigen::VectorXd::Zero(4);
  folded << 0.0, 3.0, 3.0, 0.0;  // link 3 folds back over link 1
  EXPECT_TRUE(with.inCollision(ws1, folded));
  EXPECT_FALSE(without.inCollision(ws2, folded));
  EXPECT_FALSE(with.inCollision(ws1, straight));
}

TEST(Collision, PrismsConvexAndNonConvex) {
  const RobotModel arm = twoLink();
  World w;
  const Obstacle tri = trianglePrism();
  Obstacle ell;  // an L: the notch at x ∈ [-1.5,-0.5], y ∈ [0.5,1.5] is free
  ell.name = "ell";
  ell.shape.kind = Shape::Kind::Prism;
  ell.shape.polygon = {{-2.0, 0.0}, {-0.5, 0.0}, {-0.5, 0.5},
                       {-1.5, 0.5}, {-1.5, 1.5}, {-2.0, 1.5}};
  ell.shape.height = 1.0;
  w.obstacles = {tri, ell};
  const CollisionChecker c(arm, w);
  CollisionWorkspace ws(c);
  Eigen::VectorXd q(2);
  q << std::atan2(0.6, 1.5), 0.0;  // link through (1.5, 0.6): inside the triangle
  EXPECT_EQ(c.firstObstacleHit(ws, q), 0);
  q << 0.0, 0.0;
  EXPECT_EQ(c.firstObstacleHit(ws, q), -1);
  // Straight arm at 120°: over the bottom bar's end (y = 0.87 at x = −0.5), tip in the notch.
  q << 2.0 * M_PI / 3.0, 0.0;
  EXPECT_EQ(c.firstObstacleHit(ws, q), -1);
  q << M_PI - 0.2, 0.0;  // through the L's bottom bar
  EXPECT_EQ(c.firstObstacleHit(ws, q), 1);
}

TEST(Collision, WorkspacesBuiltConcurrentlyAllSeeEveryObstacle) {
  // Workspaces share the checker's geometries; building them on several threads at once (as
  // every parallel loop does on its first item) must leave each one seeing every obstacle.
  const RobotModel arm = twoLink();
  World w;
  w.obstacles = {trianglePrism()};
  const CollisionChecker c(arm, w);
  Eigen::VectorXd q(2);
  q << std::atan2(0.6, 1.5), 0.0;  // link through (1.5, 0.6): inside the triangle
  std::atomic<int> blind{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int k = 0; k < 3000; ++k) {
        CollisionWorkspace ws(c);
        if (c.firstObstacleHit(ws, q) != 0) ++blind;
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(blind.load(), 0) << "workspaces that missed the prism";
}

TEST(Collision, SweptBoxContainsTheLinksAlongTheMotion) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 40; ++trial) {
    RobotSpec spec = test::randomChain(rng, 2 + trial % 5, true, false);
    for (auto& j : spec.joints) {
      j.limits.lower = -3.0;
      j.limits.upper = 3.0;
      if (trial % 3 == 0) {
        j.geometry.kind = LinkGeometry::Kind::Box;
        j.geometry.box_size = Eigen::Vector3d(0.1, 0.05, 0.08);
        j.geometry.box_pose =
            Eigen::Translation3d(0.02, 0.0, -0.01) * Eigen::Isometry3d::Identity();
      }
    }
    const RobotModel arm(spec);
    const CollisionChecker c(arm, {});
    CollisionWorkspace ws(c);
    const Eigen::VectorXd q0 = test::randomVector(rng, arm.dof(), 1.5);
    const Eigen::VectorXd q1 = test::randomVector(rng, arm.dof(), 1.5);
    const MotionCheck m = c.checkMotion(ws, q0, q1, 0.1);
    ASSERT_TRUE(m.valid);
    for (int k = 0; k <= 400; ++k) {
      const Eigen::VectorXd q = q0 + (q1 - q0) * (k / 400.0);
      ASSERT_TRUE(m.swept.contains(c.linkAabb(ws, q), 1e-12)) << "trial " << trial << " k " << k;
    }
  }
}

// checkMotion skips the check points a clearance bound clears (links' boxes farther from every
// obstacle's box than the links move): its verdict must be the one of testing every point, on
// random chains (capsule, box and tool-shape links, prismatic joints), random worlds of boxes,
// spheres, capsules and meshes, and motions that start and end anywhere, endpoints tested or not.
TEST(Collision, BoundedMotionChecksEqualTestingEveryPoint) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0), f(0.0, 1.0);
  int valid = 0, invalid = 0, skipped = 0;
  for (int trial = 0; trial < 60; ++trial) {
    RobotSpec spec = trial % 2 ? test::randomChain(rng, 2 + trial % 5, true, false)
                               : test::randomPlacementChain(rng, 2 + trial % 5, true, false);
    for (auto& j : spec.joints) {
      j.limits.lower = -3.0;
      j.limits.upper = 3.0;
      if (j.type == JointType::Prismatic) {
        j.limits.lower = -0.3;
        j.limits.upper = 0.3;
      }
      if (trial % 3 == 0) {
        j.geometry.kind = LinkGeometry::Kind::Box;
        j.geometry.box_size = Eigen::Vector3d(0.1, 0.05, 0.08);
      }
    }
    if (trial % 4 == 1 && spec.joints.back().type == JointType::Revolute) {
      Shape tool;
      tool.kind = trial % 8 == 1 ? Shape::Kind::Cylinder : Shape::Kind::Box;
      tool.size = Eigen::Vector3d(0.1, 0.06, 0.12);
      tool.radius = 0.04;
      tool.length = 0.15;
      tool.pose =
          Eigen::Translation3d(0.05, 0.0, 0.05) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX());
      spec.tool_shapes.push_back(tool);
    }
    const RobotModel arm(spec);
    World w;
    const int obstacles = 1 + trial % 6;
    for (int k = 0; k < obstacles; ++k) {
      Obstacle o;
      o.name = "o" + std::to_string(k);
      o.shape.pose =
          Eigen::Translation3d(1.2 * u(rng), 1.2 * u(rng), 0.6 * u(rng)) *
          Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1.0).normalized());
      if (o.shape.pose.translation().norm() < 0.3)
        o.shape.pose.translation() *= 3.0;  // off the base
      switch (k % 4) {
        case 0:
          o.shape.kind = Shape::Kind::Box;
          o.shape.size =
              Eigen::Vector3d(0.02 + 0.3 * f(rng), 0.02 + 0.3 * f(rng), 0.02 + 0.3 * f(rng));
          break;
        case 1:  // small ones: motions that graze them
          o.shape.kind = Shape::Kind::Sphere;
          o.shape.radius = 0.01 + 0.05 * f(rng);
          break;
        case 2:
          o.shape.kind = Shape::Kind::Capsule;
          o.shape.radius = 0.05 + 0.1 * f(rng);
          o.shape.length = 0.1 + 0.4 * f(rng);
          break;
        default:
          o.shape.kind = Shape::Kind::Mesh;
          o.shape.vertices = {{0, 0, 0}, {0.3, 0, 0}, {0, 0.3, 0}, {0, 0, 0.3}};
          o.shape.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
          break;
      }
      w.obstacles.push_back(o);
    }
    const double pad = 0.01 * (trial % 3);
    const CollisionChecker c(arm, w, {false, pad});
    CollisionWorkspace ws(c);
    for (int m = 0; m < 60; ++m) {
      // Mostly motions between free configurations: what a roadmap's edges are.
      Eigen::VectorXd q0 = test::randomVector(rng, arm.dof(), 2.0);
      Eigen::VectorXd q1 = q0 + test::randomVector(rng, arm.dof(), 1.5);
      for (int a = 0; a < 50 && m % 5 != 0 && !(c.isValid(ws, q0) && c.isValid(ws, q1)); ++a) {
        q0 = test::randomVector(rng, arm.dof(), 2.0);
        q1 = q0 + test::randomVector(rng, arm.dof(), 1.5);
      }
      const double res = 0.02 + 0.05 * f(rng);
      const bool ends = m % 2 == 0;
      const MotionCheck got = c.checkMotion(ws, q0, q1, res, ends);
      const int segments = CollisionChecker::checkSegments(q1 - q0, res);
      bool truth = true;
      for (int s = ends ? 0 : 1; s <= (ends ? segments : segments - 1) && truth; ++s) {
        const Eigen::VectorXd q = q0 + (q1 - q0) * (static_cast<double>(s) / segments);
        truth = c.isValid(ws, q);
      }
      ASSERT_EQ(got.valid, truth) << "trial " << trial << " motion " << m;
      (truth ? valid : invalid) += 1;
      if (truth) skipped += got.samples - (ends ? 0 : 2) - got.checked;
    }
  }
  EXPECT_GT(valid, 600);
  EXPECT_GT(invalid, 600);
  EXPECT_GT(skipped, 10000);  // the bounds do clear points
}

TEST(Collision, InvalidWorldNamesTheObstacle) {
  const RobotModel arm = twoLink();
  World w;
  w.obstacles.push_back(box("shelf", {1, 1, 0}, {0.2, -0.1, 1.0}));
  try {
    const CollisionChecker c(arm, w);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shelf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("size"), std::string::npos) << e.what();
  }
  World bow;
  Obstacle o;
  o.name = "bowtie";
  o.shape.kind = Shape::Kind::Prism;
  o.shape.polygon = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  o.shape.height = 1.0;
  bow.obstacles.push_back(o);
  EXPECT_THROW(CollisionChecker(arm, bow), Error);
}

TEST(Collision, SphereClearanceAndMeshWall) {
  const RobotModel arm = twoLink();  // along +x at q = 0, radius 0.05
  World w;
  Obstacle ball;
  ball.name = "ball";
  ball.shape.kind = Shape::Kind::Sphere;
  ball.shape.radius = 0.2;
  ball.shape.pose = Eigen::Translation3d(1.0, 0.5, 0.0) * Eigen::Isometry3d::Identity();
  Obstacle pane;  // two triangles spanning x = 1.5, y ∈ [-1, -0.3], z ∈ [-1, 1]
  pane.name = "pane";
  pane.shape.kind = Shape::Kind::Mesh;
  pane.shape.vertices = {{1.5, -1.0, -1.0}, {1.5, -0.3, -1.0}, {1.5, -0.3, 1.0}, {1.5, -1.0, 1.0}};
  pane.shape.triangles = {{0, 1, 2}, {0, 2, 3}};
  w.obstacles = {ball, pane};
  const CollisionChecker c(arm, w);
  CollisionWorkspace ws(c);
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(2);
  EXPECT_NEAR(c.clearance(ws, q0), 0.5 - 0.2 - 0.05, 1e-6);
  Eigen::VectorXd q(2);
  q << -0.4, 0.0;  // the arm crosses the pane (x = 1.5 at y = -0.62)
  EXPECT_EQ(c.firstObstacleHit(ws, q), 1);
  q << std::atan2(0.5, 1.0), 0.0;  // straight through the ball's centre
  EXPECT_EQ(c.firstObstacleHit(ws, q), 0);
}

TEST(Collision, EarClippingTilesRandomSimplePolygons) {
  // Random star-shaped (simple, mostly non-convex) polygons of 3 to 2000 vertices, either
  // orientation, some with a third of the vertices on one circle: n − 2 triangles, each
  // counter-clockwise with positive area, on the polygon's vertices, whose areas sum to the
  // polygon's (shoelace).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = trial < 280 ? 3 + static_cast<int>(u(rng) * 60) : 500 + trial * 5;
    std::vector<Eigen::Vector2d> p;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * (k + 0.8 * u(rng)) / n;
      const double r = (trial % 5 == 0 && k % 3 == 1) ? 1.0 : 0.3 + u(rng);
      p.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    if (trial % 2) std::reverse(p.begin(), p.end());
    double area = 0.0;
    for (int k = 0; k < n; ++k)
      area += p[k].x() * p[(k + 1) % n].y() - p[(k + 1) % n].x() * p[k].y();
    area = std::abs(0.5 * area);
    const auto tris = triangulatePolygon(p);
    ASSERT_EQ(static_cast<int>(tris.size()), n - 2) << "trial " << trial;
    double sum = 0.0;
    for (const auto& t : tris) {
      for (int k : t) ASSERT_TRUE(k >= 0 && k < n);
      const Eigen::Vector2d &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
      const double twice = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      EXPECT_GT(twice, 0.0) << "trial " << trial;
      sum += 0.5 * twice;
    }
    EXPECT_NEAR(sum, area, 1e-9 * std::max(1.0, area)) << "trial " << trial;
    // The triangles tile the polygon: a random point is inside the polygon (crossing number)
    // exactly when it is inside one triangle, and never inside two.
    for (int m = 0; m < 200; ++m) {
      const Eigen::Vector2d q(2.6 * u(rng) - 1.3, 2.6 * u(rng) - 1.3);
      bool inside = false;
      for (int k = 0, j = n - 1; k < n; j = k++)
        if ((p[k].y() > q.y()) != (p[j].y() > q.y()) &&
            q.x() < (p[j].x() - p[k].x()) * (q.y() - p[k].y()) / (p[j].y() - p[k].y()) + p[k].x())
          inside = !inside;
      int covering = 0;
      for (const auto& t : tris) {
        auto side = [&](int i, int j) {
          const Eigen::Vector2d &a = p[t[i]], &b = p[t[j]];
          return (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
        };
        if (side(0, 1) > 0 && side(1, 2) > 0 && side(2, 0) > 0) ++covering;
      }
      EXPECT_EQ(covering, inside ? 1 : 0) << "trial " << trial << " point " << q.transpose();
    }
  }
}

namespace {

/// A closed box mesh of full extents `size` centred on the shape frame's origin.
Shape boxMesh(const Eigen::Vector3d& size) {
  Shape s;
  s.kind = Shape::Kind::Mesh;
  for (int k = 0; k < 8; ++k)
    s.vertices.emplace_back((k & 1 ? 0.5 : -0.5) * size.x(), (k & 2 ? 0.5 : -0.5) * size.y(),
                            (k & 4 ? 0.5 : -0.5) * size.z());
  // Outward-facing triangles of the six faces (vertex k has bits x, y, z).
  s.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return s;
}

/// A planar arm whose links are thin bars of the given kind (mesh box or rectangular prism)
/// along each link, 2 cm wide.
RobotModel barArm(const std::vector<double>& lengths, Shape::Kind kind) {
  RobotSpec spec = planarArm(lengths, std::vector<double>(lengths.size(), 1.0), 0.01);
  for (size_t i = 0; i < lengths.size(); ++i) {
    const double a = lengths[i];
    Shape bar;
    if (kind == Shape::Kind::Mesh) {
      bar = boxMesh({a, 0.02, 0.02});
    } else {
      bar.kind = Shape::Kind::Prism;
      bar.polygon = {{-0.5 * a, -0.01}, {0.5 * a, -0.01}, {0.5 * a, 0.01}, {-0.5 * a, 0.01}};
      bar.height = 0.02;
    }
    bar.pose = Eigen::Translation3d(-0.5 * a, 0.0, 0.0) * Eigen::Isometry3d::Identity();
    spec.joints[i].geometry.kind = LinkGeometry::Kind::Shapes;
    spec.joints[i].geometry.shapes = {bar};
  }
  return RobotModel(spec);
}

}  // namespace

TEST(Collision, PaddedMeshAndPrismLinksCatchWhatPassesBetweenCheckPoints) {
  // A 2 cm obstacle corner at 0.1 rad, on the outer link's path: the motion 0 → 0.2 rad checked
  // at resolution 0.2 tests its two ends only, where the bar is 11 cm clear of it. With the
  // roadmap's motion padding the check must still catch it, whatever the link shape.
  for (const Shape::Kind kind : {Shape::Kind::Mesh, Shape::Kind::Prism}) {
    const RobotModel arm = barArm({1.0, 0.3}, kind);
    World w;
    w.obstacles.push_back(
        box("corner", {1.15 * std::cos(0.1), 1.15 * std::sin(0.1), 0.0}, {0.02, 0.02, 0.02}));
    const CollisionChecker bare(arm, w);
    CollisionWorkspace ws(bare);
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(2), q1(2);
    q1 << 0.2, 0.0;
    const double res = 0.2;
    EXPECT_TRUE(bare.checkMotion(ws, q0, q1, res).valid);         // the ends are clear
    EXPECT_FALSE(bare.checkMotion(ws, q0, q1, res / 100).valid);  // the motion is not
    PrmParams p;
    p.resolution = res;
    const auto padded = makeRoadmapChecker(bare, p);
    const double pad = padded->options().padding;
    ASSERT_GT(pad, 0.12);
    CollisionWorkspace pws(*padded);
    EXPECT_FALSE(padded->checkMotion(pws, q0, q1, res).valid);
    // The padded bar's clearance is the bare bar's less the padding, and its boxes grow by it.
    Eigen::VectorXd far(2);
    far << 1.2, 0.0;
    EXPECT_NEAR(padded->clearance(pws, far), bare.clearance(ws, far) - pad, 1e-6);
    const Aabb a = bare.linkAabb(ws, far), b = padded->linkAabb(pws, far);
    EXPECT_NEAR((b.upper - a.upper).minCoeff(), pad, 1e-9);
    EXPECT_NEAR((a.lower - b.lower).minCoeff(), pad, 1e-9);
  }
}

TEST(Collision, PaddedMeshAndPrismLinksAreConservativeOnRandomMotions) {
  // Seeded sweep: random motions of a three-bar arm among random small boxes. Whenever a dense
  // check of the bare arm finds a contact, the padded check at the coarse resolution does too.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Shape::Kind kind : {Shape::Kind::Mesh, Shape::Kind::Prism}) {
    const RobotModel arm = barArm({0.5, 0.4, 0.3}, kind);
    World w;
    for (int k = 0; k < 12; ++k)
      w.obstacles.push_back(box("b" + std::to_string(k), {1.1 * u(rng), 1.1 * u(rng), 0.0},
                                {0.01 + 0.02 * (u(rng) + 1), 0.01 + 0.02 * (u(rng) + 1), 0.05}));
    const CollisionChecker bare(arm, w);
    PrmParams p;
    p.resolution = 0.25;
    const auto padded = makeRoadmapChecker(bare, p);
    CollisionWorkspace ws(bare), pws(*padded);
    int hits = 0, missed_by_bare = 0;
    for (int trial = 0; trial < 1500; ++trial) {
      const Eigen::VectorXd q0 = test::randomVector(rng, 3, 3.1);
      const Eigen::VectorXd q1 = q0 + test::randomVector(rng, 3, 0.4);
      if (bare.inCollision(ws, q0) || bare.inCollision(ws, q1)) continue;
      if (bare.checkMotion(ws, q0, q1, p.resolution / 30).valid) continue;
      ++hits;
      missed_by_bare += bare.checkMotion(ws, q0, q1, p.resolution).valid;
      EXPECT_FALSE(padded->checkMotion(pws, q0, q1, p.resolution).valid)
          << "trial " << trial << ": " << q0.transpose() << " -> " << q1.transpose();
    }
    EXPECT_GT(hits, 30);
    EXPECT_GT(missed_by_bare, 5);  // the sweep does reach contacts between check points
  }
}

namespace {

template <class T>
void perturb(T& f) {
  using U = std::remove_cvref_t<T>;
  if constexpr (std::is_same_v<U, Shape::Kind>)
    f = f == Shape::Kind::Box ? Shape::Kind::Sphere : Shape::Kind::Box;
  else if constexpr (std::is_same_v<U, Eigen::Isometry3d>)
    f.translation().x() += 0.5;
  else if constexpr (std::is_same_v<U, double>)
    f += 0.25;
  else if constexpr (std::is_same_v<U, Eigen::Vector3d>)
    f.x() += 0.25;
  else
    f.emplace_back();
}

}  // namespace

TEST(Shape, EqualityAndTheSetupHashSeeEveryField) {
  // forEachShapeField lists every member of Shape (their byte ranges tile the struct up to
  // padding), and changing any listed field makes the shapes unequal and the setup hash differ.
  Shape s;
  const char* base = reinterpret_cast<const char*>(&s);
  std::vector<std::tuple<size_t, size_t, size_t>> ranges;
  forEachShapeField(s, [&](const auto& f) {
    ranges.emplace_back(static_cast<size_t>(reinterpret_cast<const char*>(&f) - base), sizeof(f),
                        alignof(std::remove_cvref_t<decltype(f)>));
  });
  std::sort(ranges.begin(), ranges.end());
  size_t end = 0;
  for (const auto& [offset, size, align] : ranges) {
    EXPECT_LT(offset - end, align) << "bytes " << end << " to " << offset << " of Shape";
    end = offset + size;
  }
  EXPECT_LT(sizeof(Shape) - end, alignof(Shape));
  const RobotModel arm = twoLink();
  World w;
  w.obstacles.push_back(box("b", {1.0, 1.0, 0.0}, {0.2, 0.2, 0.2}));
  const std::uint64_t h0 = setupHash(arm, w, PrmParams{}, nullptr);
  int fields = 0;
  for (int k = 0;; ++k) {
    World changed = w;
    int i = 0;
    forEachShapeField(changed.obstacles[0].shape, [&](auto& f) {
      if (i++ == k) perturb(f);
    });
    if (k >= i) break;
    ++fields;
    EXPECT_FALSE(changed.obstacles[0].shape == w.obstacles[0].shape) << "field " << k;
    EXPECT_NE(setupHash(arm, changed, PrmParams{}, nullptr), h0) << "field " << k;
  }
  EXPECT_EQ(fields, 11);
  EXPECT_TRUE(w.obstacles[0].shape == Shape(w.obstacles[0].shape));
}

namespace {
/// The arms of the motion-bound sweeps: trial < 50 a random revolute chain of 2 + trial % 6
/// capsule links, some turned into a sphere shape posed in the link frame; else the PUMA 560.
RobotSpec boundsTestArm(std::mt19937_64& rng, int trial) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  RobotSpec spec = trial < 50 ? test::randomChain(rng, 2 + trial % 6, false, false) : puma560();
  for (JointSpec& j : spec.joints)
    if (trial < 50 && unit(rng) < 0.3) {
      Shape s;
      s.kind = Shape::Kind::Sphere;
      s.radius = 0.05 + 0.1 * unit(rng);
      s.pose = Eigen::Translation3d(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)) *
               Eigen::Isometry3d::Identity();
      j.geometry.kind = LinkGeometry::Kind::Shapes;
      j.geometry.shapes = {s};
    }
  return spec;
}
/// Their checker options: 2 cm padding, the base free to overlap.
CheckerOptions boundsTestOptions() {
  CheckerOptions options;
  options.padding = 0.02;
  options.refuse_base_overlap = false;
  return options;
}
}  // namespace

TEST(Collision, ThirdOrderLinkMotionBoundsHoldOnRandomMotions) {
  // Seeded sweep as above: a capsule link's segment points and a shape link's padded surface
  // points, fixed in their link frames and moved along q + s·δq, never leave
  // rate·|s| + accel·s²/2 + jerk·|s|³/6. For small s the bound follows the points' true speed
  // (a wrong rate or acceleration shows), and over a few intervals it is well below the
  // second-order bound.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  double third_over_second = 0.0, tight = 0.0, jerk_use = 0.0;
  int ratios = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const RobotModel model(boundsTestArm(rng, trial));
    const CheckerOptions options = boundsTestOptions();
    const CollisionChecker checker(model, World{}, options);
    const int dof = model.dof();
    const Eigen::VectorXd q = test::randomVector(rng, dof, 3.0);
    const Eigen::VectorXd dq = test::randomVector(rng, dof, 0.05);
    const auto un = static_cast<size_t>(dof);
    std::vector<double> rate(un), accel(un), jerk(un), rate2(un), curvature(un);
    ASSERT_TRUE(checker.linkMotionJerk(dq, jerk));
    ASSERT_TRUE(checker.linkMotionCurvature(dq, curvature));
    Workspace at(model), moved(model);
    forwardKinematics(model, at, q);
    checker.linkMotionTaylor(at, dq, rate, accel);
    checker.linkMotionRates(at, dq, rate2);
    auto bound = [&](size_t i, double s) {
      const double a = std::abs(s);
      return ((jerk[i] * a / 6.0 + 0.5 * accel[i]) * a + rate[i]) * a;
    };
    for (int i = 0; i < dof; ++i) {
      const auto ui = static_cast<size_t>(i);
      const LinkGeometry& g = model.linkGeometry(i);
      const Eigen::Isometry3d frame = framePose(at, i + 1);
      std::vector<Eigen::Vector3d> local;  // in link i's frame (frame i + 1)
      for (int k = 0; k < 12; ++k) {
        const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        if (g.kind == LinkGeometry::Kind::Capsule)
          local.push_back(frame.inverse() * (at.o[ui] + (k / 11.0) * (at.o[ui + 1] - at.o[ui])));
        for (const Shape& s : g.shapes)
          local.push_back(s.pose.translation() + (s.radius + options.padding) * dir);
      }
      double fastest = 0.0;  // the points' largest displacement for a small step
      for (const double s : {-20.0, -3.0, -1.0, 1e-4, 0.5, 1.0, 2.0, 7.0, 40.0}) {
        forwardKinematics(model, moved, q + s * dq);
        const Eigen::Isometry3d frame_s = framePose(moved, i + 1);
        for (const Eigen::Vector3d& p : local) {
          const double d = (frame_s * p - frame * p).norm();
          EXPECT_LE(d, bound(ui, s) + 1e-12)
              << "trial " << trial << ", link " << i << ", s = " << s;
          if (s == 1e-4) fastest = std::max(fastest, d / s);
        }
      }
      // Link i's frame point p (in the frame at q) along the motion, and its derivatives in s
      // by central differences.
      auto place = [&](const Eigen::Vector3d& p, double s) {
        forwardKinematics(model, moved, q + s * dq);
        return Eigen::Vector3d(framePose(moved, i + 1) * p);
      };
      const double h = 0.05;
      auto second = [&](const Eigen::Vector3d& p, double s) {
        return ((place(p, s + h) - 2.0 * place(p, s) + place(p, s - h)) / (h * h)).norm();
      };
      auto third = [&](const Eigen::Vector3d& p, double s) {
        return ((place(p, s + 2 * h) - 2.0 * place(p, s + h) + 2.0 * place(p, s - h) -
                 place(p, s - 2 * h)) /
                (2.0 * h * h * h))
            .norm();
      };
      if (g.kind == LinkGeometry::Kind::Capsule && rate[ui] > 1e-9) {
        // The segment's ends are among the points: the rate and the acceleration are theirs.
        EXPECT_NEAR(fastest, rate[ui], 1e-3 * rate[ui] + 1e-9) << "trial " << trial;
        tight += fastest / rate[ui];
        const Eigen::Vector3d ends[2] = {frame.inverse() * at.o[ui],
                                         frame.inverse() * at.o[ui + 1]};
        EXPECT_NEAR(std::max(second(ends[0], 0.0), second(ends[1], 0.0)), accel[ui],
                    1e-3 * accel[ui] + 1e-7)
            << "trial " << trial << ", link " << i;
      }
      for (const Eigen::Vector3d& p : local) {  // the third derivative anywhere on the motion
        const double s = 40.0 * u(rng);
        const double d3 = third(p, s);
        EXPECT_LE(d3, jerk[ui] * (1.0 + 1e-3) + 1e-9) << "trial " << trial << ", link " << i;
        jerk_use = std::max(jerk_use, d3 / jerk[ui]);
      }
      const double s = 7.0;
      third_over_second += bound(ui, s) / ((rate2[ui] + 0.5 * curvature[ui] * s) * s);
      ++ratios;
    }
  }
  EXPECT_LT(third_over_second / ratios, 0.8);  // the point of the third-order bound
  EXPECT_GT(tight, 100.0);                     // capsule links were measured
  EXPECT_GT(jerk_use, 0.3);                    // the jerk bound is not vacuous
  // The cubic's steps: a lower bound on its crossing of the slack, within 1 % of it.
  for (int k = 0; k < 2000; ++k) {
    const double slack = 1e-3 + unit(rng), r = unit(rng) < 0.1 ? 0.0 : unit(rng);
    const double a = unit(rng) < 0.1 ? 0.0 : unit(rng), j = unit(rng) < 0.1 ? 0.0 : unit(rng);
    const double steps = CollisionChecker::stepsWithinCubic(slack, r, a, j);
    if (r == 0.0 && a == 0.0 && j == 0.0) {
      EXPECT_TRUE(std::isinf(steps));
      continue;
    }
    auto g = [&](double x) { return ((j * x / 6.0 + 0.5 * a) * x + r) * x; };
    EXPECT_LE(g(steps), slack * (1.0 + 1e-12)) << k;
    EXPECT_GT(g(steps * 1.01), slack) << k;
  }
  EXPECT_EQ(CollisionChecker::stepsWithinCubic(0.0, 1.0, 1.0, 1.0), 0.0);
  EXPECT_EQ(CollisionChecker::stepsWithinCubic(-1.0, 1.0, 1.0, 1.0), 0.0);
  const CollisionChecker prismatic(RobotModel(test::randomChain(rng, 12, true, false)), World{});
  std::vector<double> c(12, -1.0);
  bool revolute = true;
  for (int j = 0; j < 12; ++j)
    revolute = revolute && prismatic.model().joint(j).type == JointType::Revolute;
  EXPECT_EQ(prismatic.linkMotionJerk(Eigen::VectorXd::Constant(12, 0.01), c), revolute);
}

TEST(Collision, SecondOrderLinkMotionBoundsHoldOnRandomMotions) {
  // Seeded sweep over random revolute chains (capsule links, some with sphere shapes posed in
  // the link frame) and the PUMA 560: points on the padded links' surfaces, fixed in their link
  // frames, moved along q + s·δq, never leave rate·|s| + curvature·s²/2; over one interval the
  // bound is well below the first-order one.
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  double ratio_sum = 0.0;
  int ratios = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const RobotModel model(boundsTestArm(rng, trial));
    const CheckerOptions options = boundsTestOptions();
    const CollisionChecker checker(model, World{}, options);
    const int dof = model.dof();
    const Eigen::VectorXd q = test::randomVector(rng, dof, 3.0);
    const Eigen::VectorXd dq = test::randomVector(rng, dof, 0.05);
    std::vector<double> rate(static_cast<size_t>(dof)), curvature(rate.size()), step(rate.size());
    ASSERT_TRUE(checker.linkMotionCurvature(dq, curvature));
    Workspace at(model), moved(model);
    forwardKinematics(model, at, q);
    checker.linkMotionRates(at, dq, rate);
    checker.linkMotionBounds(dq, step);
    for (int i = 0; i < dof; ++i) {
      const auto ui = static_cast<size_t>(i);
      ratio_sum += (rate[ui] + 0.5 * curvature[ui]) / step[ui];
      ++ratios;
      // Surface points in link i's frame (frame i + 1): on the capsule from o_i to o_{i+1},
      // or on its shapes, each pushed out by the padding.
      const LinkGeometry& g = model.linkGeometry(i);
      const Eigen::Isometry3d frame = framePose(at, i + 1);
      std::vector<Eigen::Vector3d> local;
      for (int k = 0; k < 12; ++k) {
        const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        if (g.kind == LinkGeometry::Kind::Capsule) {
          const Eigen::Vector3d c = at.o[ui] + unit(rng) * (at.o[ui + 1] - at.o[ui]);
          local.push_back(frame.inverse() * (c + (g.radius + options.padding) * dir));
        }
        for (const Shape& s : g.shapes)
          local.push_back(s.pose.translation() + (s.radius + options.padding) * dir);
      }
      for (const double s : {-20.0, -3.0, -1.0, 0.5, 1.0, 2.0, 7.0, 40.0}) {
        forwardKinematics(model, moved, q + s * dq);
        const Eigen::Isometry3d frame_s = framePose(moved, i + 1);
        const double bound = (rate[ui] + 0.5 * curvature[ui] * std::abs(s)) * std::abs(s);
        for (const Eigen::Vector3d& p : local)
          EXPECT_LE((frame_s * p - frame * p).norm(), bound + 1e-12)
              << "trial " << trial << ", link " << i << ", s = " << s;
      }
    }
  }
  EXPECT_LT(ratio_sum / ratios, 0.7);  // the point of the second-order bound
  const CollisionChecker prismatic(RobotModel(test::randomChain(rng, 12, true, false)), World{});
  std::vector<double> c(12, -1.0);
  const bool revolute = [&] {
    for (int j = 0; j < 12; ++j)
      if (prismatic.model().joint(j).type == JointType::Prismatic) return false;
    return true;
  }();
  EXPECT_EQ(prismatic.linkMotionCurvature(Eigen::VectorXd::Constant(12, 0.01), c), revolute);
}
