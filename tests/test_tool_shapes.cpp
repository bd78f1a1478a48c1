// Tool and payload collision shapes: they join the last link's geometry, the last link keeps its
// own capsule when it gets them, and the planner keeps the payload clear of the PUMA 560 cell.
#include <gtest/gtest.h>

#include <random>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "random_robot.hpp"

using namespace armplan;
using namespace armplan::test;

namespace {

/// A sphere of radius r at p.
Obstacle ball(const std::string& name, const Eigen::Vector3d& p, double r) {
  Obstacle o{name, {}};
  o.shape.kind = Shape::Kind::Sphere;
  o.shape.radius = r;
  o.shape.pose.translation() = p;
  return o;
}

}  // namespace

// A capsule last link given a tool shape becomes Shapes: its capsule plus the tool's. With a tiny
// sphere inside the capsule (at frame n's origin) as the tool, the two models must collide with
// exactly the same obstacles: spheres placed on, near and off the last link, on random DH and
// placement chains.
TEST(ToolShapes, ACapsuleLastLinkKeepsItsCapsule) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0), f(0.0, 1.0);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 5;
    RobotSpec spec = trial % 2 ? randomPlacementChain(rng, n, false) : randomChain(rng, n, false);
    spec.tool =
        Eigen::Translation3d(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)) *
        Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
    const RobotModel plain(spec);
    ASSERT_EQ(plain.linkGeometry(n - 1).kind, LinkGeometry::Kind::Capsule);
    Shape inside;
    inside.kind = Shape::Kind::Sphere;
    inside.radius = 1e-4;
    inside.pose = spec.tool.inverse();  // at frame n's origin, the capsule's end
    spec.tool_shapes = {inside};
    const RobotModel tooled(spec);
    ASSERT_EQ(tooled.linkGeometry(n - 1).kind, LinkGeometry::Kind::Shapes);
    ASSERT_EQ(tooled.linkGeometry(n - 1).shapes.size(), 2u);
    Workspace ws(plain);
    for (int k = 0; k < 25; ++k) {
      Eigen::VectorXd q(n);
      for (int j = 0; j < n; ++j) q[j] = 3.0 * u(rng);
      forwardKinematics(plain, ws, q);
      const Eigen::Vector3d a = ws.o[static_cast<size_t>(n - 1)], b = ws.o[static_cast<size_t>(n)];
      const double r = plain.linkGeometry(n - 1).radius;
      // A sphere whose surface is within ±r/2 of the capsule's surface, off a random point.
      const Eigen::Vector3d on = a + f(rng) * (b - a);
      const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const double rb = 0.02 + 0.05 * f(rng);
      World w;
      w.obstacles.push_back(ball("near", on + (r + rb + r * u(rng) * 0.5) * dir, rb));
      const CollisionChecker cp(plain, w), ct(tooled, w);
      CollisionWorkspace wp(cp), wt(ct);
      const bool hit = cp.inCollision(wp, q);
      EXPECT_EQ(hit, ct.inCollision(wt, q)) << "trial " << trial << " sample " << k;
      (hit ? hits : misses)++;
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 100);
}

TEST(ToolShapes, BadShapesAndPrismaticCapsulesAreRefused) {
  std::mt19937_64 rng(5);
  RobotSpec spec = randomChain(rng, 3, false);
  Shape bad;
  bad.kind = Shape::Kind::Box;
  bad.size = Eigen::Vector3d(0.1, -0.1, 0.1);
  spec.payload.shapes = {bad};
  EXPECT_THROW((void)RobotModel(spec), Error);
  spec.payload.shapes.clear();
  Shape good;
  good.kind = Shape::Kind::Sphere;
  good.radius = 0.05;
  spec.tool_shapes = {good};
  spec.joints.back().type = JointType::Prismatic;
  spec.joints.back().limits = {0.0, 0.3, 1.0, 2.0, std::nullopt};
  try {
    (void)RobotModel(spec);
    FAIL() << "a prismatic last joint with a capsule link and a tool shape was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("revolute"), std::string::npos) << e.what();
  }
}

