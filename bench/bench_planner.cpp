// A MotionPlanner's world update + replan latency for one obstacle appearing on the planned
// path, split into its parts: on the shipped PUMA 560 cell (energies simulated) and on a
// 10^4-node PUMA 560 roadmap. And a budgeted MPD* Lite repair on the 10^5-node benchmark graph:
// the first call's wall time against its budget, then the calls that finish the repair, whose
// cost is checked against A* from scratch.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/search/detail/astar.hpp"
#include "armplan/search/detail/mpd_star_lite.hpp"
#include "bench_worlds.hpp"
#include "search_graphs.hpp"

using namespace armplan;

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::duration d) {
  return 1e3 * std::chrono::duration<double>(d).count();
}

enum PlannerId { kPumaCell, kPuma1e4, kPumaCell1e4 };

MotionPlanner& plannerFor(int id) {
  static std::map<int, std::unique_ptr<MotionPlanner>> cache;
  auto& slot = cache[id];
  if (!slot) {
    if (id == kPumaCell || id == kPumaCell1e4) {
      Scenario sc = loadScenario(ARMPLAN_SCENARIO_DIR "/puma560_cell.yaml");
      if (id == kPumaCell1e4) sc.roadmap.nodes = 10000;
      slot = makeMotionPlanner(sc);
    } else {
      MotionPlannerOptions o;
      o.roadmap.nodes = 10000;
      o.costs = {0.0, 1.0, 0.0};
      slot = std::make_unique<MotionPlanner>(RobotModel(puma560()), nullptr, bench::pumaCell(),
                                             Puma560Poses::qz(), Puma560Poses::qr(), o);
    }
  }
  return *slot;
}

/// Per iteration: a 6 cm sphere appears where the current path's middle node puts the tip;
/// timed are the world update and the replan from the start. It is removed (untimed) after.
void BM_PlannerObstacleOnPath(benchmark::State& state) {
  MotionPlanner& s = plannerFor(static_cast<int>(state.range(0)));
  std::vector<NodeId> path;
  path.reserve(static_cast<size_t>(s.numNodes()));
  if (s.plan(path) != PlanStatus::Found || path.size() < 3) {
    state.SkipWithError("no path with a middle node");
    return;
  }
  Workspace ws(s.model());
  forwardKinematics(s.model(), ws, s.roadmap().configs.col(path[path.size() / 2]));
  Obstacle ball{"bench_ball", {}};
  ball.shape.kind = Shape::Kind::Sphere;
  ball.shape.radius = 0.06;
  ball.shape.pose.translation() = tipPose(s.model(), ws).translation();
  double update = 0, recheck = 0, energy = 0, search = 0, edges = 0, nodes = 0, total = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const WorldUpdate u = s.addObstacle(ball);
    const PlanStatus st = s.plan(path);
    total += ms(Clock::now() - t0);
    benchmark::DoNotOptimize(st);
    update += 1e3 * u.seconds;
    recheck += 1e3 * u.recheck_seconds;
    energy += 1e3 * u.energy_seconds;
    search += 1e3 * s.lastStats().search_seconds;
    edges += u.edges_checked;
    nodes += u.nodes_checked;
    state.PauseTiming();
    (void)s.removeObstacle(ball.name);
    (void)s.plan(path);
    state.ResumeTiming();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["update_ms"] = update / n;
  state.counters["recheck_ms"] = recheck / n;
  state.counters["energy_ms"] = energy / n;
  state.counters["replan_ms"] = search / n;
  state.counters["update_and_replan_ms"] = total / n;
  state.counters["edges_checked"] = edges / n;
  state.counters["nodes_checked"] = nodes / n;
  state.counters["roadmap_nodes"] = s.numNodes();
  state.SetLabel(state.range(0) == kPumaCell ? "puma560_cell" : "puma560_1e4");
}
BENCHMARK(BM_PlannerObstacleOnPath)
    ->Arg(kPumaCell)
    ->Arg(kPuma1e4)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

