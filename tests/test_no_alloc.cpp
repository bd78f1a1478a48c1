// Proves that the dynamics hot path and a MotionPlanner's steady-state replan cycle perform
// no heap allocation, by interposing malloc for this binary (counts every allocation: Eigen,
// std, everything), or under AddressSanitizer through its malloc hook.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <random>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_simulator.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define ARMPLAN_NO_INTERPOSE 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define ARMPLAN_NO_INTERPOSE 1
#endif
#endif

namespace {
std::atomic<long> g_mallocs{0};
}
#ifndef ARMPLAN_NO_INTERPOSE
extern "C" void* __libc_malloc(size_t);
extern "C" void* malloc(size_t size) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#else
// The sanitizer runtime's hook (declared here: GCC does not ship the LLVM header).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*, size_t),
                                                         void (*)(const volatile void*));
namespace {
void countMalloc(const volatile void*, size_t) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
}
[[maybe_unused]] const int g_hooked =
    __sanitizer_install_malloc_and_free_hooks(countMalloc, nullptr);
}  // namespace
#endif

namespace {
/// Whether this build counts allocations (probed through a call the compiler cannot elide).
bool counting() {
  static const bool works = [] {
    void* (*volatile alloc)(size_t) = std::malloc;
    const long before = g_mallocs.load();
    void* p = alloc(64);
    std::free(p);
    return g_mallocs.load() > before;
  }();
  return works;
}
}  // namespace

using namespace armplan;

TEST(NoAlloc, DynamicsHotPath) {
  if (!counting()) GTEST_SKIP() << "this build cannot count allocations";
  {
    for (const RobotSpec& spec :
         {puma560(), generic7Dof(), planarArm({0.4, 0.3, 0.2}, {1, 1, 1})}) {
      const RobotModel model(spec);
      Workspace ws(model);
      const int n = model.dof();
      Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.3), qd = Eigen::VectorXd::Constant(n, 0.2);
      Eigen::VectorXd tau(n), qdd(n), g(n);
      Eigen::MatrixXd M(n, n), C(n, n);
      Matrix6Xd J(6, n);
      const long before = g_mallocs.load();
      double sink = 0.0;
      for (int k = 0; k < 100; ++k) {
        q[0] += 0.01;
        inverseDynamics(model, ws, q, qd, qd, tau);
        massMatrix(model, ws, q, M);
        forwardDynamicsCRBA(model, ws, q, qd, tau, qdd);
        forwardDynamicsABA(model, ws, q, qd, tau, qdd);
        forwardDynamics(model, ws, q, qd, tau, qdd);
        gravityTorques(model, ws, q, g);
        coriolisTorques(model, ws, q, qd, g);
        coriolisMatrix(model, ws, q, qd, C);
        forwardKinematics(model, ws, q);
        tipJacobian(model, ws, J);
        sink += kineticEnergy(model, ws, q, qd) + potentialEnergy(model, ws) + qdd.sum();
      }
      EXPECT_EQ(g_mallocs.load() - before, 0) << spec.name;
      EXPECT_TRUE(std::isfinite(sink));
    }
    // The counter itself works.
    const long before = g_mallocs.load();
    Eigen::VectorXd v(100);
    v.setZero();
    EXPECT_GT(g_mallocs.load() - before, 0);
  }
}

TEST(NoAlloc, EdgeSimulationDoesNotAllocatePerStep) {
  if (!counting()) GTEST_SKIP() << "this build cannot count allocations";
  {
    // A short and a four-times-longer edge must allocate the same (per-edge result vectors only):
    // nothing is allocated per RK4 step once the workspace has seen the longest edge.
    const RobotModel arm(puma560());
    const EdgeSimulator sim(arm, std::vector<MotorParams>(6, motorPreset(MotorPreset::Thesis)));
    EdgeWorkspace ws(sim);
    const Eigen::VectorXd q0 = Puma560Poses::qz();
    Eigen::VectorXd near = q0, far = q0;
    near[0] += 0.02;
    far[0] += 2.4;
    (void)sim.simulate(ws, q0, far);  // grows the reference grid once
    auto count = [&](const Eigen::VectorXd& q1, int& steps) {
      const long before = g_mallocs.load();
      const EdgeResult r = sim.simulate(ws, q0, q1);
      const long used = g_mallocs.load() - before;
      EXPECT_TRUE(r.ok());
      steps = r.steps;
      return used;
    };
    int short_steps = 0, long_steps = 0;
    const long a = count(near, short_steps), b = count(far, long_steps);
    EXPECT_GT(long_steps, 3 * short_steps);
    EXPECT_EQ(a, b);
    EXPECT_LT(a, 40);
  }
}

