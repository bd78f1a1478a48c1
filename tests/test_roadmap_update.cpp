// Incremental roadmap updates against their oracle: after any sequence of obstacle changes
// (add, move, resize, remove), recheckRegion leaves every node and edge flag equal to a full
// re-check of the whole roadmap in the new world by the same padded checker, endpoints
// included. Seeded random arms (planar and 3-D, thin and thick links, capsules and boxes),
// worlds and changes; spheres that dent a single check point of a connection against testing
// every point; the box tree against a linear scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "armplan/collision/box_tree.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "random_robot.hpp"
#include "roadmap_oracle.hpp"

using namespace armplan;
using armplan::test::expectFullRecheck;

namespace {

using Rng = std::mt19937_64;

double uni(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

RobotSpec randomArm(Rng& rng, bool planar) {
  const bool thick = std::bernoulli_distribution(0.5)(rng);
  const double radius = thick ? uni(rng, 0.05, 0.1) : uni(rng, 0.003, 0.01);
  RobotSpec spec;
  if (planar) {
    const int n = std::uniform_int_distribution<int>(2, 4)(rng);
    std::vector<double> len, mass;
    for (int i = 0; i < n; ++i) {
      len.push_back(uni(rng, 0.2, 0.5));
      mass.push_back(1.0);
    }
    spec = planarArm(len, mass, radius);
  } else {
    spec = test::randomChain(rng, std::uniform_int_distribution<int>(3, 6)(rng), true, false);
    for (JointSpec& j : spec.joints) {
      j.geometry.radius = radius;
      if (j.type == JointType::Prismatic) j.limits = {0.0, 0.4, 1.0, 2.0, std::nullopt};
    }
    if (std::bernoulli_distribution(0.3)(rng)) {  // one box link
      JointSpec& j = spec.joints.back();
      j.geometry.kind = LinkGeometry::Kind::Box;
      j.geometry.box_size = Eigen::Vector3d(uni(rng, 0.05, 0.3), 0.05, 0.05);
    }
  }
  return spec;
}

Shape randomShape(Rng& rng, const Eigen::Vector3d& centre, bool planar) {
  Shape s;
  const int kind = std::uniform_int_distribution<int>(0, 4)(rng);
  s.pose = Eigen::Translation3d(centre) * Eigen::Isometry3d::Identity();
  if (!planar) {
    const double angle = uni(rng, -3, 3);
    const Eigen::Vector3d axis = test::randomMatrix<3, 1>(rng).normalized();
    s.pose.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  }
  switch (kind) {
    case 0:
      s.kind = Shape::Kind::Box;
      s.size = Eigen::Vector3d(uni(rng, 0.02, 0.4), uni(rng, 0.02, 0.4), uni(rng, 0.02, 0.4));
      break;
    case 1:
      s.kind = Shape::Kind::Sphere;
      s.radius = uni(rng, 0.01, 0.2);
      break;
    case 2:
      s.kind = Shape::Kind::Cylinder;
      s.radius = uni(rng, 0.01, 0.15);
      s.length = uni(rng, 0.02, 0.5);
      break;
    case 3:
      s.kind = Shape::Kind::Capsule;
      s.radius = uni(rng, 0.01, 0.15);
      s.length = uni(rng, 0.02, 0.5);
      break;
    default:
      s.kind = Shape::Kind::Prism;
      s.polygon = {
          {0.0, 0.0}, {uni(rng, 0.05, 0.3), 0.0}, {uni(rng, 0.0, 0.2), uni(rng, 0.05, 0.3)}};
      s.height = uni(rng, 0.05, 0.5);
      break;
  }
  return s;
}

/// A point the arm reaches at some node (a joint origin or the tip, so changes cover nodes) or,
/// half the time, somewhere on a link along some edge, a few centimetres off (so added shapes
/// pass close to edges and the clearance bounds decide narrowly).
Eigen::Vector3d pointAtNode(Rng& rng, const Roadmap& rm, const RobotModel& model) {
  const NodeId u = std::uniform_int_distribution<NodeId>(0, rm.numNodes() - 1)(rng);
  Workspace ws(model);
  const int i = std::uniform_int_distribution<int>(1, model.dof())(rng);
  if (rm.numEdges() == 0 || std::bernoulli_distribution(0.5)(rng)) {
    forwardKinematics(model, ws, rm.configs.col(u));
    return ws.o[static_cast<size_t>(i)];
  }
  const EdgeId e = std::uniform_int_distribution<EdgeId>(0, rm.numEdges() - 1)(rng);
  const double t = uni(rng, 0.0, 1.0), f = uni(rng, 0.0, 1.0);
  const Eigen::VectorXd q =
      (1.0 - t) * rm.configs.col(rm.graph.source(e)) + t * rm.configs.col(rm.graph.target(e));
  forwardKinematics(model, ws, q);
  const auto ui = static_cast<size_t>(i);
  return (1.0 - f) * ws.o[ui - 1] + f * ws.o[ui] + 0.05 * test::randomMatrix<3, 1>(rng);
}

}  // namespace

TEST(BoxTree, QueriesEqualALinearScan) {
  Rng rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const int count = std::uniform_int_distribution<int>(0, 400)(rng);
    std::vector<Aabb> boxes(static_cast<size_t>(count));
    for (Aabb& b : boxes) {
      if (std::bernoulli_distribution(0.05)(rng)) continue;  // empty boxes are never reported
      const Eigen::Vector3d c = test::randomMatrix<3, 1>(rng);
      b.extend(c);
      b.extend(Eigen::Vector3d(c + 0.2 * test::randomMatrix<3, 1>(rng).cwiseAbs()));
    }
    const BoxTree tree(boxes);
    for (int q = 0; q < 30; ++q) {
      Aabb query;
      const Eigen::Vector3d c = 1.2 * test::randomMatrix<3, 1>(rng);
      query.extend(c);
      query.extend(Eigen::Vector3d(c + 0.5 * test::randomMatrix<3, 1>(rng).cwiseAbs()));
      std::vector<std::int32_t> got, want;
      tree.query(query, got);
      std::sort(got.begin(), got.end());
      for (int i = 0; i < count; ++i)
        if (!boxes[static_cast<size_t>(i)].empty() && boxes[static_cast<size_t>(i)].overlaps(query))
          want.push_back(i);
      ASSERT_EQ(got, want) << "trial " << trial;
    }
  }
}

