// The base's collision shapes: checked against every link but the first with self-collision
// (against the same shapes as obstacles, the oracle), obstacles on them refused, sensed returns
// on them left out, read from URDF base links and from scenario files.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "armplan/collision/allowed_pairs.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
#include "armplan/scenario/scenario.hpp"

using namespace armplan;

namespace {

/// A plinth under the PUMA 560's column (frame 0 is at its foot): a cylinder whose top is 0.3 m
/// below frame 0.
Shape pedestal() {
  Shape s;
  s.kind = Shape::Kind::Cylinder;
  s.radius = 0.12;
  s.length = 0.5;
  s.pose.translation() = Eigen::Vector3d(0.0, 0.0, -0.55);
  return s;
}

/// A post on the base plate beside the arm, which the links beyond the first can reach.
Shape post() {
  Shape s;
  s.kind = Shape::Kind::Box;
  s.size = Eigen::Vector3d(0.1, 0.3, 0.8);
  s.pose.translation() = Eigen::Vector3d(0.45, 0.0, 0.2);
  return s;
}

/// The PUMA 560 on a pedestal with a post, its base frame moved and turned in the world.
RobotSpec pumaOnPedestal() {
  RobotSpec spec = puma560();
  spec.base =
      Eigen::Translation3d(0.3, -0.2, 0.1) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  spec.base_shapes = {pedestal(), post()};
  return spec;
}

Obstacle box(const std::string& name, const Eigen::Vector3d& p, double edge) {
  Obstacle o{name, {}};
  o.shape.kind = Shape::Kind::Box;
  o.shape.size = Eigen::Vector3d::Constant(edge);
  o.shape.pose.translation() = p;
  return o;
}

/// A 40-node roadmap planner of the PUMA 560 in `w`, without energies.
MotionPlanner smallPlanner(const RobotModel& model, const World& w) {
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 40;
  opt.roadmap.k = 5;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(6), goal = Eigen::VectorXd::Zero(6);
  goal[0] = 1.0;
  return MotionPlanner(model, nullptr, w, start, goal, opt);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(BaseShapes, ArePosedByTheBaseFrame) {
  const RobotSpec spec = pumaOnPedestal();
  const RobotModel model(spec);
  ASSERT_EQ(model.baseShapes().size(), 2u);
  EXPECT_TRUE(model.baseShapes()[0].pose.isApprox(spec.base * pedestal().pose, 1e-15));
  EXPECT_TRUE(model.baseShapes()[1].pose.isApprox(spec.base * post().pose, 1e-15));
  RobotSpec bad = spec;
  bad.base_shapes[0].radius = -1.0;
  EXPECT_NE(errorOf([&] { (void)RobotModel(bad); }).find("base_shapes 1"), std::string::npos);
}

// With self-collision, a link touching the base is a collision exactly when the same shapes as
// obstacles would touch it: 3000 random configurations, with more than 100 base contacts that
// self-collision alone does not see. Link 1 turns in the base and stays clear of the pedestal
// and the post, so the oracle (every link against the obstacles) and the base check (links 2…
// only) agree.
TEST(BaseShapes, LinksAreCheckedAgainstTheBaseLikeAgainstTheSameObstacles) {
  const RobotModel model(pumaOnPedestal());
  RobotSpec plain_spec = pumaOnPedestal();
  plain_spec.base_shapes.clear();
  const RobotModel plain(plain_spec);
  World as_obstacle;
  as_obstacle.obstacles.push_back({"pedestal", model.baseShapes()[0]});
  as_obstacle.obstacles.push_back({"post", model.baseShapes()[1]});
  const CheckerOptions self{true, 0.01};
  const CollisionChecker with_base(model, World{}, self), oracle(plain, as_obstacle, self),
      self_only(plain, World{}, self), without_self(model, World{}, CheckerOptions{false, 0.01});
  CollisionWorkspace wa(with_base), wo(oracle), ws(self_only), wn(without_self);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> f(0.0, 1.0);
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  int base_contacts = 0, free = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = lo[j] + f(rng) * (hi[j] - lo[j]);
    const bool expected = oracle.inCollision(wo, q);
    ASSERT_EQ(with_base.inCollision(wa, q), expected) << "q = " << q.transpose();
    EXPECT_FALSE(without_self.inCollision(wn, q));  // the base is a self-collision check
    if (expected && !self_only.inCollision(ws, q)) ++base_contacts;
    if (!expected) ++free;
  }
  EXPECT_GT(base_contacts, 100);
  EXPECT_GT(free, 1000);
  // Allowed pairs with the base (kBaseLink) skip exactly those links.
  RobotSpec allowed_spec = pumaOnPedestal();
  for (int j = 1; j < 6; ++j) allowed_spec.allowed_collisions.emplace_back(kBaseLink, j);
  const RobotModel allowed(allowed_spec);
  const CollisionChecker base_allowed(allowed, World{}, self);
  CollisionWorkspace wb(base_allowed);
  for (int k = 0; k < 500; ++k) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = lo[j] + f(rng) * (hi[j] - lo[j]);
    ASSERT_EQ(base_allowed.inCollision(wb, q), self_only.inCollision(ws, q));
  }
  // The base shapes are part of the roadmap's setup.
  EXPECT_NE(setupHash(model, World{}, {}, nullptr), setupHash(plain, World{}, {}, nullptr));
}

