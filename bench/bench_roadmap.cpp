// Collision checks (PUMA 560: 6 capsules vs 20 boxes) and PRM builds (planar 3-DoF, 1000
// nodes; PUMA 560, 10 000 nodes; k = 10) with and without edge energies, 1 or 2 threads; the
// planar build against OMPL's PRM with the same checker.
#include <benchmark/benchmark.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <random>

#include "armplan/collision/checker.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/robot/presets.hpp"
#include "bench_arms.hpp"
#include "bench_worlds.hpp"

using namespace armplan;
using armplan::bench::pumaCell;

namespace {

World planarCell() {
  World w;
  for (int i = 0; i < 4; ++i) {
    Obstacle o;
    o.name = "b" + std::to_string(i);
    o.shape.kind = Shape::Kind::Box;
    o.shape.pose = Eigen::Translation3d(i % 2 ? 0.9 : -0.9, i < 2 ? 0.5 : -0.6, 0.0) *
                   Eigen::Isometry3d::Identity();
    o.shape.size = Eigen::Vector3d(0.25, 0.3, 1.0);
    w.obstacles.push_back(o);
  }
  return w;
}

void BM_ConfigCheck(benchmark::State& state) {
  const RobotModel arm(puma560());
  const CollisionChecker checker(arm, pumaCell());
  CollisionWorkspace ws(checker);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 256; ++k) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    qs.push_back(q);
  }
  size_t k = 0, hits = 0;
  for (auto _ : state) {
    const bool c = checker.inCollision(ws, qs[k++ % qs.size()]);
    hits += c ? 1 : 0;
    benchmark::DoNotOptimize(c);
  }
  state.counters["colliding"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_ConfigCheck);

/// Args: robot (3 planar, 6 PUMA), nodes, energies (0/1), threads.
void BM_BuildRoadmap(benchmark::State& state) {
  const bool puma = state.range(0) == 6;
  const RobotModel arm(puma ? puma560() : planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03));
  const CollisionChecker checker(arm, puma ? pumaCell() : planarCell());
  const EdgeSimulator sim = bench::gearedSim(arm);
  PrmParams p;
  p.nodes = static_cast<int>(state.range(1));
  p.threads = static_cast<int>(state.range(3));
  p.resolution = puma ? 0.05 : 0.02;
  size_t edges = 0, free_edges = 0, bytes = 0;
  for (auto _ : state) {
    const Roadmap rm = buildRoadmap(checker, p, {}, state.range(2) ? &sim : nullptr);
    edges = static_cast<size_t>(rm.numEdges());
    bytes = rm.memoryBytes();
    free_edges = 0;
    for (auto f : rm.collision_free) free_edges += f;
  }
  state.counters["edges"] = static_cast<double>(edges);
  state.counters["free_edges"] = static_cast<double>(free_edges);
  // Every per-node and per-edge array and the graph, per directed edge (nodes included).
  state.counters["bytes/edge"] = static_cast<double>(bytes) / static_cast<double>(edges);
}
BENCHMARK(BM_BuildRoadmap)
    ->ArgNames({"dof", "nodes", "energy", "threads"})
    ->Args({3, 1000, 0, 1})
    ->Args({3, 1000, 0, 2})
    ->Args({3, 1000, 1, 1})
    ->Args({3, 1000, 1, 2})
    ->Args({6, 10000, 0, 1})
    ->Args({6, 10000, 0, 2})
    ->Args({6, 1000, 1, 1})
    ->Args({6, 1000, 1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

/// OMPL's joint space with checkMotion's check points: ceil(max_j |Δq_j| / resolution)
/// segments per motion (OMPL's default counts them by the Euclidean distance).
class MaxNormSegments : public ompl::base::RealVectorStateSpace {
 public:
  MaxNormSegments(unsigned dim, double resolution)
      : RealVectorStateSpace(dim), resolution_(resolution) {}
  unsigned int validSegmentCount(const ompl::base::State* a,
                                 const ompl::base::State* b) const override {
    const auto* x = a->as<StateType>();
    const auto* y = b->as<StateType>();
    double m = 0.0;
    for (unsigned j = 0; j < getDimension(); ++j)
      m = std::max(m, std::abs(x->values[j] - y->values[j]));
    return std::max(1u, static_cast<unsigned>(std::ceil(m / resolution_ - 1e-12)));
  }

 private:
  double resolution_;
};

/// The planar 1000-node PRM (k = 10, resolution 0.02 rad, no energies, one thread) against
/// OMPL's PRM grown to the same node count with the same padded FCL checker, the same k and
/// the same check points per motion, interleaved in each iteration. OMPL's PRM tries each new
/// node's k nearest earlier nodes and stops a motion check at its first collision; buildRoadmap
/// connects each node's k nearest, checks every point of every motion and keeps each link's
/// swept box. `ratio`: armplan's time over OMPL's.
void BM_PrmVsOmpl(benchmark::State& state) {
  namespace ob = ompl::base;
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03));
  const CollisionChecker user(arm, planarCell());
  PrmParams p;
  p.nodes = 1000;
  p.k = 10;
  p.threads = 1;
  p.resolution = 0.02;
  const std::unique_ptr<CollisionChecker> checker = makeRoadmapChecker(user, p);
  CollisionWorkspace ws(*checker);
  const Eigen::VectorXd lo = arm.lowerLimits(), hi = arm.upperLimits();
  double ours = 0.0, theirs = 0.0, connections = 0.0, ompl_edges = 0.0, ompl_checks = 0.0;
  int round = 0;
  for (auto _ : state) {
    auto space = std::make_shared<MaxNormSegments>(3u, p.resolution);
    ob::RealVectorBounds bounds(3);
    for (unsigned j = 0; j < 3; ++j) {
      bounds.setLow(j, lo[j]);
      bounds.setHigh(j, hi[j]);
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    Eigen::VectorXd q(3);
    long checks = 0;
    si->setStateValidityChecker([&](const ob::State* st) {
      const auto* rv = st->as<ob::RealVectorStateSpace::StateType>();
      for (int j = 0; j < 3; ++j) q[j] = rv->values[j];
      ++checks;
      return checker->isValid(ws, q);
    });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    ompl::geometric::PRM prm(si);
    prm.setProblemDefinition(pdef);
    prm.setMaxNearestNeighbors(static_cast<unsigned>(p.k));
    prm.setup();
    auto runOmpl = [&] {
      const auto t0 = std::chrono::steady_clock::now();
      prm.growRoadmap(ob::PlannerTerminationCondition(
          [&] { return prm.milestoneCount() >= static_cast<unsigned long>(p.nodes); }));
      theirs += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    auto runOurs = [&] {
      p.seed = static_cast<std::uint64_t>(round) + 1;
      const auto t0 = std::chrono::steady_clock::now();
      const Roadmap rm = buildRoadmap(user, p, {}, nullptr);
      ours += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      connections += rm.numEdges() / 2.0;
    };
    if (round++ % 2) {
      runOurs();
      runOmpl();
    } else {
      runOmpl();
      runOurs();
    }
    ompl_edges += static_cast<double>(prm.edgeCount());
    ompl_checks += static_cast<double>(checks);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["armplan_ms"] = 1e3 * ours / n;
  state.counters["ompl_ms"] = 1e3 * theirs / n;
  state.counters["ratio"] = ours / theirs;
  state.counters["connections"] = connections / n;
  state.counters["ompl_edges"] = ompl_edges / n;
  state.counters["ompl_checks"] = ompl_checks / n;
}
BENCHMARK(BM_PrmVsOmpl)->Unit(benchmark::kMillisecond)->Iterations(6);

}  // namespace
