// World updates and attaches are all or nothing: every allocation they make is failed in turn
// (operator new replaced for this binary), and after each failure the planner must be exactly
// as before; the update that finally succeeds must equal a full re-check.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <numeric>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/search/detail/astar.hpp"
#include "planner_oracle.hpp"
#include "roadmap_fixtures.hpp"

namespace {
/// < 0: allocations succeed; n >= 0: the allocation after n more succeeds throws bad_alloc.
std::atomic<long> g_countdown{-1};

void* allocate(std::size_t size, std::size_t align) {
  if (g_countdown.load(std::memory_order_relaxed) >= 0 &&
      g_countdown.fetch_sub(1, std::memory_order_relaxed) == 0)
    throw std::bad_alloc();
  if (size == 0) size = 1;
  void* p = align <= alignof(std::max_align_t)
                ? std::malloc(size)
                : std::aligned_alloc(align, (size + align - 1) / align * align);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) {
  return allocate(size, alignof(std::max_align_t));
}
void* operator new(std::size_t size, std::align_val_t a) {
  return allocate(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

using namespace armplan;
using armplan::test::boxAt;
using armplan::test::dijkstraCost;
using armplan::test::expectLikeFresh;

namespace {

/// Everything a planner's state is made of that an update writes.
struct State {
  std::vector<std::uint8_t> node_free, collision_free;
  std::vector<double> cost, energy, hazard, planner_cost;
  std::vector<std::string> obstacles, zones;
  int nodes = 0, edges = 0;
  NodeId start = kNoNode, goal = kNoNode;

  explicit State(const MotionPlanner& s) {
    const Roadmap& rm = s.roadmap();
    node_free = rm.node_free;
    collision_free = rm.collision_free;
    cost = rm.cost;
    energy = rm.energy;
    hazard = rm.hazard;
    for (EdgeId e = 0; e < rm.numEdges(); ++e) planner_cost.push_back(s.planner().edgeCost(e));
    for (const Obstacle& o : s.world().obstacles) obstacles.push_back(o.name);
    for (const HazardZone& z : s.world().hazards) zones.push_back(z.name);
    nodes = rm.numNodes();
    edges = rm.numEdges();
    start = s.start();
    goal = s.goal();
  }
  bool operator==(const State&) const = default;
};

/// Fails every allocation of `op` in turn until it completes; after each failure the planner
/// must be as before. Returns how many runs failed.
long failEachAllocation(MotionPlanner& s, const std::function<void(MotionPlanner&)>& op,
                        const std::string& what) {
  const State before(s);
  for (long n = 0;; ++n) {
    bool threw = false;
    g_countdown.store(n);
    try {
      op(s);
    } catch (const std::exception&) {
      threw = true;
    }
    g_countdown.store(-1);
    if (!threw) return n;
    if (!(State(s) == before)) {
      ADD_FAILURE() << what << ": allocation " << n << " failed and left the planner changed";
      return n;
    }
  }
}

}  // namespace

TEST(FaultInjection, WorldUpdatesAndAttachesAreAllOrNothing) {
  const RobotModel arm = armplan::test::planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 30;
  opt.roadmap.threads = 1;
  opt.attach_neighbours = 4;
  World world{{boxAt("wall", 0.8, 0.6, 0.15, 0.5), boxAt("crate", -0.6, -0.7, 0.3, 0.3)}, {}};
  MotionPlanner s(arm, std::make_unique<EdgeSimulator>(armplan::test::thesisSim(arm)), world,
                  Eigen::Vector3d(-2.0, 0.5, 0.3), Eigen::Vector3d(-0.3, -0.6, 0.4), opt);
  ASSERT_TRUE(s.plan().found());
  HazardZone zone;
  zone.name = "curtain";
  zone.forbidden = true;
  zone.shape = boxAt("", 0.1, 0.9, 0.03, 0.15).shape;
  World next = world;
  next.obstacles[1].shape = boxAt("", -0.9, 0.7, 0.2, 0.2).shape;
  next.hazards.push_back(zone);
  next.hazards.back().name = "curtain2";
  const std::vector<std::pair<std::string, std::function<void(MotionPlanner&)>>> ops{
      {"add an obstacle",
       [](MotionPlanner& p) { (void)p.addObstacle(boxAt("late", 0.2, -0.9, 0.3, 0.3)); }},
      {"move an obstacle",
       [](MotionPlanner& p) {
         (void)p.moveObstacle("wall",
                              Eigen::Translation3d(0.6, 0.2, 0.0) * Eigen::Isometry3d::Identity());
       }},
      {"remove an obstacle (freed edges simulated)",
       [](MotionPlanner& p) { (void)p.removeObstacle("crate"); }},
      {"add a forbidden zone", [&](MotionPlanner& p) { (void)p.addHazard(zone); }},
      {"a whole new world", [&](MotionPlanner& p) { (void)p.setWorld(next); }},
      {"attach a start",
       [](MotionPlanner& p) {
         (void)p.setStart(Eigen::VectorXd(Eigen::Vector3d(-1.9, 0.4, 0.2)));
       }},
      {"attach a goal",
       [](MotionPlanner& p) {
         (void)p.setGoal(Eigen::VectorXd(Eigen::Vector3d(-0.4, -0.5, 0.3)));
       }},
      {"attach another start",
       [](MotionPlanner& p) {
         (void)p.setStart(Eigen::VectorXd(Eigen::Vector3d(-1.8, 0.6, 0.1)));
       }},
  };
  for (const auto& [what, op] : ops) {
    const auto t0 = std::chrono::steady_clock::now();
    const long failures = failEachAllocation(s, op, what);
    std::printf("%s: %ld allocations failed in turn, %.2f s\n", what.c_str(), failures,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    EXPECT_GT(failures, 5) << what;
    expectLikeFresh(s, what);
    if (!s.world().hazards.empty()) {  // the zone blocks something: its update did work
      EXPECT_GT(std::count(s.roadmap().hazard.begin(), s.roadmap().hazard.end(), kInfinity), 0)
          << what;
    }
    const PlanResult p = s.plan();
    if (std::isfinite(dijkstraCost(s))) {
      ASSERT_TRUE(p.found()) << what;
      EXPECT_NEAR(p.cost, dijkstraCost(s), 1e-9 * p.cost) << what;
    }
  }
}