// A planar two-link arm swings from q1 = -1.2 to 1.2 with its 25 cm payload box sticking out
// beyond the tip; a ball sits where only the payload passes. Planned without the payload's
// shape, the route carries the payload through the ball; with it, the planner finds a route
// that is free for the arm and its payload.
TEST(ToolShapes, OnlyThePayloadWouldHitAndThePlannerGoesAround) {
  RobotSpec spec;
  spec.name = "planar-2r";
  spec.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  for (int i = 0; i < 2; ++i) {
    JointSpec j;
    j.a = 0.5;
    j.mass = 1.0;
    j.geometry.radius = 0.03;
    spec.joints.push_back(j);
  }
  Shape box;
  box.kind = Shape::Kind::Box;
  box.size = Eigen::Vector3d(0.25, 0.06, 0.06);
  box.pose.translation() = Eigen::Vector3d(0.125, 0.0, 0.0);  // beyond the tip, along link 2
  World world;
  world.obstacles.push_back(ball("ball", Eigen::Vector3d(1.15, 0.0, 0.0), 0.04));
  const Eigen::Vector2d start(-1.2, 0.0), goal(1.2, 0.0);
  MotionPlannerOptions o;
  o.roadmap.nodes = 400;
  o.roadmap.k = 10;
  o.roadmap.seed = 3;
  o.costs = {0.0, 1.0, 0.0};
  const auto route = [&](const RobotSpec& s) {
    MotionPlanner p(RobotModel(s), nullptr, world, start, goal, o);
    std::vector<NodeId> path;
    EXPECT_EQ(p.plan(path), PlanStatus::Found);
    std::vector<Eigen::VectorXd> qs;
    for (NodeId u : path) qs.push_back(p.roadmap().configs.col(u));
    return qs;
  };
  const std::vector<Eigen::VectorXd> bare = route(spec);
  RobotSpec loaded_spec = spec;
  loaded_spec.payload.mass = 0.5;
  loaded_spec.payload.shapes = {box};
  const std::vector<Eigen::VectorXd> boxed = route(loaded_spec);
  const RobotModel arm(spec), loaded(loaded_spec);
  const CollisionChecker arm_only(arm, world), with_load(loaded, world);
  CollisionWorkspace wa(arm_only), wl(with_load);
  auto free = [](const CollisionChecker& c, CollisionWorkspace& ws,
                 const std::vector<Eigen::VectorXd>& r) {
    for (size_t k = 0; k + 1 < r.size(); ++k)
      if (!c.checkMotion(ws, r[k], r[k + 1], 0.005).valid) return false;
    return true;
  };
  ASSERT_GE(bare.size(), 2u);
  ASSERT_GE(boxed.size(), 2u);
  EXPECT_TRUE(free(arm_only, wa, bare));
  EXPECT_FALSE(free(with_load, wl, bare)) << "the bare arm's route should carry the payload "
                                             "through the ball";
  EXPECT_TRUE(free(with_load, wl, boxed));
}

// The shipped PUMA 560 cell carries its 2 kg payload as a box: the planned route is free for the
// arm with the box (the scenario suite checks the executed motion densely against the world).
TEST(ToolShapes, ThePumaCellPlansWithItsPayloadBox) {
  const Scenario s = loadScenario(ARMPLAN_SCENARIO_DIR "/puma560_cell.yaml");
  ASSERT_EQ(s.robot.payload.shapes.size(), 1u);
  auto p = makeMotionPlanner(s);
  std::vector<NodeId> path;
  ASSERT_EQ(p->plan(path), PlanStatus::Found);
  const RobotModel loaded(s.robot);
  ASSERT_EQ(loaded.linkGeometry(5).kind, LinkGeometry::Kind::Shapes);
  const CollisionChecker c(loaded, s.world);
  CollisionWorkspace ws(c);
  for (size_t k = 0; k + 1 < path.size(); ++k)
    EXPECT_TRUE(c.checkMotion(ws, p->roadmap().configs.col(path[k]),
                              p->roadmap().configs.col(path[k + 1]), 0.005)
                    .valid);
}