TEST(NoAlloc, MotionPlannerSteadyStateReplanCycle) {
  const bool counts = counting();  // probed before anything is counted
  // After set-up and a first plan: cost batches, start moves and budgeted replans into a
  // reserved buffer allocate nothing and throw nothing, for every planner.
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  for (auto& j : spec.joints) {
    j.limits.velocity = 3.0;
    j.limits.acceleration = 6.0;
  }
  const RobotModel arm(spec);
  World world;
  Obstacle box;
  box.name = "box";
  box.shape.kind = Shape::Kind::Box;
  box.shape.pose = Eigen::Translation3d(0.7, 0.3, 0.0) * Eigen::Isometry3d::Identity();
  box.shape.size = Eigen::Vector3d(0.2, 0.3, 1.0);
  world.obstacles.push_back(box);
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 150;
  SimulationParams sp;
  sp.dt = 2e-3;
  // Lazy evaluation simulates path edges inside plan: in slices, within deadlines, no allocation.
  for (int mode = 0; mode < 4; ++mode) {
    const PlannerKind kind = mode == 3
                                 ? PlannerKind::MPDStarLite
                                 : std::array{PlannerKind::MPDStarLite, PlannerKind::DStarLite,
                                              PlannerKind::AStar}[static_cast<size_t>(mode)];
    const bool lazy = mode == 3;
    sp.evaluation = lazy ? EnergyEvaluation::Lazy : EnergyEvaluation::Eager;
    opt.planner = kind;
    MotionPlanner planner(arm,
                          std::make_unique<EdgeSimulator>(
                              arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)),
                              ControllerParams{}, sp),
                          world, Eigen::Vector3d(-2.0, 0.5, 0.3), Eigen::Vector3d(-0.3, -0.6, 0.4),
                          opt);
    std::vector<NodeId> path;
    path.reserve(static_cast<size_t>(planner.numNodes()));
    ASSERT_EQ(planner.plan(path), PlanStatus::Found);
    std::mt19937 rng(7);
    std::array<EdgeCostChange, 4> batch{};
    const std::array<EdgeCostChange, 1> bad{{{-1, 1.0}}};
    const auto E = static_cast<unsigned>(planner.roadmap().numEdges());
    int found = 0, exhausted = 0;
    const long before = g_mallocs.load();
    try {
      for (int cycle = 0; cycle < 60; ++cycle) {
        for (EdgeCostChange& c : batch) {
          c.edge = static_cast<EdgeId>(rng() % E);
          const double old = planner.roadmap().cost[static_cast<size_t>(c.edge)];
          c.cost = rng() % 4 == 0
                       ? kInfinity
                       : std::max(planner.edgeCostFloor(c.edge),
                                  (std::isfinite(old) ? old : 1.0) * (0.5 + (rng() % 100) / 50.0));
        }
        if (path.size() > 2) {  // make the current path dearer, so the repair has work to do
          batch[0].edge = planner.roadmap().findEdge(path[path.size() - 2], path.back());
          batch[0].cost = 3.0 * planner.roadmap().cost[static_cast<size_t>(batch[0].edge)];
        }
        if (!planner.setEdgeCosts(batch)) ADD_FAILURE() << "valid batch refused";
        if (planner.setEdgeCosts(bad)) ADD_FAILURE() << "invalid batch accepted";
        if (cycle % 3 == 2 && path.size() > 2) (void)planner.setStart(path[1]);
        SearchBudget budget;
        budget.max_expansions = 1 + cycle % 4;
        if (lazy && cycle % 2 == 0)  // a deadline: the simulations run in slices
          budget.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
        PlanStatus st;
        while ((st = planner.plan(path, budget)) == PlanStatus::BudgetExhausted) ++exhausted;
        found += st == PlanStatus::Found;
        if (st == PlanStatus::NoPath) (void)planner.setStart(planner.goal() == 0 ? 1 : 0);
      }
    } catch (...) {
      ADD_FAILURE() << "the steady-state cycle threw";
    }
    if (counts) {
      EXPECT_EQ(g_mallocs.load() - before, 0) << planner.planner().name() << (lazy ? " lazy" : "");
    }
    EXPECT_GT(found, 20);
    EXPECT_GT(exhausted, 20);
    if (lazy) {
      EXPECT_GT(planner.lazilySimulatedEdges(), 10);
    }
  }
}
