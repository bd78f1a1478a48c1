// Every scenario in scenarios/ runs end to end: the goal is reached, energies are positive and
// finite, every executed edge is collision-free when re-checked densely in the world it moved
// in (including obstacles the arm had not sensed yet), forbidden zones are never crossed,
// events cause replans that avoid the changed region, and the three planners agree on costs.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/scenario/viewer.hpp"
#include "scenario_checks.hpp"

using namespace armplan;
using armplan::test::checkRun;
using armplan::test::path;
using armplan::test::truth;

namespace {

/// Lazy evaluation (nominal energies, RK4 only on the paths found) against the eager run `r` of
/// the same scenario. Both roadmaps have the same nodes and edges, and the lazy one holds the
/// nominal values before it plans, so b_all = max(0, c_nominal / c_RK4 − 1) over every edge is
/// known here: the lazy path, priced with RK4 throughout, costs between the eager optimum and
/// (1 + b_all) times it, and the bound the run reports (over the edges it simulated) is at most
/// b_all. With exact nominal values b_all is RK4's integration error.
void checkLazyAgainstEager(const Scenario& s, const Setup& eager_setup, const RunResult& r,
                           bool exact) {
  Scenario lazy = s;
  lazy.simulation.evaluation = EnergyEvaluation::Lazy;
  const auto lazy_setup = prepare(lazy);
  const Roadmap& le = lazy_setup->roadmap;
  const Roadmap& ee = eager_setup.roadmap;
  ASSERT_EQ(le.numEdges(), ee.numEdges());
  double b_all = 0.0;
  int nominal = 0;
  for (size_t e = 0; e < ee.energy.size(); ++e) {
    if (!ee.collision_free[e] || le.energy_simulated[e]) continue;
    ++nominal;
    if (std::isfinite(ee.cost[e]) && ee.cost[e] > 0.0)
      b_all = std::max(b_all, le.cost[e] / ee.cost[e] - 1.0);
  }
  EXPECT_GT(nominal, 0);
  const RunResult l = execute(lazy, *lazy_setup, s.planner);
  checkRun(lazy, *lazy_setup, l);
  const double fp = 1e-11;  // summation order
  EXPECT_GE(l.initial_cost, r.initial_cost * (1.0 - fp));
  EXPECT_LE(l.initial_cost, r.initial_cost * (1.0 + b_all + fp));
  EXPECT_LE(l.lazy_suboptimality_bound, b_all + fp);
  if (exact) {
    EXPECT_LE(b_all, 1e-4);  // RK4 at the scenario's dt vs the exact integral
    EXPECT_NEAR(l.initial_cost, r.initial_cost, 1e-9 * r.initial_cost);
    if (s.events.empty()) {
      EXPECT_NEAR(l.cost, r.cost, 1e-9 * r.cost);
    }
  }
  for (const ExecutedEdge& ex : l.executed) {
    if (ex.edge >= 0) {
      EXPECT_TRUE(l.roadmap.energy_simulated[static_cast<size_t>(ex.edge)]) << "edge " << ex.edge;
    }
  }
  EXPECT_GT(l.lazily_simulated, 0);
  EXPECT_LT(l.lazily_simulated, ee.numEdges() / 4);
  std::printf(
      "%s: lazy simulated %d of %d edges, b_all %.1e, reported bound %.1e, cost %.12g vs %.12g\n",
      s.name.c_str(), l.lazily_simulated, ee.numEdges(), b_all, l.lazy_suboptimality_bound,
      l.initial_cost, r.initial_cost);
}

class ScenarioRun : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioRun, EndToEnd) {
  const Scenario s = loadScenario(path(GetParam()));
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  checkRun(s, *setup, r);
  // view.html of every shipped scenario stays within 5 MB.
  EXPECT_LE(
      viewerHtml(s, *setup, r, executedTrajectory(*setup, r), summaryJson(s, *setup, r)).size(),
      5u << 20);
  // All three planners: identical costs, same events, same end.
  if (!s.events.empty() || GetParam().rfind("cmp", 0) == 0 || GetParam() == "default") {
    for (PlannerKind k : {PlannerKind::DStarLite, PlannerKind::AStar}) {
      const RunResult o = execute(s, *setup, k);
      checkRun(s, *setup, o);
      EXPECT_NEAR(o.initial_cost, r.initial_cost, 1e-9 * r.initial_cost) << plannerName(k);
      EXPECT_NEAR(o.cost, r.cost, 1e-9 * r.cost) << plannerName(k);
      ASSERT_EQ(o.replans.size(), r.replans.size());
      for (size_t i = 0; i < r.replans.size(); ++i)
        EXPECT_NEAR(o.replans[i].cost, r.replans[i].cost, 1e-9 * std::max(1.0, r.replans[i].cost));
    }
  }
  // The energy-optimal path never costs more energy than the shortest one (same roadmap).
  if (s.energy && s.costs.length == 0 && s.costs.time == 0) {
    EXPECT_LE(r.initial_energy, r.shortest_energy * (1 + 1e-12));
  }
  if (s.energy && s.simulation.evaluation == EnergyEvaluation::Lazy) {
    Scenario eager = s;
    eager.simulation.evaluation = EnergyEvaluation::Eager;
    const auto eager_setup = prepare(eager);
    const RunResult er = execute(eager, *eager_setup, eager.planner);
    checkRun(eager, *eager_setup, er);
    checkLazyAgainstEager(eager, *eager_setup, er, true);
  }
}

