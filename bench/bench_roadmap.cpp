// Collision checks (PUMA 560: 6 capsules vs 20 boxes) and PRM builds (planar 3-DoF, 1000
// nodes; PUMA 560, 10 000 nodes; k = 10) with and without edge energies, 1 or 2 threads.
#include <benchmark/benchmark.h>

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

}  // namespace
