// The MotionPlanner's contracts at its edges: roadmaps handed over without energies, costs
// without a simulator, ids across attaches, cost overrides below the heuristic's bound, budgets
// over cost changes, and numeric traps in its inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/search/detail/astar.hpp"
#include "planner_oracle.hpp"
#include "roadmap_fixtures.hpp"

using namespace armplan;
using armplan::test::boxAt;
using armplan::test::dijkstraCost;

namespace {

const Eigen::Vector3d kStart(-2.0, 0.5, 0.3), kGoal(-0.3, -0.6, 0.4);

std::unique_ptr<EdgeSimulator> sim(const RobotModel& arm,
                                   EnergyEvaluation ev = EnergyEvaluation::Fast) {
  return std::make_unique<EdgeSimulator>(armplan::test::thesisSim(arm, ev));
}

World wall() {
  return World{{boxAt("wall", 0.8, 0.6, 0.15, 0.5)}, {}};
}

}  // namespace

TEST(PlannerContracts, RoadmapWithoutEnergiesIsSimulatedWhenHandedWithASimulator) {
  // A roadmap built without a simulator, handed to a planner with one: every free edge gets
  // its energy (trusted or not), the plan equals a planner that built the same roadmap with
  // energies, and edges a later removal frees are simulated and priced finitely.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  const World world = wall();
  const CollisionChecker checker(arm, world);
  const Roadmap bare = buildRoadmap(checker, opt.roadmap, {kStart, kGoal});
  ASSERT_FALSE(bare.has_energy);
  MotionPlanner reference(arm, sim(arm), world, kStart, kGoal, opt);
  ASSERT_EQ(reference.roadmap().numEdges(), bare.numEdges());
  for (RoadmapTrust trust : {RoadmapTrust::Recheck, RoadmapTrust::Checked}) {
    MotionPlanner s(arm, sim(arm), world, bare, 0, 1, opt, trust);
    const Roadmap& rm = s.roadmap();
    ASSERT_TRUE(rm.has_energy);
    for (EdgeId e = 0; e < rm.numEdges(); ++e) {
      const auto i = static_cast<size_t>(e);
      if (rm.collision_free[i] && rm.energy_status[i] == EdgeStatus::Ok) {
        ASSERT_TRUE(std::isfinite(rm.energy[i])) << "edge " << e;
        ASSERT_EQ(rm.cost[i], reference.roadmap().cost[i]) << "edge " << e;
      }
    }
    EXPECT_EQ(s.plan().cost, reference.plan().cost);
    const WorldUpdate u = s.removeObstacle("wall");
    ASSERT_FALSE(u.edges_freed.empty());
    for (const EdgeId e : u.edges_freed)
      if (rm.energy_status[static_cast<size_t>(e)] == EdgeStatus::Ok) {
        EXPECT_TRUE(std::isfinite(rm.cost[static_cast<size_t>(e)])) << "freed edge " << e;
      }
    EXPECT_NEAR(s.plan().cost, dijkstraCost(s), 1e-9);
  }
}

TEST(PlannerContracts, WithoutASimulatorDefaultWeightsPriceByLength) {
  // No simulator and the default weights (energy only): costs are the edges' lengths, not 0,
  // so the plan is the shortest path; an explicit time weight is kept as given.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  MotionPlanner s(arm, nullptr, wall(), kStart, kGoal, opt);
  const Roadmap& rm = s.roadmap();
  EXPECT_EQ(s.options().costs.energy, 0.0);
  EXPECT_EQ(s.options().costs.length, 1.0);
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    if (rm.collision_free[i]) {
      ASSERT_GT(rm.cost[i], 0.0);
      ASSERT_EQ(rm.cost[i], rm.length[i]) << "edge " << e;
    }
  }
  const PlanResult p = s.plan();
  ASSERT_TRUE(p.found());
  EXPECT_GT(p.cost, 0.0);
  EXPECT_NEAR(p.cost, dijkstraCost(s), 1e-12);
  opt.costs = {1.0, 0.0, 2.0};
  MotionPlanner timed(arm, nullptr, wall(), kStart, kGoal, opt);
  for (EdgeId e = 0; e < timed.roadmap().numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    if (timed.roadmap().collision_free[i]) {
      ASSERT_EQ(timed.roadmap().cost[i], 2.0 * timed.roadmap().duration[i]);
    }
  }
}