INSTANTIATE_TEST_SUITE_P(Planar, ScenarioRun,
                         ::testing::Values("default", "case2_large_obstacle",
                                           "case3_pick_and_place", "case4_two_zones",
                                           "case5_tight_workspace", "case6_larger_obstacle",
                                           "case7_new_obstacle", "case8_hot_zones", "cmp1_91_nodes",
                                           "cmp2_91_nodes", "cmp3_91_nodes", "cmp4_182_nodes",
                                           "cmp5_273_nodes"),
                         [](const auto& info) { return info.param; });
INSTANTIATE_TEST_SUITE_P(ThreeD, ScenarioRun,
                         ::testing::Values("puma560_cell", "generic7dof_cell", "ur5e_cell",
                                           "puma560_scan"),
                         [](const auto& info) { return info.param; });

TEST(Scenario, LazyEvaluationOfInexactNominalEnergiesStaysWithinItsBound) {
  // Where the nominal energy is not the simulation's (a plant the controller does not know, the
  // voltage limit that clips the law), lazy evaluation still plans with it and verifies the
  // path with RK4.
  for (int variant = 0; variant < 2; ++variant) {
    Scenario s = loadScenario(path("default"));
    s.simulation.evaluation = EnergyEvaluation::Eager;
    if (variant == 0) {
      s.simulation.plant.payload_mass = 0.3;
      s.simulation.plant.mass_scale = 1.1;
      s.simulation.plant.friction_scale = 2.0;
      s.controller.position_tolerance = 0.01;
    } else {
      for (MotorParams& m : s.motors) m.voltage_limit = 12.0;
    }
    const auto setup = prepare(s);
    const RunResult r = execute(s, *setup, s.planner);
    ASSERT_TRUE(r.reachedGoal()) << "variant " << variant;
    checkLazyAgainstEager(s, *setup, r, false);
  }
}

// The 3-D cells with self-collision checking on: the goal is reached and every executed edge is
// free of self-contact and obstacles when re-checked densely (checkRun, with the scenario's
// collision settings).
TEST(Scenario, ShippedCellsPlanWithSelfCollisionOn) {
  for (const char* name : {"puma560_cell", "ur5e_cell", "generic7dof_cell"}) {
    Scenario s = loadScenario(path(name));
    s.collision.self_collision = true;
    const auto setup = prepare(s);
    const RunResult r = execute(s, *setup, s.planner);
    checkRun(s, *setup, r);
  }
}

TEST(Scenario, NewObstacleForcesADifferentPath) {
  const Scenario s = loadScenario(path("case7_new_obstacle"));
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  ASSERT_EQ(r.replans.size(), 1u);
  const ReplanRecord& rp = r.replans[0];
  // The rest of the initial path from the replan node is now blocked; the new path shares no
  // intermediate node with it.
  std::vector<NodeId> rest(r.initial_path.begin() + rp.edges_traversed, r.initial_path.end());
  ASSERT_GT(rest.size(), 2u);
  int shared = 0;
  for (size_t i = 1; i + 1 < rp.path.size(); ++i)
    shared += std::count(rest.begin() + 1, rest.end() - 1, rp.path[i]) > 0 ? 1 : 0;
  EXPECT_EQ(shared, 0);
  double blocked = 0.0;
  for (size_t i = 1; i < rest.size(); ++i)
    blocked +=
        std::isinf(r.roadmap.cost[static_cast<size_t>(r.roadmap.findEdge(rest[i - 1], rest[i]))])
            ? 1
            : 0;
  EXPECT_GT(blocked, 0);
}