/// setStart(q) and setGoal(q) of configurations off the roadmap (a node's configuration moved
/// by a few degrees) on the PUMA 560 cell with 10^4 nodes and its energy model (the scenario's
/// evaluation): the attach (nearest nodes, motion checks, edge energies, graph rebuild) and
/// the plan after it, timed apart.
void BM_SetStart(benchmark::State& state) {
  MotionPlanner& s = plannerFor(kPumaCell1e4);
  std::vector<NodeId> path;
  path.reserve(static_cast<size_t>(s.numNodes()));
  (void)s.plan(path);
  std::mt19937 rng(7);
  std::vector<Eigen::VectorXd> starts;
  while (starts.size() < 32) {
    const NodeId u = std::uniform_int_distribution<NodeId>(0, 9999)(rng);
    Eigen::VectorXd q = s.roadmap().configs.col(u);
    for (int j = 0; j < q.size(); ++j)
      q[j] += std::uniform_real_distribution<double>(-0.05, 0.05)(rng);
    if (s.model().withinLimits(q)) starts.push_back(q);
  }
  double attach = 0, plan = 0, edges = 0, worst = 0;
  size_t k = 0, attached = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const AttachResult a = s.setStart(starts[k++ % starts.size()]);
    const double t_attach = ms(Clock::now() - t0);
    const auto t1 = Clock::now();
    const PlanStatus st = s.plan(path);
    plan += ms(Clock::now() - t1);
    benchmark::DoNotOptimize(st);
    attach += t_attach;
    worst = std::max(worst, t_attach);
    if (a.status == AttachStatus::Attached) {
      ++attached;
      edges += a.edges;
    }
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["attach_ms"] = attach / n;
  state.counters["worst_attach_ms"] = worst;
  state.counters["plan_ms"] = plan / n;
  state.counters["attached"] = static_cast<double>(attached) / n;
  state.counters["edges"] = attached ? edges / static_cast<double>(attached) : 0.0;
  state.counters["roadmap_nodes"] = s.numNodes();
  state.SetLabel("puma560_cell_1e4");
}
BENCHMARK(BM_SetStart)->Unit(benchmark::kMillisecond)->Iterations(32);

/// What a depth camera at `origin` sees of a cube of half-size `half` at `target`: a side × side
/// grid of rays over a 30° field of view aimed at the cube, each return on the cube or, past
/// it, on a wall at x = wall_x (scripts/make_scan.py writes the shipped scan the same way).
std::vector<Eigen::Vector3d> cameraScan(const Eigen::Vector3d& origin,
                                        const Eigen::Vector3d& target, double half, double wall_x,
                                        int side) {
  const Eigen::Vector3d f = (target - origin).normalized();
  const Eigen::Vector3d right = Eigen::Vector3d(f.y(), -f.x(), 0.0).normalized();
  const Eigen::Vector3d up = right.cross(f);
  const double fov = std::tan(15.0 * M_PI / 180.0);
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < side; ++r)
    for (int c = 0; c < side; ++c) {
      const Eigen::Vector3d d = f + (2.0 * (c + 0.5) / side - 1.0) * fov * right +
                                (2.0 * (r + 0.5) / side - 1.0) * fov * up;
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 3; ++i) {
        const double a = (target[i] - half - origin[i]) / d[i],
                     b = (target[i] + half - origin[i]) / d[i];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
      }
      const double t = t0 <= t1 ? t0 : (wall_x - origin.x()) / d.x();
      points.push_back(origin + t * d);
    }
  return points;
}