// A housing around the shoulder (on top of the column, link 1) touches link 2, which starts
// there, in every configuration: the generator lists (base, 2), and with it allowed the arm is
// usable.
TEST(BaseShapes, TheGeneratorListsBasePairs) {
  RobotSpec spec = puma560();
  Shape housing;
  housing.kind = Shape::Kind::Sphere;
  housing.radius = 0.2;
  housing.pose.translation() = Eigen::Vector3d(0.0, 0.0, 0.67183);
  spec.base_shapes = {housing};
  AllowedPairsOptions o;
  o.samples = 300;
  o.padding = 0.01;
  const auto pairs = allowedCollisionPairs(RobotModel(spec), o);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(kBaseLink, 1)), pairs.end());
  EXPECT_GT(selfCollisionShare(RobotModel(spec), o), 0.99);
  spec.allowed_collisions = pairs;
  EXPECT_LT(selfCollisionShare(RobotModel(spec), o), 0.4);
}

TEST(BaseShapes, ObstaclesOnTheBaseAreRefusedAndZonesAreNot) {
  const RobotModel model(pumaOnPedestal());
  const Eigen::Vector3d on = model.baseShapes()[0].pose * Eigen::Vector3d(0.1, 0.0, 0.2);
  const Eigen::Vector3d beside = model.baseShapes()[0].pose * Eigen::Vector3d(0.3, 0.0, 0.2);
  EXPECT_TRUE(overlapsBase(model, box("x", on, 0.05).shape));
  EXPECT_FALSE(overlapsBase(model, box("x", beside, 0.05).shape));
  World w;
  w.obstacles.push_back(box("crate", on, 0.05));
  EXPECT_NE(errorOf([&] {
              CollisionChecker c(model, w);
            }).find("obstacle 'crate' overlaps the robot's base"),
            std::string::npos);
  w.obstacles[0] = box("crate", beside, 0.05);
  EXPECT_EQ(errorOf([&] { CollisionChecker c(model, w); }), "no error");

  MotionPlanner p = smallPlanner(model, w);
  EXPECT_NE(errorOf([&] {
              (void)p.addObstacle(box("on_base", on, 0.05));
            }).find("overlaps the robot's base"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              (void)p.moveObstacle("crate", Eigen::Isometry3d(Eigen::Translation3d(on)));
            }).find("overlaps the robot's base"),
            std::string::npos);
  EXPECT_EQ(p.world().obstacles.size(), 1u);  // unchanged
  EXPECT_TRUE(p.world().obstacles[0].shape.pose.translation().isApprox(beside));
  HazardZone zone{"around_the_base", box("z", on, 0.8).shape, 2.0, false};
  EXPECT_EQ(errorOf([&] { (void)p.addHazard(zone); }), "no error");
}