TEST(Scenario, HotZoneIsAvoidedAfterItIsDeclared) {
  const Scenario s = loadScenario(path("case8_hot_zones"));
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  ASSERT_EQ(r.replans.size(), 1u);
  // The initial path crossed the declared zone; the executed path after it does not.
  const HazardZone& zone = s.events[0].effect.hazard;
  World zw;
  zw.obstacles.push_back({zone.name, zone.shape});
  const CollisionChecker zc(*setup->model, zw);
  CollisionWorkspace ws(zc);
  const Roadmap& rm = r.roadmap;
  bool initial_crossed = false;
  for (size_t i = 1; i < r.initial_path.size(); ++i)
    initial_crossed |= !zc.checkMotion(ws, rm.configs.col(r.initial_path[i - 1]),
                                       rm.configs.col(r.initial_path[i]), 0.02)
                            .valid;
  EXPECT_TRUE(initial_crossed);
  for (size_t k = static_cast<size_t>(r.replans[0].edges_traversed); k < r.executed.size(); ++k) {
    if (r.executed[k].edge >= 0) {
      EXPECT_TRUE(zc.checkMotion(ws, rm.configs.col(r.executed[k].from),
                                 rm.configs.col(r.executed[k].to), 0.02)
                      .valid);
    }
  }
  // The motion after the declaration (smooth mode) stays out of the zone too.
  ASSERT_FALSE(r.legs.empty());
  Eigen::VectorXd q(rm.dof), qd(rm.dof), qdd(rm.dof);
  int checked = 0;
  for (const ExecutedLeg& leg : r.legs) {
    if (leg.world_version == 0) continue;
    for (double t = 0.0; t <= leg.followed; t += 2e-3, ++checked) {
      leg.motion.trajectory.sample(t, q, qd, qdd);
      ASSERT_TRUE(zc.isValid(ws, q)) << "t = " << leg.start_time + t;
    }
  }
  EXPECT_GT(checked, 100);
}

}  // namespace

TEST(Scenario, Puma560CellTrajectoryDoesNotChatter) {
  // Where a joint is nearly at rest, a step too large for the stiff Coulomb smoothing makes the
  // recorded velocity alternate from step to step. Count, per edge and joint, the steps where
  // the velocity increment changes sign twice in a row (…, up, down, up, …).
  const Scenario s = loadScenario(path("puma560_cell"));
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  ASSERT_TRUE(r.reachedGoal());
  const Trajectory tr = executedTrajectory(*setup, r);
  const int n = tr.dof;
  int worst = 0;
  size_t begin = 0;
  while (begin + 3 < tr.samples()) {
    size_t end = begin + 1;  // one edge: until time stops increasing (edges repeat their joint)
    while (end < tr.samples() && tr.t[end] > tr.t[end - 1]) ++end;
    for (int j = 0; j < n; ++j) {
      int flips = 0;
      auto qd = [&](size_t k) {
        return tr.qd[k * static_cast<size_t>(n) + static_cast<size_t>(j)];
      };
      for (size_t k = begin + 2; k + 1 < end; ++k) {
        const double d0 = qd(k - 1) - qd(k - 2), d1 = qd(k) - qd(k - 1), d2 = qd(k + 1) - qd(k);
        if (d0 * d1 < 0 && d1 * d2 < 0 && std::abs(d1) > 1e-6) ++flips;
      }
      worst = std::max(worst, flips);
    }
    begin = end;
  }
  std::printf("puma560_cell: at most %d velocity alternations per edge and joint\n", worst);
  EXPECT_LE(worst, 5);
}