TEST(PlannerContracts, CostOverridesBelowTheHeuristicBoundAreRefused) {
  // The energy heuristic bounds every edge's cost from below; an override under that bound
  // would make the search return a path that is not the optimum. Such batches are refused as
  // a whole; overrides at the bound are taken and the plan stays Dijkstra's optimum.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  opt.costs.length = 0.01;  // every edge's floor > 0 (energy alone bounds only rising edges)
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite, PlannerKind::AStar}) {
    opt.planner = kind;
    MotionPlanner s(arm, sim(arm), wall(), kStart, kGoal, opt);
    const PlanResult first = s.plan();
    ASSERT_TRUE(first.found());
    ASSERT_GE(first.path.size(), 2u);
    const std::vector<double> costs = s.roadmap().cost;
    int positive = 0;
    for (EdgeId e = 0; e < s.roadmap().numEdges(); ++e) {
      const double floor = s.edgeCostFloor(e);
      ASSERT_LE(floor, costs[static_cast<size_t>(e)] * (1.0 + 1e-12)) << "edge " << e;
      positive += floor > 0.0;
    }
    ASSERT_EQ(positive, s.roadmap().numEdges());
    // Every edge of the path at its floor, one of them under it: refused, nothing changed.
    std::vector<EdgeCostChange> batch;
    for (size_t k = 1; k < first.path.size(); ++k) {
      const EdgeId e = s.roadmap().findEdge(first.path[k - 1], first.path[k]);
      batch.push_back({e, s.edgeCostFloor(e)});
    }
    std::vector<EdgeCostChange> under = batch;
    auto highest = std::max_element(under.begin(), under.end(),
                                    [](auto& a, auto& b) { return a.cost < b.cost; });
    ASSERT_GT(highest->cost, 0.0);
    highest->cost *= 0.5;
    EXPECT_FALSE(s.setEdgeCosts(under));
    EXPECT_EQ(s.roadmap().cost, costs);
    ASSERT_TRUE(s.setEdgeCosts(batch));
    const PlanResult again = s.plan();
    ASSERT_TRUE(again.found());
    EXPECT_NEAR(again.cost, dijkstraCost(s), 1e-9 * again.cost);
    EXPECT_LE(again.cost, first.cost);
  }
}

TEST(PlannerContracts, TheBudgetCoversApplyingCostChanges) {
  // A batch of changes is applied within the budget: one unit per change, resumed by the next
  // calls, and the plan they reach is Dijkstra's optimum over the changed costs.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 150;
  for (PlannerKind kind : {PlannerKind::MPDStarLite, PlannerKind::DStarLite}) {
    opt.planner = kind;
    MotionPlanner s(arm, nullptr, wall(), kStart, kGoal, opt);
    ASSERT_TRUE(s.plan().found());
    std::vector<EdgeCostChange> batch;
    for (EdgeId e = 0; e < s.roadmap().numEdges(); e += 7) {
      const double c = s.roadmap().cost[static_cast<size_t>(e)];
      if (std::isfinite(c)) batch.push_back({e, 3.0 * c});
    }
    ASSERT_GT(batch.size(), 100u);
    ASSERT_TRUE(s.setEdgeCosts(batch));
    SearchBudget two;
    two.max_expansions = 2;
    std::vector<NodeId> path;
    int calls = 1;
    PlanStatus st;
    while ((st = s.plan(path, two)) == PlanStatus::BudgetExhausted) {
      const SearchStats& w = s.lastStats().search;
      ASSERT_LE(w.expansions + w.changes_applied, 2) << "call " << calls;
      ++calls;
    }
    EXPECT_GE(calls, static_cast<int>(batch.size()) / 2);
    ASSERT_EQ(st, PlanStatus::Found);
    EXPECT_NEAR(s.lastCost(), dijkstraCost(s), 1e-9 * s.lastCost());
    // A deadline already past: at most 4 units, then the rest in later calls.
    ASSERT_TRUE(s.setEdgeCosts(batch));  // the same costs: no change to apply
    std::vector<EdgeCostChange> back = batch;
    for (EdgeCostChange& c : back) c.cost /= 3.0;
    ASSERT_TRUE(s.setEdgeCosts(back));
    SearchBudget past;
    past.deadline = std::chrono::steady_clock::now();
    EXPECT_EQ(s.plan(path, past), PlanStatus::BudgetExhausted);
    EXPECT_LE(s.lastStats().search.changes_applied + s.lastStats().search.expansions, 4);
    while (s.plan(path, two) == PlanStatus::BudgetExhausted) {
    }
    EXPECT_NEAR(s.lastCost(), dijkstraCost(s), 1e-9 * s.lastCost());
  }
}

