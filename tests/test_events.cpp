// Scenario events: removed, moved and sensed obstacles change the roadmap and the motion as a
// fresh plan in the changed world would, and the motion keeps out of what sensing reveals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "scenario_checks.hpp"

using namespace armplan;
using armplan::test::checkRun;
using armplan::test::path;
using armplan::test::truth;

namespace {

/// A 2-link arm (no energies) whose straight route to the goal runs through `wall` unless the
/// events move or remove it.
Scenario wallScenario(const std::string& events) {
  return parseScenario(
      "name: wall\nrobot: {lengths: [0.5, 0.4], masses: [1, 1], radius: 0.02}\n"
      "simulation: {energy: false}\n"
      "obstacles:\n  - {name: wall, shape: box, xyz: [0.55, 0.55, 0], size: [0.1, 0.3, 1]}\n"
      "roadmap: {nodes: 120, k: 8, seed: 5}\nstart: {q: [0.0, 0.3]}\ngoal: {q: [1.6, 0.3]}\n" +
          events,
      "wall.yaml");
}

}  // namespace

TEST(Events, RemovedObstacleRevivesEdgesAndMovedOneBlocksThem) {
  // Removing the wall at the first node (time trigger) frees the blocked edges: the repaired
  // path is never more expensive than the initial one, and its cost equals a fresh plan in the
  // world without the wall.
  const Scenario rem =
      wallScenario("events:\n  - {name: gone, at: {time: 0}, remove_obstacle: {name: wall}}\n");
  const auto setup = prepare(rem);
  const RunResult r = execute(rem, *setup, PlannerKind::MPDStarLite);
  ASSERT_TRUE(r.reachedGoal());
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_GT(r.replans[0].affected_edges, 0);
  EXPECT_LE(r.replans[0].cost, r.initial_cost + 1e-12);
  Scenario clear = rem;
  clear.world.obstacles.clear();
  clear.events.clear();
  CollisionChecker free_checker(*setup->model, clear.world, clear.collision);
  Roadmap fresh = r.roadmap;  // same nodes and edges; costs recomputed from the final state
  for (EdgeId e = 0; e < fresh.numEdges(); ++e)
    EXPECT_EQ(std::isfinite(fresh.cost[static_cast<size_t>(e)]),
              fresh.collision_free[static_cast<size_t>(e)] != 0);
  auto astar = makePlanner(PlannerKind::AStar, fresh.graph, fresh.cost, setup->start, setup->goal);
  EXPECT_NEAR(astar->plan().cost, r.replans[0].cost, 1e-9);
  // Every edge the removal revived really is free in the new world.
  CollisionWorkspace ws(free_checker);
  for (EdgeId e = 0; e < fresh.numEdges(); e += 7)
    if (fresh.collision_free[static_cast<size_t>(e)] &&
        !setup->roadmap.collision_free[static_cast<size_t>(e)]) {
      EXPECT_TRUE(free_checker
                      .checkMotion(ws, fresh.configs.col(fresh.graph.source(e)),
                                   fresh.configs.col(fresh.graph.target(e)), 0.002)
                      .valid);
    }

  // Moving the wall onto the remaining path after one edge forces a repair around it.
  const Scenario mov = wallScenario(
      "events:\n  - {name: moved, at: {path_index: 1}, move_obstacle: {name: wall, xyz: [0.2, "
      "0.75, 0]}}\n");
  const auto setup2 = prepare(mov);
  const RunResult m = execute(mov, *setup2, PlannerKind::MPDStarLite);
  ASSERT_EQ(m.replans.size(), 1u);
  ASSERT_TRUE(m.reachedGoal());
  const World moved = m.worlds.back();
  EXPECT_NEAR(moved.obstacles[0].shape.pose.translation().x(), 0.2, 1e-15);
  const CollisionChecker mc(*setup2->model, moved);
  CollisionWorkspace mws(mc);
  for (size_t k = 1; k < m.executed.size(); ++k)
    EXPECT_TRUE(mc.checkMotion(mws, m.roadmap.configs.col(m.executed[k].from),
                               m.roadmap.configs.col(m.executed[k].to), 0.002)
                    .valid);
  // And all planners agree after the move.
  for (PlannerKind k : {PlannerKind::DStarLite, PlannerKind::AStar}) {
    const RunResult o = execute(mov, *setup2, k);
    EXPECT_NEAR(o.cost, m.cost, 1e-9 * m.cost);
  }
}