// The UR5e cell: the robot from its URDF (joint placements, cylinder links), the fixture from
// its STL (a closed mesh, so a solid), motors assigned by joint name, and a replan that really
// changes the path.
TEST(Scenario, Ur5eCellPlansFromItsUrdfAroundAMeshFixture) {
  const Scenario s = loadScenario(path("ur5e_cell"));
  const RobotModel model(s.robot);
  EXPECT_TRUE(model.hasPlacements());
  EXPECT_EQ(model.dof(), 6);
  EXPECT_EQ(model.linkGeometry(1).kind, LinkGeometry::Kind::Shapes);
  const auto fixture = s.world.findObstacle("fixture");
  ASSERT_TRUE(fixture.has_value());
  const Shape& mesh = s.world.obstacles[*fixture].shape;
  EXPECT_EQ(mesh.kind, Shape::Kind::Mesh);
  EXPECT_TRUE(isClosedMesh(mesh.vertices, mesh.triangles));
  EXPECT_DOUBLE_EQ(s.motors[3].rotor_inertia, 2.0e-6);  // wrist_1_joint, by name
  EXPECT_NE(s.motors[2].rotor_inertia, 2.0e-6);
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_TRUE(r.reachedGoal());
  EXPECT_GT(r.cost, r.initial_cost * 1.01);  // the crate forces a costlier way round
}

TEST(Scenario, MotorsAreAssignedByAJointsDefaultName) {
  // A preset's joints have no names in their spec; RobotModel names them joint1, joint2, …,
  // and motors.joints[].joint takes those names as docs/scenario.md says.
  const Scenario s = parseScenario(R"(
robot: {preset: puma560}
motors:
  preset: geared
  joints:
    - {joint: joint2, gear_ratio: 107.815}
    - {joint: 6, gear_ratio: 76.686}
simulation: {electrical: quasi_static}
start: {q: [0, 0.5, -0.5, 0, 0.3, 0]}
goal: {q: [0.5, 0.8, -1.0, 0, 0.4, 0]}
)",
                                   "by_name.yaml");
  ASSERT_EQ(s.motors.size(), 6u);
  EXPECT_EQ(s.motors[1].gear_ratio, 107.815);
  EXPECT_EQ(s.motors[5].gear_ratio, 76.686);
  try {
    (void)parseScenario(
        "robot: {preset: puma560}\nmotors: {joints: [{joint: joint9}]}\n"
        "simulation: {electrical: quasi_static}\n"
        "start: {q: [0, 0, 0, 0, 0, 0]}\ngoal: {q: [0, 0, 0, 0, 0, 0]}\n",
        "bad.yaml");
    ADD_FAILURE() << "an unknown joint name passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joints: joint1, joint2, joint3"), std::string::npos)
        << e.what();
  }
}

TEST(Scenario, ToolAndPayloadShapesAreReadInTheToolFrame) {
  const Scenario s = parseScenario(R"(
robot:
  preset: puma560
  tool: {xyz: [0, 0, 0.1], shapes: [{shape: cylinder, radius: 0.03, length: 0.1, xyz: [0, 0, -0.05]}]}
  payload: {mass: 1.0, shape: {shape: sphere, radius: 0.04, xyz: [0, 0, 0.04]}}
start: {q: [0, 0.5, -0.5, 0, 0.3, 0]}
goal: {q: [0.5, 0.8, -1.0, 0, 0.4, 0]}
)",
                                   "tooled.yaml");
  ASSERT_EQ(s.robot.tool_shapes.size(), 1u);
  EXPECT_EQ(s.robot.tool_shapes[0].kind, Shape::Kind::Cylinder);
  EXPECT_DOUBLE_EQ(s.robot.tool_shapes[0].pose.translation().z(), -0.05);
  ASSERT_EQ(s.robot.payload.shapes.size(), 1u);
  EXPECT_EQ(s.robot.payload.shapes[0].kind, Shape::Kind::Sphere);
  // The last link now holds its capsule, the tool's cylinder and the payload's sphere.
  EXPECT_EQ(RobotModel(s.robot).linkGeometry(5).shapes.size(), 3u);
  try {
    (void)parseScenario(
        "robot: {preset: puma560, payload: {mass: 1, shape: {shape: box, size: [0.1, 0, 0.1]}}}\n"
        "start: {q: [0, 0, 0, 0, 0, 0]}\ngoal: {q: [0, 0, 0, 0, 0, 0]}\n",
        "bad_payload.yaml");
    ADD_FAILURE() << "a flat payload box passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_payload.yaml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("robot.payload.shape.size"), std::string::npos)
        << e.what();
  }
}