/// A depth scan of 10^5 returns (a 16 cm box hanging at the path's middle node's tip, and a
/// wall beyond the arm's reach) integrated into an empty occupancy map of 3 cm voxels on the
/// PUMA 560 cell, then the replan: the split into fusion (the scan into the map), re-check and
/// repair, with the cells and items it changed.
void BM_ScanUpdate(benchmark::State& state) {
  MotionPlanner& s = plannerFor(static_cast<int>(state.range(0)));
  std::vector<NodeId> path;
  path.reserve(static_cast<size_t>(s.numNodes()));
  if (s.plan(path) != PlanStatus::Found || path.size() < 3) {
    state.SkipWithError("no path with a middle node");
    return;
  }
  Workspace ws(s.model());
  forwardKinematics(s.model(), ws, s.roadmap().configs.col(path[path.size() / 2]));
  const Eigen::Vector3d box = tipPose(s.model(), ws).translation();
  const Eigen::Vector3d origin(1.4, 0.6, 1.4);
  const std::vector<Eigen::Vector3d> scan = cameraScan(origin, box, 0.08, -1.6, 316);
  Obstacle camera{"bench_camera", {}};
  camera.shape.kind = Shape::Kind::Occupancy;
  camera.shape.voxel_size = 0.03;
  (void)s.addObstacle(camera);
  double fusion = 0, recheck = 0, repair = 0, lazy = 0, total = 0, cells = 0, edges = 0,
         blocked = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const WorldUpdate u = s.integrateScan(camera.name, scan, origin);
    const PlanStatus st = s.plan(path);
    total += ms(Clock::now() - t0);
    benchmark::DoNotOptimize(st);
    fusion += 1e3 * u.scan_seconds;
    recheck += 1e3 * u.recheck_seconds;
    repair += 1e3 * s.lastStats().search_seconds;
    lazy += 1e3 * s.lastStats().lazy_seconds;
    cells += u.voxels_added;
    edges += u.edges_checked;
    blocked += static_cast<double>(u.edges_blocked.size());
    state.PauseTiming();
    (void)s.reshapeObstacle(camera.name, camera.shape);  // empty again
    (void)s.plan(path);
    state.ResumeTiming();
  }
  (void)s.removeObstacle(camera.name);
  const auto n = static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(scan.size());
  state.counters["fusion_ms"] = fusion / n;
  state.counters["recheck_ms"] = recheck / n;
  state.counters["repair_ms"] = repair / n;
  state.counters["lazy_rk4_ms"] = lazy / n;
  state.counters["scan_and_replan_ms"] = total / n;
  state.counters["cells_added"] = cells / n;
  state.counters["edges_checked"] = edges / n;
  state.counters["edges_blocked"] = blocked / n;
  state.counters["roadmap_nodes"] = s.numNodes();
  state.SetLabel(state.range(0) == kPumaCell ? "puma560_cell" : "puma560_cell_1e4");
}
BENCHMARK(BM_ScanUpdate)
    ->Arg(kPumaCell)
    ->Arg(kPumaCell1e4)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

/// Budgeted repair after the middle node of the path is blocked, on the 10^5-node graph.
void BM_BudgetedRepair(benchmark::State& state) {
  static const bench::TestGraph t = bench::knnGraph(100000, 6, 10, 5);
  const double budget_ms = static_cast<double>(state.range(0)) / 1000.0;
  MPDStarLitePlanner mpd(t.graph, t.cost, t.start, t.goal, euclideanHeuristic(t.points));
  AStarPlanner astar(t.graph, t.cost, t.start, t.goal, euclideanHeuristic(t.points));
  mpd.reserveForReplanning(static_cast<size_t>(t.graph.numEdges()));
  std::vector<NodeId> path, blocked_path;
  path.reserve(static_cast<size_t>(t.graph.numNodes()));
  (void)mpd.plan(SearchBudget{}, path);
  const NodeId victim = path[path.size() / 2];
  double first = 0, worst_first = 0, calls = 0, total = 0;
  for (auto _ : state) {
    mpd.blockNode(victim);
    const auto t0 = Clock::now();
    SearchBudget b;
    b.deadline = t0 + std::chrono::microseconds(state.range(0));
    PlanStatus st = mpd.plan(b, path);
    const double f = ms(Clock::now() - t0);
    int c = 1;
    while (st == PlanStatus::BudgetExhausted) {
      b.deadline = Clock::now() + std::chrono::microseconds(state.range(0));
      st = mpd.plan(b, path);
      ++c;
    }
    total += ms(Clock::now() - t0);
    first += f;
    worst_first = std::max(worst_first, f);
    calls += c;
    state.PauseTiming();
    astar.blockNode(victim);
    const PlanResult truth = astar.plan();
    if (st != truth.status || std::abs(mpd.lastCost() - truth.cost) > 1e-9 * truth.cost)
      state.SkipWithError("budgeted MPD* Lite repair and A* from scratch disagree");
    astar.unblockNode(victim);
    mpd.unblockNode(victim);
    (void)mpd.plan(SearchBudget{}, blocked_path);
    state.ResumeTiming();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["budget_ms"] = budget_ms;
  state.counters["first_call_ms"] = first / n;
  state.counters["worst_first_call_ms"] = worst_first;
  state.counters["calls_to_finish"] = calls / n;
  state.counters["repair_ms"] = total / n;
}
BENCHMARK(BM_BudgetedRepair)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace
