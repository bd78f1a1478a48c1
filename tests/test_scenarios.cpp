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

using namespace armplan;

namespace {

std::string path(const std::string& name) {
  return std::string(ARMPLAN_SCENARIO_DIR) + "/" + name + ".yaml";
}

/// The real world while the arm moved in world version `version`: the known world plus every
/// sensing event that had not fired yet (the obstacle was there, the arm did not know it).
World truth(const Scenario& s, const RunResult& r, int version) {
  World w = r.worlds[static_cast<size_t>(version)];
  const size_t fired = static_cast<size_t>(version);  // events applied so far
  std::vector<std::string> done(r.fired.begin(),
                                r.fired.begin() + static_cast<std::ptrdiff_t>(fired));
  for (const Event& e : s.events) {
    if (std::find(done.begin(), done.end(), e.name) != done.end()) continue;
    if (e.trigger.kind != EventTrigger::Kind::Distance) continue;
    if (e.effect.kind == EventEffect::Kind::AddHazard ||
        e.effect.kind == EventEffect::Kind::RemoveObstacle)
      continue;
    applyEffect(w, e.effect);
  }
  return w;
}

void checkRun(const Scenario& s, const Setup& setup, const RunResult& r) {
  ASSERT_TRUE(r.reachedGoal()) << s.name;
  ASSERT_EQ(r.executed_path.front(), setup.start);
  ASSERT_EQ(r.executed_path.back(), setup.goal);
  const Roadmap& rm = r.roadmap;
  const RobotModel& model = *setup.model;
  if (s.energy) {
    EXPECT_TRUE(std::isfinite(r.energy) && r.energy > 0.0) << r.energy;
    for (int j = 0; j < rm.dof; ++j)
      EXPECT_TRUE(std::isfinite(r.joint_energy[j]) && r.joint_energy[j] >= 0.0);
  }
  for (size_t k = 0; k < r.executed.size(); ++k) {
    const ExecutedEdge& ex = r.executed[k];
    if (ex.edge < 0) {  // smooth mode: the motion that joined a new route while moving
      EXPECT_EQ(r.mode, TrajectoryMode::Smooth);
      continue;
    }
    const auto e = static_cast<size_t>(ex.edge);
    if (s.energy) {
      EXPECT_TRUE(std::isfinite(rm.energy[e]) && rm.energy[e] > 0.0) << "edge " << ex.edge;
    }
    // The straight edge is the motion in rest-to-rest mode; a smooth motion leaves it (the legs'
    // check below samples what was executed).
    if (r.mode != TrajectoryMode::RestToRest) continue;
    const World w = truth(s, r, ex.world_version);
    const CollisionChecker checker(model, w, s.collision);
    CollisionWorkspace ws(checker);
    const MotionCheck m = checker.checkMotion(ws, rm.configs.col(ex.from), rm.configs.col(ex.to),
                                              setup.prm.resolution / 10.0);
    EXPECT_TRUE(m.valid) << s.name << ": executed edge " << k << " (" << ex.from << " -> " << ex.to
                         << ") collides when re-checked densely";
    for (const HazardZone& z : w.hazards) {
      if (!z.forbidden) continue;
      World zw;
      zw.obstacles.push_back({z.name, z.shape});
      const CollisionChecker zone(model, zw);
      CollisionWorkspace zws(zone);
      EXPECT_TRUE(zone.checkMotion(zws, rm.configs.col(ex.from), rm.configs.col(ex.to),
                                   setup.prm.resolution)
                      .valid)
          << s.name << ": executed edge " << k << " crosses forbidden zone " << z.name;
    }
  }
  // Smooth mode: the motion as executed (every leg up to where the next took over), sampled
  // every 2 ms, is free of the true world's obstacles and forbidden zones, bare arm.
  for (const ExecutedLeg& leg : r.legs) {
    const World w = truth(s, r, leg.world_version);
    const CollisionChecker checker(model, w, s.collision);
    CollisionWorkspace ws(checker);
    World zones;
    for (const HazardZone& z : w.hazards)
      if (z.forbidden) zones.obstacles.push_back({z.name, z.shape});
    const CollisionChecker zone(model, zones);
    CollisionWorkspace zws(zone);
    const SmoothTrajectory& tr = leg.motion.trajectory;
    Eigen::VectorXd q(rm.dof), qd(rm.dof), qdd(rm.dof);
    for (double t = 0.0; t <= leg.followed; t += 2e-3) {
      tr.sample(t, q, qd, qdd);
      ASSERT_TRUE(checker.isValid(ws, q))
          << s.name << ": leg at " << leg.start_time << " s, t = " << t;
      ASSERT_TRUE(zones.obstacles.empty() || zone.isValid(zws, q))
          << s.name << ": leg at " << leg.start_time << " s enters a forbidden zone, t = " << t;
    }
  }
  if (!s.events.empty()) {
    EXPECT_FALSE(r.replans.empty()) << s.name << ": no event fired";
    EXPECT_EQ(r.fired.size(), s.events.size());
  }
}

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