TEST(RoadmapUpdate, FreshBuildFlagsIncludeEndpoints) {
  // A fresh build is its own oracle: the same full re-check, required nodes included.
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const bool planar = trial % 2 == 0;
    const RobotModel model(randomArm(rng, planar));
    World world;
    for (int k = 0; k < 3; ++k)
      world.obstacles.push_back(
          {"o" + std::to_string(k), randomShape(rng, test::randomMatrix<3, 1>(rng), planar)});
    const CollisionChecker checker(model, world);
    PrmParams p;
    p.nodes = 30;
    p.k = 5;
    p.resolution = 0.1;
    p.seed = static_cast<std::uint64_t>(trial);
    p.min_sampled = 0.0;  // random worlds: any roadmap, however sparse
    const Roadmap rm = buildRoadmap(checker, p, {});
    ASSERT_EQ(rm.node_free.size(), static_cast<size_t>(rm.numNodes()));
    expectFullRecheck(rm, *makeRoadmapChecker(checker, p), p.resolution,
                      "trial " + std::to_string(trial));
  }
}

TEST(RoadmapUpdate, IncrementalFlagsEqualAFullRecheckAfterRandomChanges) {
  // 120 random arms and worlds × 6 changes each (fewer where a roadmap has under 2 nodes).
  Rng rng(2026);
  int changes = 0, node_flips = 0, edge_flips = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const bool planar = trial % 2 == 0;
    const RobotModel model(randomArm(rng, planar));
    World world;
    const int initial = std::uniform_int_distribution<int>(0, 3)(rng);
    for (int k = 0; k < initial; ++k)
      world.obstacles.push_back(
          {"o" + std::to_string(k), randomShape(rng, test::randomMatrix<3, 1>(rng), planar)});
    PrmParams p;
    p.nodes = 30;
    p.k = 5;
    p.resolution = uni(rng, 0.05, 0.15);
    p.seed = static_cast<std::uint64_t>(trial);
    p.min_sampled = 0.0;  // random worlds: any roadmap, however sparse
    CheckerOptions co;
    co.self_collision = trial % 4 == 3;  // also with self-collision checks
    Roadmap rm = buildRoadmap(CollisionChecker(model, world, co), p, {});
    if (rm.numNodes() < 2) continue;
    const RoadmapIndex index(rm);
    int next_name = initial;
    for (int step = 0; step < 6; ++step, ++changes) {
      const int what = world.obstacles.empty() ? 0 : std::uniform_int_distribution<int>(0, 3)(rng);
      Aabb region, old_box;
      bool additive = false;
      size_t changed = 0;
      if (what == 0) {  // add, usually over a point the arm reaches at some node
        const Eigen::Vector3d c = std::bernoulli_distribution(0.7)(rng)
                                      ? pointAtNode(rng, rm, model)
                                      : Eigen::Vector3d(test::randomMatrix<3, 1>(rng));
        world.obstacles.push_back({"o" + std::to_string(next_name++), randomShape(rng, c, planar)});
        region = shapeAabb(world.obstacles.back().shape);
        additive = std::bernoulli_distribution(0.5)(rng);
      } else {
        const auto k = std::uniform_int_distribution<size_t>(0, world.obstacles.size() - 1)(rng);
        changed = k;
        Shape& s = world.obstacles[k].shape;
        region = shapeAabb(s);
        old_box = region;
        if (what == 1) {
          s.pose.translation() = std::bernoulli_distribution(0.5)(rng)
                                     ? pointAtNode(rng, rm, model)
                                     : Eigen::Vector3d(test::randomMatrix<3, 1>(rng));
        } else if (what == 2) {
          const double f = uni(rng, 0.3, 2.5);
          s.size *= f;
          s.radius *= f;
          s.length *= f;
          s.height *= f;
          for (auto& v : s.polygon) v *= f;
        } else {
          world.obstacles.erase(world.obstacles.begin() + static_cast<std::ptrdiff_t>(k));
        }
        if (what != 3) region.extend(shapeAabb(world.obstacles[k].shape));
      }
      const CollisionChecker base(model, world, co);
      const auto padded = makeRoadmapChecker(base, p);
      RoadmapRecheck rc;
      auto merge = [&rc](const RoadmapRecheck& r) {
        rc.nodes_changed.insert(rc.nodes_changed.end(), r.nodes_changed.begin(),
                                r.nodes_changed.end());
        rc.edges_changed.insert(rc.edges_changed.end(), r.edges_changed.begin(),
                                r.edges_changed.end());
      };
      if (additive) {
        World added;
        added.obstacles.push_back(world.obstacles.back());
        const auto only = makeRoadmapChecker(CollisionChecker(model, added, co), p);
        rc = recheckRegion(rm, *only, index, region, p.resolution, RecheckScope::Added, 2);
      } else if (what != 0 && std::bernoulli_distribution(0.5)(rng)) {
        // Two passes: the new shape (Added over its box), then the old shape's box (Removed).
        if (what != 3) {
          World added;
          added.obstacles.push_back(world.obstacles[changed]);
          const auto only = makeRoadmapChecker(CollisionChecker(model, added, co), p);
          merge(recheckRegion(rm, *only, index, shapeAabb(added.obstacles[0].shape), p.resolution,
                              RecheckScope::Added, 1));
        }
        merge(recheckRegion(rm, *padded, index, old_box, p.resolution, RecheckScope::Removed, 2));
      } else {
        rc = recheckRegion(rm, *padded, index, region, p.resolution, RecheckScope::World,
                           1 + step % 2);
      }
      node_flips += static_cast<int>(rc.nodes_changed.size());
      edge_flips += static_cast<int>(rc.edges_changed.size());
      expectFullRecheck(rm, *padded, p.resolution,
                        "trial " + std::to_string(trial) + " step " + std::to_string(step));
      if (HasFatalFailure()) return;
    }
  }
  EXPECT_GE(changes, 500);
  // The changes do reach nodes and edges, in both directions.
  EXPECT_GT(node_flips, 100);
  EXPECT_GT(edge_flips, 1000);
}