TEST(Events, StoppingAtTheNodeKeepsOutOfWhatSensingReveals) {
  // A 2-link arm whose first roadmap edge runs through where a sensed obstacle really is (the
  // obstacle's move is seen within 5.7 cm), while its smooth motion stays clear until later:
  // when the sensing fires, stopping at the node it passes would replay that edge as the leg's
  // motion. The executed motion stays free of the true world (checkRun, every 2 ms).
  const Scenario s = parseScenario(R"(
name: sensed on the first edge
robot: {lengths: [0.525392, 0.544661], masses: [1.68654, 0.353732], radius: 0.0438645}
obstacles:
  - {name: o0, xyz: [1.02988, 0.779165, 0], rpy: [0.117683, 2.33886, -1.06831], shape: prism,
     height: 0.173335, polygon: [[0.0372932, 0.0382664], [0.00493138, 0.042226],
     [-0.0475222, 0.00585747], [-0.00174188, -0.0261862], [0.0139156, -0.0255099]]}
roadmap: {nodes: 19, k: 3, seed: 224, sampler: uniform, resolution: 0.0478639}
start: {q: [0.45031, -2.11766]}
goal: {q: [1.35475, 0.633969]}
planner: dstar
events:
  - {name: e0, at: {distance: 0.0573469}, move_obstacle: {name: o0, xyz: [0.667131, -0.0200753, 0]}}
)",
                                   "sensed.yaml");
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  checkRun(s, *setup, r);
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_NE(r.replans[0].motion, TrajectoryStatus::RestToRest) << r.replans[0].reason;
}

TEST(Events, AContinuingMotionRecordsTheRouteItKeeps) {
  // A crate appears off the smooth motion of a 2-link arm, and no new motion from its moving
  // state joins the route within the time it has: the arm keeps its motion. The replan's record
  // shows the route the arm keeps from the node it passed (what it executes), priced in the new
  // world, not the search's path from the attached moving state.
  const Scenario s = parseScenario(R"(
name: continuing
robot: {lengths: [0.4562, 0.5967], masses: [1.5, 0.5], radius: 0.04}
roadmap: {nodes: 40, k: 5, seed: 400, sampler: uniform, resolution: 0.05}
start: {q: [-0.2605, 0.7601]}
goal: {q: [0.7173, 2.2037]}
events:
  - {name: crate, at: {path_index: 1}, add_obstacle: {name: crate, xyz: [-0.3455, -0.3665, 0],
     shape: box, size: [0.1078, 0.1078, 1]}}
)",
                                   "continuing.yaml");
  const auto setup = prepare(s);
  const RunResult r = execute(s, *setup, s.planner);
  checkRun(s, *setup, r);
  ASSERT_EQ(r.replans.size(), 1u);
  const ReplanRecord& rec = r.replans[0];
  ASSERT_EQ(rec.motion, TrajectoryStatus::Continuing) << rec.reason;
  ASSERT_FALSE(rec.path.empty());
  EXPECT_EQ(rec.path.front(), rec.at);
  const auto from = std::find(r.executed_path.begin(), r.executed_path.end(), rec.at);
  ASSERT_NE(from, r.executed_path.end());
  EXPECT_EQ(rec.path, std::vector<NodeId>(from, r.executed_path.end()));
  double cost = 0.0;
  for (size_t k = 1; k < rec.path.size(); ++k)
    cost += r.roadmap.cost[static_cast<size_t>(r.roadmap.findEdge(rec.path[k - 1], rec.path[k]))];
  EXPECT_EQ(rec.cost, cost);
  EXPECT_TRUE(std::isfinite(rec.cost));
}

TEST(Events, ApplyEffectEditsTheWorld) {
  World w;
  Obstacle b;
  b.name = "b";
  b.shape.kind = Shape::Kind::Prism;
  b.shape.polygon = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  b.shape.height = 1.0;
  w.obstacles.push_back(b);
  EventEffect grow;
  grow.kind = EventEffect::Kind::ResizeObstacle;
  grow.target = "b";
  grow.scale = 2.0;
  applyEffect(w, grow);
  EXPECT_NEAR(w.obstacles[0].shape.polygon[0].x(), -0.5, 1e-15);  // about the centroid
  EXPECT_NEAR(w.obstacles[0].shape.height, 2.0, 1e-15);
  EventEffect gone;
  gone.kind = EventEffect::Kind::RemoveObstacle;
  gone.target = "b";
  EXPECT_EQ(eventShape(w, gone).polygon.size(), 4u);
  applyEffect(w, gone);
  EXPECT_TRUE(w.obstacles.empty());
  EXPECT_THROW(applyEffect(w, gone), Error);
}

