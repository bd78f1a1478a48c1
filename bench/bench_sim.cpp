// Edge energy: one RK4 edge per iteration on 3-DoF planar, 6-DoF PUMA 560 and a 7-DoF arm
// (geared motors, quasi-static current, dt = 1 ms), its dynamics budget, and batches on 1 or 2
// threads.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <random>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_batch.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "bench_arms.hpp"

using namespace armplan;

namespace {

struct Fixture {
  explicit Fixture(int dof) : arm(bench::armForDof(dof)), sim(bench::gearedSim(arm)), ws(sim) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = arm.dof();
    configs.resize(n, 256);
    for (int c = 0; c < 256; ++c)
      for (int j = 0; j < n; ++j) configs(j, c) = 0.8 * u(rng);
    for (int c = 0; c < 256; ++c) edges.push_back({c, (c + 1) % 256});
  }
  RobotModel arm;
  EdgeSimulator sim;
  EdgeWorkspace ws;
  Eigen::MatrixXd configs;
  std::vector<EdgeEndpoints> edges;
};

void BM_Edge(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  size_t k = 0;
  double steps = 0.0;
  for (auto _ : state) {
    const EdgeEndpoints& e = fx.edges[k++ % fx.edges.size()];
    const EdgeResult r = fx.sim.simulate(fx.ws, fx.configs.col(e.from), fx.configs.col(e.to));
    steps += r.steps;
    benchmark::DoNotOptimize(r.energy);
  }
  state.counters["steps/edge"] = steps / static_cast<double>(state.iterations());
  state.counters["ns/step"] =
      benchmark::Counter(steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_Edge)->Arg(3)->Arg(6)->Arg(7)->Unit(benchmark::kMillisecond);

// The nominal energy of the same edges (no integration), and the two interleaved in one loop so
// that the ratio is immune to the machine's drift. `vs_dynamics`: the evaluator's time over the
// time of its inverse-dynamics calls alone (the same number of RNEA calls at the edge's
// configurations, timed in the same iteration).
void BM_EdgeNominal(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  using Clock = std::chrono::steady_clock;
  const RobotModel& model = fx.sim.model();
  Workspace dyn(model);
  const int n = model.dof();
  Eigen::VectorXd qd = Eigen::VectorXd::Constant(n, 0.3), qdd = Eigen::VectorXd::Constant(n, 0.5),
                  tau(n), q(n);
  size_t k = 0;
  double calls = 0.0, nominal = 0.0, dynamics = 0.0;
  for (auto _ : state) {
    const EdgeEndpoints& e = fx.edges[k++ % fx.edges.size()];
    const auto t0 = Clock::now();
    const NominalEnergy r =
        fx.sim.nominalEnergy(fx.ws, fx.configs.col(e.from), fx.configs.col(e.to));
    const auto t1 = Clock::now();
    for (int c = 0; c < r.dynamics_calls; ++c) {
      const double s = (c + 0.5) / r.dynamics_calls;
      q = (1.0 - s) * fx.configs.col(e.from) + s * fx.configs.col(e.to);
      inverseDynamics(model, dyn, q, qd, qdd, tau, DynamicsTerms{.friction = false});
      benchmark::DoNotOptimize(tau.data());
    }
    const auto t2 = Clock::now();
    nominal += std::chrono::duration<double>(t1 - t0).count();
    dynamics += std::chrono::duration<double>(t2 - t1).count();
    calls += r.dynamics_calls;
    benchmark::DoNotOptimize(r.energy);
  }
  state.counters["calls/edge"] = calls / static_cast<double>(state.iterations());
  state.counters["vs_dynamics"] = nominal / dynamics;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_EdgeNominal)->Arg(3)->Arg(6)->Arg(7)->Unit(benchmark::kMicrosecond);

/// Both directions of an edge from one set of dynamics calls (a roadmap's directed pair), and
/// `vs_two_calls`: its time over two single calls, interleaved in the same loop.
void BM_EdgeNominalBothWays(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  using Clock = std::chrono::steady_clock;
  size_t k = 0;
  double both = 0.0, two = 0.0;
  for (auto _ : state) {
    const EdgeEndpoints& e = fx.edges[k++ % fx.edges.size()];
    const auto q0 = fx.configs.col(e.from), q1 = fx.configs.col(e.to);
    const auto t0 = Clock::now();
    const std::array<NominalEnergy, 2> r = fx.sim.nominalEnergyBothWays(fx.ws, q0, q1);
    const auto t1 = Clock::now();
    const NominalEnergy a = fx.sim.nominalEnergy(fx.ws, q0, q1);
    const NominalEnergy b = fx.sim.nominalEnergy(fx.ws, q1, q0);
    const auto t2 = Clock::now();
    both += std::chrono::duration<double>(t1 - t0).count();
    two += std::chrono::duration<double>(t2 - t1).count();
    benchmark::DoNotOptimize(r[1].energy + a.energy + b.energy);
  }
  state.counters["vs_two_calls"] = both / two;
  state.SetItemsProcessed(static_cast<int64_t>(2 * state.iterations()));
}
BENCHMARK(BM_EdgeNominalBothWays)->Arg(3)->Arg(6)->Arg(7)->Unit(benchmark::kMicrosecond);

void BM_EdgeNominalSpeedup(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  using Clock = std::chrono::steady_clock;
  double rk4 = 0.0, nominal = 0.0, worst_rel = 0.0;
  size_t k = 0;
  for (auto _ : state) {
    const EdgeEndpoints& e = fx.edges[k++ % fx.edges.size()];
    const auto t0 = Clock::now();
    const EdgeResult r = fx.sim.simulate(fx.ws, fx.configs.col(e.from), fx.configs.col(e.to));
    const auto t1 = Clock::now();
    const NominalEnergy q =
        fx.sim.nominalEnergy(fx.ws, fx.configs.col(e.from), fx.configs.col(e.to));
    const auto t2 = Clock::now();
    rk4 += std::chrono::duration<double>(t1 - t0).count();
    nominal += std::chrono::duration<double>(t2 - t1).count();
    if (r.ok() && q.ok()) worst_rel = std::max(worst_rel, std::abs(q.energy - r.energy) / r.energy);
  }
  state.counters["speedup"] = rk4 / nominal;
  state.counters["max_rel_diff"] = worst_rel;
}
BENCHMARK(BM_EdgeNominalSpeedup)->Arg(3)->Arg(6)->Arg(7)->Unit(benchmark::kMillisecond);

/// What one RK4 step needs from the dynamics: forward dynamics at 4 stages plus the
/// feedforward inverse dynamics at the two new half-step reference samples.
void BM_StepDynamicsBudget(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  const RobotModel& model = fx.sim.model();
  Workspace ws(model);
  const int n = model.dof();
  Eigen::VectorXd q = fx.configs.col(0), qd = Eigen::VectorXd::Constant(n, 0.3),
                  tau = Eigen::VectorXd::Constant(n, 1.0), out(n);
  for (auto _ : state) {
    for (int s = 0; s < 4; ++s) {
      q[0] += 1e-6;
      forwardDynamics(model, ws, q, qd, tau, out);
      benchmark::DoNotOptimize(out.data());
    }
    for (int s = 0; s < 2; ++s) {
      q[1] += 1e-6;
      inverseDynamics(model, ws, q, qd, tau, out);
      benchmark::DoNotOptimize(out.data());
    }
  }
}
BENCHMARK(BM_StepDynamicsBudget)->Arg(3)->Arg(6)->Arg(7);

void BM_EdgeBatch(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    const EdgeEnergies r = simulateEdges(fx.sim, fx.configs, fx.edges, threads);
    benchmark::DoNotOptimize(r.energy.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * fx.edges.size()));
}
BENCHMARK(BM_EdgeBatch)
    ->ArgsProduct({{3, 6, 7}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// One and two threads alternately on the same batch, so both see the same machine load (the
/// shared 2-core machine drifts over seconds); reports the two-thread speed-up.
void BM_EdgeBatchScaling(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  double t1 = 0.0, t2 = 0.0;
  for (auto _ : state) {
    for (int threads : {1, 2}) {
      const auto start = std::chrono::steady_clock::now();
      const EdgeEnergies r = simulateEdges(fx.sim, fx.configs, fx.edges, threads);
      benchmark::DoNotOptimize(r.energy.data());
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      (threads == 1 ? t1 : t2) += dt;
    }
  }
  state.counters["speedup_2_threads"] = t1 / t2;
  state.counters["edges_per_s_1"] = static_cast<double>(state.iterations() * fx.edges.size()) / t1;
  state.counters["edges_per_s_2"] = static_cast<double>(state.iterations() * fx.edges.size()) / t2;
}
BENCHMARK(BM_EdgeBatchScaling)
    ->Arg(3)
    ->Arg(6)
    ->Arg(7)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(4);

}  // namespace