namespace {

/// Points on the surface of `s` (posed in the world by `pose`), for boxes, spheres, capsules
/// and cylinders: a grid of directions or face points, `k` per parameter.
void surfacePoints(const Shape& s, const Eigen::Isometry3d& pose, int k,
                   std::vector<Eigen::Vector3d>& out) {
  for (int a = 0; a <= k; ++a)
    for (int b = 0; b <= k; ++b) {
      const double u = static_cast<double>(a) / k, v = static_cast<double>(b) / k;
      const double th = M_PI * u, ph = 2.0 * M_PI * v;
      const Eigen::Vector3d dir(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                std::cos(th));
      switch (s.kind) {
        case Shape::Kind::Box:
          for (int f = 0; f < 6; ++f) {  // face f: axis f / 2 at ±half
            Eigen::Vector3d p;
            const int ax = f / 2;
            p[ax] = (f % 2 ? 0.5 : -0.5) * s.size[ax];
            p[(ax + 1) % 3] = (u - 0.5) * s.size[(ax + 1) % 3];
            p[(ax + 2) % 3] = (v - 0.5) * s.size[(ax + 2) % 3];
            out.push_back(pose * p);
          }
          break;
        case Shape::Kind::Sphere:
          out.push_back(pose * (s.radius * dir));
          break;
        case Shape::Kind::Capsule:
          for (double z : {-0.5 * s.length, 0.5 * s.length})
            out.push_back(pose * (s.radius * dir + Eigen::Vector3d(0, 0, z)));
          break;
        case Shape::Kind::Cylinder:
          out.push_back(pose * Eigen::Vector3d(s.radius * std::cos(ph), s.radius * std::sin(ph),
                                               (u - 0.5) * s.length));
          break;
        default:
          break;
      }
    }
}

}  // namespace

// The arm's world box (CollisionChecker::linkAabb) holds every point of its capsule links and of
// its box, sphere, capsule and cylinder tool shapes, and is the tight box of them: dense surface
// points reach it to within the sampling's spacing, on random placement chains and poses.
TEST(ToolShapes, LinkBoxesHoldTheShapesTightly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), f(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    RobotSpec spec = randomPlacementChain(rng, 3 + trial % 3, false);
    for (auto& j : spec.joints) j.geometry.radius = 0.02 + 0.03 * f(rng);
    std::vector<Shape> tool;
    for (const Shape::Kind kind :
         {Shape::Kind::Box, Shape::Kind::Sphere, Shape::Kind::Capsule, Shape::Kind::Cylinder}) {
      Shape s;
      s.kind = kind;
      s.size = Eigen::Vector3d(0.05 + 0.1 * f(rng), 0.05 + 0.1 * f(rng), 0.05 + 0.1 * f(rng));
      s.radius = 0.02 + 0.04 * f(rng);
      s.length = 0.05 + 0.15 * f(rng);
      s.pose =
          Eigen::Translation3d(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)) *
          Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
      tool.push_back(s);
    }
    spec.tool_shapes = tool;
    const RobotModel arm(spec);
    const CollisionChecker checker(arm, World{});
    CollisionWorkspace ws(checker);
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd q = randomVector(rng, arm.dof(), 3.0);
      const Aabb box = checker.linkAabb(ws, q);
      std::vector<Eigen::Vector3d> pts;
      constexpr int kGrid = 40;
      for (int i = 0; i < arm.dof(); ++i) {
        const LinkGeometry& g = arm.linkGeometry(i);
        Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
        frame.linear() = ws.robot.R[static_cast<size_t>(i) + 1];
        frame.translation() = ws.robot.o[static_cast<size_t>(i) + 1];
        if (g.kind == LinkGeometry::Kind::Capsule) {
          Shape c;
          c.kind = Shape::Kind::Sphere;
          c.radius = g.radius;
          for (int t = 0; t <= 10; ++t) {
            Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
            at.translation() =
                ws.robot.o[static_cast<size_t>(i)] +
                0.1 * t *
                    (ws.robot.o[static_cast<size_t>(i) + 1] - ws.robot.o[static_cast<size_t>(i)]);
            surfacePoints(c, at, kGrid, pts);
          }
        }
        for (const Shape& s : g.shapes) surfacePoints(s, frame * s.pose, kGrid, pts);
      }
      Aabb sampled;
      for (const Eigen::Vector3d& p : pts) {
        sampled.extend(p);
        ASSERT_TRUE((p.array() >= box.lower.array() - 1e-9).all() &&
                    (p.array() <= box.upper.array() + 1e-9).all())
            << "trial " << trial << ": a shape point outside the arm's box";
      }
      // The spacing of the grid on the largest shape (≤ 0.3 m · π / 40) bounds the gap.
      EXPECT_LT((box.lower - sampled.lower).cwiseAbs().maxCoeff(), 0.004) << "trial " << trial;
      EXPECT_LT((box.upper - sampled.upper).cwiseAbs().maxCoeff(), 0.004) << "trial " << trial;
    }
  }
}