TEST(PlannerContracts, AttachReturnsTheIdsItRenumbers) {
  // Base ids never change; an attach reports its node and edge range, and the kept attachment
  // of the other role is found again through start() / goal() with the same data.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 60;
  MotionPlanner s(arm, sim(arm), wall(), kStart, kGoal, opt);
  const std::vector<double> base_costs(s.roadmap().cost.begin(),
                                       s.roadmap().cost.begin() + s.baseEdges());
  auto expectRange = [&](const AttachResult& r, const std::string& what) {
    ASSERT_EQ(r.status, AttachStatus::Attached) << what;
    ASSERT_EQ(r.edges, 2 * opt.attach_neighbours) << what;
    for (EdgeId e = r.first_edge; e < r.first_edge + r.edges; ++e) {
      const bool out = (e - r.first_edge) % 2 == 0;
      EXPECT_EQ(out ? s.roadmap().graph.source(e) : s.roadmap().graph.target(e), r.node) << what;
      EXPECT_LT(out ? s.roadmap().graph.target(e) : s.roadmap().graph.source(e), s.baseNodes());
    }
  };
  const AttachResult a = s.setStart(Eigen::VectorXd(Eigen::Vector3d(-1.9, 0.4, 0.2)));
  expectRange(a, "first start");
  const AttachResult g = s.setGoal(Eigen::VectorXd(Eigen::Vector3d(-0.4, -0.5, 0.3)));
  expectRange(g, "goal");
  EXPECT_EQ(s.start(), a.node);  // the kept start stays first
  std::vector<double> goal_costs;
  for (EdgeId e = g.first_edge; e < g.first_edge + g.edges; ++e)
    goal_costs.push_back(s.roadmap().cost[static_cast<size_t>(e)]);
  const AttachResult b = s.setStart(Eigen::VectorXd(Eigen::Vector3d(-1.8, 0.6, 0.1)));
  expectRange(b, "second start");
  EXPECT_NE(s.goal(), g.node);  // renumbered: the kept goal moved first
  EXPECT_EQ(s.goal(), s.baseNodes());
  EXPECT_EQ(b.node, s.baseNodes() + 1);
  EXPECT_EQ(s.roadmap().configs.col(s.goal()), Eigen::Vector3d(-0.4, -0.5, 0.3));
  for (EdgeId k = 0; k < g.edges; ++k)
    EXPECT_EQ(s.roadmap().cost[static_cast<size_t>(s.baseEdges() + k)],
              goal_costs[static_cast<size_t>(k)]);
  EXPECT_TRUE(std::equal(base_costs.begin(), base_costs.end(), s.roadmap().cost.begin()));
  const PlanResult p = s.plan();
  ASSERT_TRUE(p.found());
  EXPECT_EQ(p.path.front(), b.node);
  EXPECT_EQ(p.path.back(), s.goal());
}