TEST(Events, ObstacleBetweenCheckPointsIsSensed) {
  // A 1 mm ball placed where the tip's cap grazes it 0.2 mm deep half-way between two sensing
  // check points of the first edge (where the tip moves fastest): at the check points it is
  // centimetres away (a coarse resolution of 0.1 rad), yet a 1 mm distance trigger must fire
  // before the arm gets there, and the executed motion never touches it.
  int tried = 0, reached = 0;
  for (std::uint64_t seed = 1; seed <= 12 && reached < 3; ++seed) {
    Scenario s = parseScenario(
        "name: grain\nrobot: {lengths: [0.5, 0.4], masses: [1, 1], radius: 0.02}\n"
        "simulation: {energy: false}\nroadmap: {nodes: 60, k: 8, resolution: 0.1, seed: " +
            std::to_string(seed) + "}\nstart: {q: [0.0, 0.3]}\ngoal: {q: [2.6, 0.3]}\n",
        "grain.yaml");
    const auto setup = prepare(s);
    const RunResult plain = execute(s, *setup, PlannerKind::MPDStarLite);
    ASSERT_TRUE(plain.reachedGoal());
    if (plain.executed.size() < 2) continue;
    const Roadmap& rm = plain.roadmap;
    const Eigen::VectorXd q0 = rm.configs.col(plain.executed[0].from);
    const Eigen::VectorXd dq = rm.configs.col(plain.executed[0].to) - q0;
    const int steps = CollisionChecker::checkSegments(dq, s.roadmap.resolution);
    const RobotModel& arm = *setup->model;
    const int n = arm.dof();
    Workspace ws(arm);
    auto tipAt = [&](double t) {  // the last joint's origin, and the link's axis there
      forwardKinematics(arm, ws, Eigen::VectorXd(q0 + dq * t));
      const Eigen::Vector3d a = ws.o[static_cast<size_t>(n - 1)], b = ws.o[static_cast<size_t>(n)];
      return std::pair{b, Eigen::Vector3d((b - a).normalized())};
    };
    if (steps < 6) continue;
    int fastest = 0;  // the check interval in the middle third where the tip moves most
    double most = 0.0;
    for (int k = steps / 3; k < 2 * steps / 3; ++k) {
      const double d = (tipAt(double(k + 1) / steps).first - tipAt(double(k) / steps).first).norm();
      if (d > most) most = d, fastest = k;
    }
    const auto [b, axis] = tipAt((fastest + 0.5) / steps);
    const double radius = arm.joint(n - 1).geometry.radius;
    Event ev;
    ev.name = "grain";
    ev.trigger.kind = EventTrigger::Kind::Distance;
    ev.trigger.distance = 0.001;
    ev.effect.kind = EventEffect::Kind::AddObstacle;
    ev.effect.obstacle.name = "grain";
    ev.effect.obstacle.shape.kind = Shape::Kind::Sphere;
    ev.effect.obstacle.shape.radius = 0.0005;
    ev.effect.obstacle.shape.pose.translation() = b + axis * (radius + 0.0003);
    ev.location = "test";
    s.events = {ev};
    // At the sensing check points of the first edge it is farther than the trigger distance.
    World only;
    only.obstacles.push_back(ev.effect.obstacle);
    const CollisionChecker grain(arm, only);
    CollisionWorkspace gws(grain);
    double at_points = 1e9;
    for (int k = 0; k <= steps; ++k)
      at_points = std::min(at_points, grain.clearance(gws, q0 + dq * (double(k) / steps)));
    if (at_points <= 0.005) continue;
    ++tried;
    const auto setup2 = prepare(s);
    const RunResult r = execute(s, *setup2, PlannerKind::MPDStarLite);
    ASSERT_EQ(r.fired.size(), 1u) << "seed " << seed << ": the grain was never sensed";
    if (!r.reachedGoal()) continue;  // the grain left no way past it (padding): safe too
    ++reached;
    checkRun(s, *setup2, r);
  }
  EXPECT_GE(tried, 3);
  EXPECT_GE(reached, 2);
}
