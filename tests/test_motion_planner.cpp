// MotionPlanner: world updates against a full re-check, hazards and costs recomputed from
// scratch and Dijkstra; a newly covered node is avoided; attached start and goal
// configurations; budgets; misuse; edge references against the quintic's derivatives.
#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/search/detail/astar.hpp"
#include "planner_oracle.hpp"

using namespace armplan;
using armplan::test::dijkstraCost;
using armplan::test::expectFullRecheck;
using armplan::test::expectLikeFresh;

namespace {

RobotModel planar3() {
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  for (auto& j : spec.joints) {
    j.limits.velocity = 3.0;  // short edges keep the simulations quick
    j.limits.acceleration = 6.0;
  }
  return RobotModel(spec);
}

std::unique_ptr<EdgeSimulator> thesisSim(const RobotModel& arm) {
  SimulationParams sp;
  sp.dt = 2e-3;
  return std::make_unique<EdgeSimulator>(
      arm,
      std::vector<MotorParams>(static_cast<size_t>(arm.dof()), motorPreset(MotorPreset::Thesis)),
      ControllerParams{}, sp);
}

Obstacle box(const std::string& name, double x, double y, double sx, double sy) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::Box;
  o.shape.pose = Eigen::Translation3d(x, y, 0.0) * Eigen::Isometry3d::Identity();
  o.shape.size = Eigen::Vector3d(sx, sy, 1.0);
  return o;
}

Obstacle sphere(const std::string& name, const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::Sphere;
  o.shape.pose = Eigen::Translation3d(c) * Eigen::Isometry3d::Identity();
  o.shape.radius = r;
  return o;
}

const Eigen::Vector3d kStart(-2.0, 0.5, 0.3), kGoal(-0.3, -0.6, 0.4);

bool denseFree(const MotionPlanner& s, const std::vector<NodeId>& path) {
  const CollisionChecker exact(s.model(), s.world());
  CollisionWorkspace ws(exact);
  for (size_t k = 1; k < path.size(); ++k)
    if (!exact
             .checkMotion(ws, s.roadmap().configs.col(path[k - 1]),
                          s.roadmap().configs.col(path[k]), s.options().roadmap.resolution / 20.0)
             .valid)
      return false;
  return true;
}

}  // namespace

TEST(MotionPlanner, NewlyCoveredNodeIsAvoided) {
  // A small sphere placed where a node on the planned path puts the arm's tip: the node is
  // blocked, and the replan goes around it along edges that a dense re-check accepts.
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 200;
  opt.costs = {0.0, 1.0, 0.0};  // shortest paths: long enough to cross interior nodes
  int covered = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    opt.roadmap.seed = seed;
    MotionPlanner s(arm, nullptr, World{}, kStart, kGoal, opt);
    const PlanResult first = s.plan();
    ASSERT_TRUE(first.found());
    if (first.path.size() < 3) continue;
    const NodeId u = first.path[first.path.size() / 2];
    Workspace ws(arm);
    forwardKinematics(arm, ws, s.roadmap().configs.col(u));
    const WorldUpdate up = s.addObstacle(sphere("probe", tipPose(arm, ws).translation(), 0.01));
    EXPECT_NE(std::find(up.nodes_blocked.begin(), up.nodes_blocked.end(), u),
              up.nodes_blocked.end());
    EXPECT_FALSE(s.roadmap().node_free[static_cast<size_t>(u)]);
    const PlanResult again = s.plan();
    if (!again.found()) continue;
    ++covered;
    EXPECT_EQ(std::find(again.path.begin(), again.path.end(), u), again.path.end());
    EXPECT_TRUE(denseFree(s, again.path)) << "seed " << seed;
    EXPECT_NEAR(again.cost, dijkstraCost(s), 1e-9);
    expectLikeFresh(s, "seed " + std::to_string(seed));
  }
  EXPECT_GE(covered, 4);
}