TEST(PlannerContracts, NumericTrapsGetClearErrors) {
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 40;
  MotionPlanner s(arm, nullptr, wall(), kStart, kGoal, opt);
  const std::vector<double> costs = s.roadmap().cost;
  // A sheared "rotation" (perception's float matrices gone wrong) is refused.
  Obstacle sheared = boxAt("sheared", 0.0, 1.0, 0.2, 0.2);
  sheared.shape.pose.matrix()(0, 1) = 0.3;
  EXPECT_THROW((void)s.addObstacle(sheared), Error);
  Obstacle rotated = boxAt("rotated", 0.0, 1.0, 0.2, 0.2);
  rotated.shape.pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
                                    .toRotationMatrix()
                                    .cast<float>()
                                    .cast<double>();  // float precision is a rotation still
  EXPECT_NO_THROW((void)s.addObstacle(rotated));
  (void)s.removeObstacle("rotated");
  // Duplicate names in a whole new world: refused before anything changes.
  World twice = wall();
  twice.obstacles.push_back(boxAt("wall", -0.5, 0.9, 0.1, 0.1));
  EXPECT_THROW((void)s.setWorld(twice), Error);
  World zones = wall();
  HazardZone z;
  z.name = "zone";
  z.shape = boxAt("", 0.0, -1.0, 0.2, 0.2).shape;
  zones.hazards = {z, z};
  EXPECT_THROW((void)s.setWorld(zones), Error);
  EXPECT_EQ(s.world().obstacles.size(), 1u);
  EXPECT_TRUE(s.world().hazards.empty());
  EXPECT_EQ(s.roadmap().cost, costs);
  // A tip cell so small that the cell indices would overflow 64 bits.
  PrmParams tiny = opt.roadmap;
  tiny.tip_cell = 1e-300;
  EXPECT_THROW((void)buildRoadmap(CollisionChecker(arm, World{}), tiny, {kStart, kGoal}), Error);
  // A reference so short that the settle phase at its step would need 10^12 steps.
  const EdgeSimulator es = armplan::test::thesisSim(arm);
  EdgeWorkspace ws(es);
  const QuinticProfile blink(kStart, kStart + Eigen::Vector3d::Constant(1e-12), 1e-12);
  EXPECT_THROW((void)es.simulate(ws, blink), Error);
}

TEST(PlannerContracts, LazyEvaluationKeepsToTheDeadlineAndResumes) {
  // Lazy evaluation inside budgeted plan calls: with the deadline already past, every call
  // does at most one slice of simulation work, and the calls together reach the same path,
  // cost and simulated edges as one unbudgeted call, also after a world update.
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  MotionPlanner whole(arm, sim(arm, EnergyEvaluation::Lazy), wall(), kStart, kGoal, opt);
  MotionPlanner sliced(arm, sim(arm, EnergyEvaluation::Lazy), wall(), kStart, kGoal, opt);
  std::vector<NodeId> path;
  path.reserve(static_cast<size_t>(sliced.numNodes()));
  for (int round = 0; round < 2; ++round) {
    const PlanResult expected = whole.plan();
    ASSERT_TRUE(expected.found());
    SearchBudget past;
    int calls = 0;
    PlanStatus st;
    do {
      past.deadline = std::chrono::steady_clock::now();
      st = sliced.plan(path, past);
      ++calls;
      ASSERT_LE(sliced.lastStats().lazy_work, MotionPlanner::kLazySlice) << "call " << calls;
      if (st == PlanStatus::BudgetExhausted) {
        ASSERT_TRUE(path.empty());
      }
    } while (st == PlanStatus::BudgetExhausted && calls < 1000000);
    ASSERT_EQ(st, PlanStatus::Found);
    EXPECT_GT(calls, 20);  // the simulations were spread over many calls
    EXPECT_EQ(path, expected.path) << "round " << round;
    EXPECT_EQ(sliced.lastCost(), expected.cost);
    EXPECT_EQ(sliced.lazilySimulatedEdges(), whole.lazilySimulatedEdges());
    EXPECT_EQ(sliced.roadmap().cost, whole.roadmap().cost);
    for (MotionPlanner* p : {&whole, &sliced})
      (void)p->addObstacle(boxAt("late" + std::to_string(round), -0.2, 0.9 - round, 0.3, 0.3));
  }
}