// A scan that sees the pedestal: its returns there are left out, the rest is integrated.
TEST(BaseShapes, ScanReturnsOnTheBaseAreLeftOut) {
  const RobotModel model(pumaOnPedestal());
  const Eigen::Isometry3d& ped = model.baseShapes()[0].pose;
  std::vector<Eigen::Vector3d> on_base, elsewhere;
  for (int k = 0; k < 200; ++k) {
    const double a = 0.0314 * k;
    on_base.push_back(ped *
                      Eigen::Vector3d(0.12 * std::cos(a), 0.12 * std::sin(a), -0.2 + 0.002 * k));
    elsewhere.push_back(ped * Eigen::Vector3d(0.6 + 0.001 * k, 0.3, 0.4 + 0.0005 * k));
  }
  std::vector<Eigen::Vector3d> all = on_base;
  all.insert(all.end(), elsewhere.begin(), elsewhere.end());
  Shape map;
  map.kind = Shape::Kind::Occupancy;
  map.voxel_size = 0.03;
  EXPECT_TRUE(withoutBaseReturns(model, map, on_base).empty());
  EXPECT_EQ(withoutBaseReturns(model, map, elsewhere).size(), elsewhere.size());
  const Shape seen = occupancyFromPoints(all, 0.03);
  EXPECT_TRUE(overlapsBase(model, seen));
  const Shape kept = withoutBaseCells(model, seen);
  EXPECT_FALSE(overlapsBase(model, kept));
  EXPECT_EQ(kept.voxels, occupancyFromPoints(elsewhere, 0.03).voxels);

  World w;
  w.obstacles.push_back({"scan", map});
  MotionPlanner p = smallPlanner(model, w);
  const Eigen::Vector3d sensor = ped * Eigen::Vector3d(1.5, 1.5, 1.0);
  const WorldUpdate u = p.integrateScan("scan", all, sensor);
  EXPECT_EQ(u.voxels_added, static_cast<int>(kept.voxels.size()));
  EXPECT_EQ(p.world().obstacles[0].shape.voxels, kept.voxels);
}

TEST(BaseShapes, UrdfBaseLinksAndScenarioKeys) {
  const std::string urdf = R"(<robot name="r">
  <link name="base"><collision><origin xyz="0 0 -0.3"/><geometry><box size="0.2 0.2 0.4"/></geometry></collision></link>
  <link name="plate"><collision><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision></link>
  <joint name="fix" type="fixed"><parent link="base"/><child link="plate"/><origin xyz="0 0 0.05"/></joint>
  <link name="arm"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="plate"/><child link="arm"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>)";
  const RobotSpec spec = parseUrdf(urdf, {});
  ASSERT_EQ(spec.base_shapes.size(), 2u);
  EXPECT_EQ(spec.base_shapes[0].kind, Shape::Kind::Box);
  EXPECT_TRUE(spec.base_shapes[0].pose.translation().isApprox(Eigen::Vector3d(0, 0, -0.3)));
  EXPECT_EQ(spec.base_shapes[1].kind, Shape::Kind::Cylinder);
  EXPECT_TRUE(spec.base_shapes[1].pose.translation().isApprox(Eigen::Vector3d(0, 0, 0.05)));
  ASSERT_EQ(spec.joints.size(), 1u);
  ASSERT_EQ(spec.joints[0].geometry.shapes.size(), 1u);  // the arm's sphere only

  const std::string head = R"(name: t
robot:
  preset: puma560
  base: {xyz: [0.3, -0.2, 0.1], shape: {shape: cylinder, xyz: [0, 0, -0.55], radius: 0.12, length: 0.5}}
roadmap: {nodes: 30, k: 5}
start: {q: [0, 0, 0, 0, 0, 0]}
goal: {q: [1, 0, 0, 0, 0, 0]}
)";
  const Scenario ok = parseScenario(
      head +
          "obstacles:\n  - {name: scan, shape: point_cloud, resolution: 0.03, points: "
          "[[0.4, -0.2, -0.25], [0.3, -0.2, -0.5], [1.0, 0.5, 0.5]]}\n",
      "t.yaml");
  ASSERT_EQ(ok.robot.base_shapes.size(), 1u);
  const Scenario pairs = parseScenario(
      head + "collision: {self_collision: true, allowed_pairs: [[base, 3], [2, base]]}\n",
      "t.yaml");
  const std::vector<std::pair<int, int>> expected{{kBaseLink, 2}, {kBaseLink, 1}};
  ASSERT_GE(pairs.robot.allowed_collisions.size(), 2u);  // after the preset's own
  const auto& got = pairs.robot.allowed_collisions;
  using Pairs = std::vector<std::pair<int, int>>;
  EXPECT_EQ(Pairs(got.end() - 2, got.end()), expected);
  ASSERT_EQ(ok.world.obstacles.size(), 1u);
  EXPECT_EQ(ok.world.obstacles[0].shape.voxels.size(), 1u);  // the two returns on the pedestal
  const std::string e = errorOf([&] {
    (void)parseScenario(head +
                            "obstacles:\n  - {name: crate, shape: box, xyz: [0.3, -0.2, -0.4], "
                            "size: [0.1, 0.1, 0.1]}\n",
                        "t.yaml");
  });
  EXPECT_NE(e.find("t.yaml:9:5: obstacles[0]: obstacle 'crate' overlaps the robot's base shapes"),
            std::string::npos)
      << e;
}