TEST(MotionPlanner, RandomWorldUpdatesMatchAFreshRecheckAndDijkstra) {
  const RobotModel arm = planar3();
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.2, 1.2), r(0.03, 0.25);
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  opt.roadmap.k = 6;
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar}) {
    opt.planner = kind;
    World w;
    w.obstacles.push_back(box("wall", 0.8, 0.6, 0.15, 0.5));
    MotionPlanner s(arm, thesisSim(arm), w, kStart, kGoal, opt);
    int next = 0, simulated = 0, changed = 0;
    for (int step = 0; step < 24; ++step) {
      const int what = static_cast<int>(rng() % 6);
      const std::string any = s.world().obstacles.empty()
                                  ? ""
                                  : s.world().obstacles[rng() % s.world().obstacles.size()].name;
      WorldUpdate up;
      if (what == 0 || any.empty()) {
        up = s.addObstacle(sphere("s" + std::to_string(next++), {u(rng), u(rng), 0.0}, r(rng)));
      } else if (what == 1) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translation() = Eigen::Vector3d(u(rng), u(rng), 0.0);
        up = s.moveObstacle(any, pose);
      } else if (what == 2) {
        Shape sh = s.world().obstacles[*s.world().findObstacle(any)].shape;
        sh.radius *= 1.5;
        sh.size *= 1.5;
        up = s.reshapeObstacle(any, sh);
      } else if (what == 3) {
        up = s.removeObstacle(any);
      } else if (what == 4 || s.world().hazards.empty()) {
        HazardZone z;
        z.name = "z" + std::to_string(next++);
        z.shape = sphere("", {u(rng), u(rng), 0.0}, r(rng)).shape;
        z.multiplier = 1.5 + (rng() % 3);
        z.forbidden = rng() % 4 == 0;
        up = s.addHazard(z);
      } else {
        up = s.removeHazard(s.world().hazards.front().name);
      }
      simulated += up.energies_simulated;
      changed += static_cast<int>(up.cost_changed.size());
      (void)s.setStart(static_cast<NodeId>(rng() % 3 == 0 ? rng() % 80 : s.start()));
      const PlanResult p = s.plan();
      const double truth = dijkstraCost(s);
      if (std::isinf(truth)) {
        EXPECT_EQ(p.status, PlanStatus::NoPath);
      } else {
        ASSERT_TRUE(p.found());
        EXPECT_NEAR(p.cost, truth, 1e-9 * std::max(1.0, truth));
        EXPECT_TRUE(denseFree(s, p.path));
      }
      expectLikeFresh(s, s.planner().name() + " step " + std::to_string(step));
      if (HasFatalFailure()) return;
      EXPECT_GE(s.lastStats().world_updates, 1);
    }
    EXPECT_GT(simulated, 0);  // removals and moves freed edges that then got energies
    EXPECT_GT(changed, 50);
  }
}

TEST(MotionPlanner, AttachesStartAndGoalConfigurations) {
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 120;
  MotionPlanner s(arm, thesisSim(arm), World{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}}, kStart, kGoal,
                  opt);
  const int base = s.numNodes();
  const PlanResult first = s.plan();
  ASSERT_TRUE(first.found());
  ASSERT_GE(first.path.size(), 2u);
  // Part-way along the first edge, as after a stop.
  const Eigen::VectorXd a = s.roadmap().configs.col(first.path[0]);
  const Eigen::VectorXd b = s.roadmap().configs.col(first.path[1]);
  const AttachResult at = s.setStart(Eigen::VectorXd(a + 0.4 * (b - a)));
  ASSERT_EQ(at.status, AttachStatus::Attached);
  EXPECT_EQ(at.node, base);
  EXPECT_EQ(s.start(), base);
  EXPECT_GT(at.free_edges, 0);
  EXPECT_GT(at.seconds, 0.0);
  EXPECT_EQ(s.lastAttach().node, at.node);
  EXPECT_EQ(s.lastAttach().seconds, at.seconds);
  const PlanResult p = s.plan();
  ASSERT_TRUE(p.found());
  EXPECT_EQ(p.path.front(), base);
  EXPECT_NEAR(p.cost, dijkstraCost(s), 1e-9);
  expectLikeFresh(s, "start attached");
  for (const PathEdge& e : s.pathEdges(p.path)) EXPECT_TRUE(std::isfinite(e.energy));

  // A goal configuration too; then world changes reach attached nodes and edges.
  const AttachResult g = s.setGoal(Eigen::VectorXd(Eigen::Vector3d(-0.2, -0.7, 0.5)));
  ASSERT_EQ(g.status, AttachStatus::Attached);
  EXPECT_EQ(s.numNodes(), base + 2);
  EXPECT_EQ(s.start(), base);
  EXPECT_EQ(s.goal(), g.node);
  Workspace ws(arm);
  forwardKinematics(arm, ws, s.roadmap().configs.col(s.goal()));
  (void)s.addObstacle(sphere("on_goal", tipPose(arm, ws).translation(), 0.02));
  EXPECT_FALSE(s.roadmap().node_free[static_cast<size_t>(s.goal())]);
  EXPECT_EQ(s.plan().status, PlanStatus::NoPath);
  (void)s.removeObstacle("on_goal");
  expectLikeFresh(s, "goal attached, covered, cleared");
  const PlanResult q = s.plan();
  ASSERT_TRUE(q.found());
  EXPECT_NEAR(q.cost, dijkstraCost(s), 1e-9);

  // A new start replaces the attached one; the goal stays.
  const AttachResult again = s.setStart(Eigen::VectorXd(b));
  ASSERT_EQ(again.status, AttachStatus::Attached);
  EXPECT_EQ(s.numNodes(), base + 2);
  EXPECT_EQ(s.roadmap().configs.col(s.goal()), Eigen::Vector3d(-0.2, -0.7, 0.5));
  expectLikeFresh(s, "start re-attached");
  const double replanned = s.plan().cost;  // lazy: the path's edges simulated, then Dijkstra
  EXPECT_NEAR(replanned, dijkstraCost(s), 1e-9);

  // Refusals change nothing.
  EXPECT_EQ(s.setStart(Eigen::VectorXd(Eigen::Vector3d(0.8, 0.0, 0.0))).status,
            AttachStatus::InCollision);  // the arm lies along x through the wall
  EXPECT_EQ(s.setStart(Eigen::VectorXd(Eigen::Vector3d(9.0, 0.0, 0.0))).status,
            AttachStatus::OutsideLimits);
  EXPECT_EQ(s.setStart(Eigen::VectorXd(Eigen::Vector2d(0.0, 0.0))).status, AttachStatus::WrongSize);
  EXPECT_EQ(s.numNodes(), base + 2);
}