TEST(RoadmapUpdate, AddedSpheresGrazingOneCheckPointAreFound) {
  // The clearance bounds skip check points; a sphere placed to dent one interior check point's
  // padded link by a hair, on the side the link is moving to (or on a random side), is where an
  // optimistic bound would skip the point. The connection's flag after the update must equal
  // testing every check point with the padded checker, and a fresh checkMotion must agree.
  Rng rng(4242);
  int grazed = 0, flipped = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const bool planar = trial % 2 == 0;
    RobotSpec spec = randomArm(rng, planar);
    for (JointSpec& j : spec.joints) j.geometry.kind = LinkGeometry::Kind::Capsule;
    const RobotModel model(spec);
    PrmParams p;
    p.nodes = 25;
    p.k = 5;
    p.resolution = uni(rng, 0.08, 0.25);
    p.seed = static_cast<std::uint64_t>(trial);
    p.min_sampled = 0.0;
    const World empty;
    Roadmap rm = buildRoadmap(CollisionChecker(model, empty), p, {});
    if (rm.numEdges() == 0) continue;
    const RoadmapIndex index(rm);
    const auto padded0 = makeRoadmapChecker(CollisionChecker(model, empty), p);
    const double pad = padded0->options().padding;
    Workspace ws(model);
    for (int change = 0; change < 8; ++change) {
      const EdgeId e = 2 * std::uniform_int_distribution<EdgeId>(0, rm.numEdges() / 2 - 1)(rng);
      const Eigen::VectorXd q0 = rm.configs.col(rm.graph.source(e));
      const Eigen::VectorXd q1 = rm.configs.col(rm.graph.target(e));
      const Eigen::VectorXd dq = q1 - q0;
      const int segments = CollisionChecker::checkSegments(dq, p.resolution);
      if (segments < 3 || !rm.collision_free[static_cast<size_t>(e)]) continue;
      const int i = std::uniform_int_distribution<int>(1, segments - 1)(rng);
      const double s = static_cast<double>(i) / segments;
      const Eigen::VectorXd qi = q0 + s * dq;
      const int link = std::uniform_int_distribution<int>(0, model.dof() - 1)(rng);
      const auto ul = static_cast<size_t>(link);
      forwardKinematics(model, ws, qi);
      const Eigen::Vector3d a = ws.o[ul], b = ws.o[ul + 1];
      if ((b - a).norm() < 1e-6) continue;
      const Eigen::Vector3d axis = (b - a).normalized();
      const double t = uni(rng, 0.5, 0.99);
      const Eigen::Vector3d point = a + t * (b - a);
      // The side: where that point of the link is heading (finite difference), or any side.
      Eigen::Vector3d n = test::randomMatrix<3, 1>(rng);
      if (std::bernoulli_distribution(0.8)(rng)) {
        forwardKinematics(model, ws, Eigen::VectorXd(qi + 1e-6 * dq));
        n = (ws.o[ul] + t * (ws.o[ul + 1] - ws.o[ul])) - point;
      }
      if (planar) n.z() = 0.0;
      n -= n.dot(axis) * axis;
      if (n.norm() < 1e-12) continue;
      n.normalize();
      const double radius = uni(rng, 0.005, 0.06), dent = uni(rng, 1e-5, 2e-3);
      Obstacle ball;
      ball.name = "b" + std::to_string(change);
      ball.shape.kind = Shape::Kind::Sphere;
      ball.shape.radius = radius;
      const double reach = model.linkGeometry(link).radius + pad + radius - dent;
      ball.shape.pose = Eigen::Translation3d(point + reach * n) * Eigen::Isometry3d::Identity();
      World added;
      added.obstacles.push_back(ball);
      const auto only = makeRoadmapChecker(CollisionChecker(model, added), p);
      (void)recheckRegion(rm, *only, index, shapeAabb(ball.shape), p.resolution,
                          RecheckScope::Added, 1 + change % 2);
      // The oracle: every check point of the connection, endpoints included.
      CollisionWorkspace cws(*only);
      bool every_point_free = true;
      for (int k = 0; k <= segments && every_point_free; ++k)
        every_point_free =
            only->isValid(cws, Eigen::VectorXd(q0 + (static_cast<double>(k) / segments) * dq));
      ASSERT_FALSE(only->isValid(cws, qi)) << "the sphere dents check point " << i;
      ASSERT_FALSE(every_point_free);
      ++grazed;
      EXPECT_EQ(rm.collision_free[static_cast<size_t>(e)], 0)
          << "trial " << trial << " change " << change << ": connection " << e
          << " kept free; point " << i << " of " << segments << ", dent " << dent;
      EXPECT_FALSE(only->checkMotion(cws, q0, q1, p.resolution, true).valid)
          << "trial " << trial << " change " << change;
      if (HasFailure()) return;
      ++flipped;
      // Back to the empty world for the next change: every flag from a full recheck.
      (void)recheckRegion(rm, *padded0, index, shapeAabb(ball.shape), p.resolution,
                          RecheckScope::Removed, 2);
      expectFullRecheck(rm, *padded0, p.resolution, "trial " + std::to_string(trial));
      if (HasFatalFailure()) return;
    }
  }
  EXPECT_GE(grazed, 150);
  EXPECT_EQ(flipped, grazed);
}
