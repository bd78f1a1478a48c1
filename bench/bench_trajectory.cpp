// The trajectory stage: smoothRoute on routes of 5, 20 and 50 waypoints on 3-DoF planar, 6-DoF
// PUMA 560 and 7-DoF arms (geared motors, quasi-static current, dt = 1 ms), everything included:
// shortcut checks, the optimiser, the dense limit and collision checks and the RK4 runs of the
// baseline and the result. The world is a floor below the arm, so every collision check is a
// real FCL query. Routes are seeded random walks with roadmap-like steps; the shortcut is off,
// so every waypoint is optimised. Counters: `rk4_ms`, one RK4 run of the returned motion (the
// verification floor: the stage runs two), and `vs_rk4`, the stage's time over it.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "armplan/collision/checker.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"
#include "bench_arms.hpp"

using namespace armplan;

namespace {

struct Fixture {
  Fixture(int dof, int waypoints)
      : arm(bench::armForDof(dof)), sim(bench::gearedSim(arm)), checker(arm, floorWorld(), {}) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = arm.dof();
    route.resize(n, waypoints);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = arm.joint(j).limits;
      const double mid = 0.5 * (l.lower + l.upper), half = 0.4 * (l.upper - l.lower);
      route(j, 0) = mid;
      for (int k = 1; k < waypoints; ++k)
        route(j, k) = std::clamp(route(j, k - 1) + 0.35 * u(rng), mid - half, mid + half);
    }
  }
  static World floorWorld() {
    Obstacle floor;
    floor.name = "floor";
    floor.shape.kind = Shape::Kind::Box;
    floor.shape.size = Eigen::Vector3d(6.0, 6.0, 0.1);
    floor.shape.pose = Eigen::Translation3d(0.0, 0.0, -2.0) * Eigen::Isometry3d::Identity();
    return World{{floor}, {}};
  }
  RobotModel arm;
  EdgeSimulator sim;
  CollisionChecker checker;
  Eigen::MatrixXd route;
};

void BM_TrajectoryStage(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  TrajectoryOptions o;
  o.shortcut = false;
  double evaluations = 0.0, saving = 0.0, smooth = 0.0, stage = 0.0, rk4 = 0.0;
  EdgeWorkspace ws(fx.sim);
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const TrajectoryResult r = smoothRoute(fx.sim, fx.checker, fx.route, o);
    const auto t1 = Clock::now();
    // The verification floor: one RK4 run of the returned motion (the stage runs two, the
    // rest-to-rest chain's and the result's).
    benchmark::DoNotOptimize(fx.sim.simulate(ws, r.trajectory).energy);
    const auto t2 = Clock::now();
    stage += std::chrono::duration<double>(t1 - t0).count();
    rk4 += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    evaluations += r.evaluations;
    saving += 1.0 - r.energy / r.rest_to_rest_energy;
    smooth += r.status == TrajectoryStatus::Smooth;
    state.SetLabel(r.reason);
  }
  const auto it = static_cast<double>(state.iterations());
  state.counters["evaluations"] = evaluations / it;
  state.counters["saving_%"] = 100.0 * saving / it;
  state.counters["smooth"] = smooth / it;
  state.counters["rk4_ms"] = 1e3 * rk4 / it;
  state.counters["vs_rk4"] = stage / rk4;
}
BENCHMARK(BM_TrajectoryStage)
    ->ArgsProduct({{3, 6, 7}, {5, 20, 50}})
    ->ArgNames({"dof", "waypoints"})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