TEST(MotionPlanner, KeptAttachmentsKeepEveryEdgeArray) {
  // With nominal energies (fast evaluation), a goal attached, then a start attached: the goal's
  // edges keep every array entry they had, the nominal-energy flag included, and the planner
  // still equals Dijkstra.
  const RobotModel arm = planar3();
  SimulationParams sp;
  sp.dt = 2e-3;
  sp.evaluation = EnergyEvaluation::Fast;
  auto sim = std::make_unique<EdgeSimulator>(
      arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)), ControllerParams{}, sp);
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  MotionPlanner s(arm, std::move(sim), World{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}}, kStart, kGoal,
                  opt);
  const int base_edges = s.roadmap().numEdges();
  ASSERT_EQ(s.setGoal(Eigen::VectorXd(Eigen::Vector3d(-0.2, -0.7, 0.5))).status,
            AttachStatus::Attached);
  const Roadmap before = s.roadmap();
  ASSERT_EQ(s.setStart(Eigen::VectorXd(Eigen::Vector3d(-1.9, 0.45, 0.3))).status,
            AttachStatus::Attached);
  const Roadmap& after = s.roadmap();
  int nominal = 0;
  for (EdgeId e = base_edges; e < before.numEdges(); ++e) {
    // The goal's edges keep their endpoints' roles; find each by its base-roadmap end.
    const bool out = before.graph.source(e) == s.goal();
    const NodeId v = out ? before.graph.target(e) : before.graph.source(e);
    const EdgeId now = out ? after.findEdge(s.goal(), v) : after.findEdge(v, s.goal());
    ASSERT_GE(now, 0);
    const auto i = static_cast<size_t>(e), k = static_cast<size_t>(now);
    EXPECT_EQ(after.energy_simulated[k], before.energy_simulated[i]) << "edge " << e;
    EXPECT_EQ(after.energy[k], before.energy[i]) << "edge " << e;
    EXPECT_EQ(after.cost[k], before.cost[i]) << "edge " << e;
    EXPECT_EQ(after.duration[k], before.duration[i]) << "edge " << e;
    nominal += before.collision_free[i] && !before.energy_simulated[i];
  }
  EXPECT_GT(nominal, 0);  // the flag that used to be lost
  expectLikeFresh(s, "goal kept, start attached");
  const double replanned = s.plan().cost;  // lazy: the path's edges simulated, then Dijkstra
  EXPECT_NEAR(replanned, dijkstraCost(s), 1e-9);
}

TEST(MotionPlanner, RegenerativeRoadmapsReloadAndPlanAlike) {
  // With regeneration, joints that lower a link have negative energies. Such a roadmap, taken
  // back untrusted (rechecked), plans the same cost; without regeneration the same negative
  // energies are refused as corrupt.
  const RobotModel arm = planar3();
  auto regenerative = [&](bool on) {
    SimulationParams sp;
    sp.dt = 2e-3;
    sp.evaluation = EnergyEvaluation::Fast;
    sp.regeneration = on;
    sp.regeneration_efficiency = 0.9;
    return std::make_unique<EdgeSimulator>(
        arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)), ControllerParams{}, sp);
  };
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  const World world{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}};
  MotionPlanner built(arm, regenerative(true), world, kStart, kGoal, opt);
  const Roadmap& rm = built.roadmap();
  int negative = 0;
  for (const double e : rm.joint_energy) negative += e < 0.0;
  ASSERT_GT(negative, 0);
  const double cost = built.plan().cost;
  MotionPlanner reloaded(arm, regenerative(true), world, rm, 0, 1, opt);
  EXPECT_EQ(reloaded.plan().cost, cost);
  try {
    MotionPlanner refused(arm, regenerative(false), world, rm, 0, 1, opt);
    ADD_FAILURE() << "negative energies accepted without regeneration";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("negative"), std::string::npos) << e.what();
  }
  // Lazy evaluation on the same roadmap: its bound is on the (non-negative) search costs, and
  // with b over every edge the lazy path costs between the eager optimum and (1 + b) times it.
  auto with = [&](EnergyEvaluation ev) {
    auto sim = regenerative(true);
    SimulationParams sp = sim->simulation();
    sp.evaluation = ev;
    return std::make_unique<EdgeSimulator>(arm, sim->motors(), sim->controller(), sp);
  };
  MotionPlanner eager(arm, with(EnergyEvaluation::Eager), world, kStart, kGoal, opt);
  MotionPlanner lazy(arm, with(EnergyEvaluation::Lazy), world, kStart, kGoal, opt);
  ASSERT_EQ(eager.roadmap().numEdges(), lazy.roadmap().numEdges());
  double b_all = 0.0;
  for (size_t e = 0; e < eager.roadmap().cost.size(); ++e)
    if (std::isfinite(eager.roadmap().cost[e]) && eager.roadmap().cost[e] > 0.0)
      b_all = std::max(b_all, lazy.roadmap().cost[e] / eager.roadmap().cost[e] - 1.0);
  const double optimum = eager.plan().cost, found = lazy.plan().cost;
  EXPECT_GT(lazy.lazilySimulatedEdges(), 0);
  EXPECT_GE(lazy.lazySuboptimalityBound(), 0.0);
  EXPECT_LE(lazy.lazySuboptimalityBound(), b_all + 1e-12);
  EXPECT_GE(found, optimum * (1.0 - 1e-11));
  EXPECT_LE(found, optimum * (1.0 + b_all + 1e-11));
}

TEST(MotionPlanner, LazyEvaluationGivesTheSameResultsForAnyThreadCount) {
  // Without a deadline, a planner with two threads simulates two path edges at a time: every
  // energy, cost and path equals the one-thread planner's, through obstacles on the path.
  const RobotModel arm = planar3();
  auto lazySim = [&] {
    SimulationParams sp;
    sp.dt = 2e-3;
    sp.evaluation = EnergyEvaluation::Lazy;
    return std::make_unique<EdgeSimulator>(
        arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)), ControllerParams{}, sp);
  };
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 150;
  opt.roadmap.k = 6;
  const World world{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}};
  const Eigen::Vector3d start(-2.6, 0.4, 0.3), goal(2.4, -0.6, 0.4);
  opt.roadmap.threads = 1;
  MotionPlanner one(arm, lazySim(), world, start, goal, opt);
  opt.roadmap.threads = 2;
  MotionPlanner two(arm, lazySim(), world, start, goal, opt);
  Workspace ws(arm);
  int simulated = 0;
  for (int step = 0; step < 8; ++step) {
    const PlanResult a = one.plan(), b = two.plan();
    ASSERT_EQ(a.status, b.status) << "step " << step;
    EXPECT_EQ(a.path, b.path) << "step " << step;
    EXPECT_EQ(a.cost, b.cost) << "step " << step;
    EXPECT_EQ(one.roadmap().energy, two.roadmap().energy) << "step " << step;
    EXPECT_EQ(one.roadmap().joint_energy, two.roadmap().joint_energy) << "step " << step;
    EXPECT_EQ(one.roadmap().cost, two.roadmap().cost) << "step " << step;
    EXPECT_EQ(one.lazilySimulatedEdges(), two.lazilySimulatedEdges()) << "step " << step;
    simulated = two.lazilySimulatedEdges();
    // On the path's middle node, so the next path takes edges not simulated yet.
    if (b.path.size() < 3) break;
    forwardKinematics(arm, ws, two.roadmap().configs.col(b.path[b.path.size() / 2]));
    const Obstacle o = sphere("s" + std::to_string(step), tipPose(arm, ws).translation(), 0.02);
    (void)one.addObstacle(o);
    (void)two.addObstacle(o);
  }
  EXPECT_GT(simulated, 10);
}

TEST(MotionPlanner, BudgetedPlansResumeToTheUnboundedCost) {
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 150;
  opt.energy_heuristic = false;  // h = 0 (costs are lengths): a search of many expansions
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar}) {
    opt.planner = kind;
    MotionPlanner s(arm, nullptr, World{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}}, kStart, kGoal,
                    opt);
    std::vector<NodeId> path;
    SearchBudget one;
    one.max_expansions = 1;
    int calls = 1;
    while (s.plan(path, one) == PlanStatus::BudgetExhausted) ++calls;
    EXPECT_GT(calls, 5);
    EXPECT_NEAR(s.lastCost(), dijkstraCost(s), 1e-9);
    (void)s.addObstacle(box("late", -0.2, 0.9, 0.3, 0.3));
    SearchBudget past;
    past.deadline = std::chrono::steady_clock::now();  // already over: 4 expansions at most
    PlanStatus st = s.plan(path, past);
    EXPECT_LE(s.lastStats().search.expansions, 4);
    while (st == PlanStatus::BudgetExhausted) st = s.plan(path, one);
    if (std::isfinite(dijkstraCost(s))) {
      EXPECT_NEAR(s.lastCost(), dijkstraCost(s), 1e-9);
    }
  }
}

TEST(MotionPlanner, MisuseThrowsOrFailsAndChangesNothing) {
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 60;
  MotionPlanner s(arm, nullptr, World{{box("wall", 0.8, 0.6, 0.15, 0.5)}, {}}, kStart, kGoal, opt);
  const std::vector<double> costs = s.roadmap().cost;
  EXPECT_THROW((void)s.addObstacle(box("wall", 0, 0, 1, 1)), Error);  // duplicate name
  EXPECT_THROW((void)s.removeObstacle("nothing"), Error);
  Shape bad = s.world().obstacles[0].shape;
  bad.size.x() = -1.0;
  EXPECT_THROW((void)s.reshapeObstacle("wall", bad), Error);
  EXPECT_THROW((void)s.removeHazard("nothing"), Error);
  EXPECT_EQ(s.world().obstacles.size(), 1u);
  EXPECT_EQ(s.world().obstacles[0].shape.size.x(), 0.15);
  EXPECT_EQ(s.roadmap().cost, costs);
  const std::vector<EdgeCostChange> mixed{{0, 2.0}, {1, std::nan("")}};
  EXPECT_FALSE(s.setEdgeCosts(mixed));
  const std::vector<EdgeCostChange> negative{{0, 2.0}, {1, -1.0}};
  EXPECT_FALSE(s.setEdgeCosts(negative));
  const std::vector<EdgeCostChange> unknown{{0, 2.0}, {s.roadmap().numEdges(), 1.0}};
  EXPECT_FALSE(s.setEdgeCosts(unknown));
  EXPECT_EQ(s.roadmap().cost, costs);
  EXPECT_EQ(s.planner().edgeCost(0), costs[0]);
  EXPECT_FALSE(s.setStart(NodeId{-1}));
  EXPECT_FALSE(s.setStart(NodeId{s.numNodes()}));
  EXPECT_FALSE(s.setGoal(NodeId{s.numNodes()}));
}

TEST(MotionPlanner, EdgeReferenceIsTheQuinticSampledAtTheRate) {
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 40;
  MotionPlanner s(arm, thesisSim(arm), World{}, kStart, kGoal, opt);
  const PlanResult p = s.plan();
  ASSERT_TRUE(p.found());
  const std::vector<PathEdge> edges = s.pathEdges(p.path);
  ASSERT_FALSE(edges.empty());
  const double rate = 1000.0;
  const EdgeReference ref = s.edgeReference(edges[0].edge, rate);
  const Eigen::VectorXd q0 = s.roadmap().configs.col(edges[0].from);
  const Eigen::VectorXd q1 = s.roadmap().configs.col(edges[0].to);
  const auto last = static_cast<Eigen::Index>(ref.t.size()) - 1;
  EXPECT_EQ(ref.t.front(), 0.0);
  EXPECT_LT(ref.t.back() - ref.t[ref.t.size() - 2], 1.0 / rate + 1e-12);
  EXPECT_LT((ref.q.col(0) - q0).norm(), 1e-12);
  EXPECT_LT((ref.q.col(last) - q1).norm(), 1e-12);
  EXPECT_LT(ref.qd.col(0).norm() + ref.qd.col(last).norm(), 1e-9);
  for (Eigen::Index k = 1; k + 1 < last; ++k) {  // central differences on the uniform part
    const Eigen::VectorXd fd = (ref.q.col(k + 1) - ref.q.col(k - 1)) * (rate / 2.0);
    EXPECT_LT((fd - ref.qd.col(k)).norm(), 1e-4) << "sample " << k;
  }
  EXPECT_THROW((void)s.edgeReference(edges[0].edge, 0.0), Error);
  EXPECT_THROW((void)s.edgeReference(-1, rate), Error);
}
