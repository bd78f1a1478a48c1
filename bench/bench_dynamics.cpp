// Rigid-body dynamics kernels on 3-DoF (thesis planar), 6-DoF (PUMA 560) and 7-DoF chains.
#include <benchmark/benchmark.h>

#include <random>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "bench_arms.hpp"

using namespace armplan;

namespace {

/// Model, workspace and a ring of random states, all built outside the timed loop.
struct Fixture {
  explicit Fixture(int dof) : model(bench::armForDof(dof)), ws(model) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = model.dof();
    for (int k = 0; k < 64; ++k) {
      Eigen::VectorXd q(n), qd(n), x(n);
      for (int i = 0; i < n; ++i) {
        q[i] = 1.5 * u(rng);
        qd[i] = u(rng);
        x[i] = 5.0 * u(rng);
      }
      qs.push_back(q);
      qds.push_back(qd);
      xs.push_back(x);
    }
    out = Eigen::VectorXd::Zero(n);
    M = Eigen::MatrixXd::Zero(n, n);
  }
  RobotModel model;
  Workspace ws;
  std::vector<Eigen::VectorXd> qs, qds, xs;
  Eigen::VectorXd out;
  Eigen::MatrixXd M;
};

void BM_RNEA(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  size_t k = 0;
  for (auto _ : state) {
    inverseDynamics(f.model, f.ws, f.qs[k & 63], f.qds[k & 63], f.xs[k & 63], f.out);
    benchmark::DoNotOptimize(f.out.data());
    ++k;
  }
}

void BM_MassMatrix(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  size_t k = 0;
  for (auto _ : state) {
    massMatrix(f.model, f.ws, f.qs[k & 63], f.M);
    benchmark::DoNotOptimize(f.M.data());
    ++k;
  }
}

void BM_ForwardDynamicsCRBA(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  size_t k = 0;
  for (auto _ : state) {
    forwardDynamicsCRBA(f.model, f.ws, f.qs[k & 63], f.qds[k & 63], f.xs[k & 63], f.out);
    benchmark::DoNotOptimize(f.out.data());
    ++k;
  }
}

void BM_ForwardDynamicsABA(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  size_t k = 0;
  for (auto _ : state) {
    forwardDynamicsABA(f.model, f.ws, f.qs[k & 63], f.qds[k & 63], f.xs[k & 63], f.out);
    benchmark::DoNotOptimize(f.out.data());
    ++k;
  }
}

void BM_ForwardKinematics(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  size_t k = 0;
  for (auto _ : state) {
    forwardKinematics(f.model, f.ws, f.qs[k & 63]);
    benchmark::DoNotOptimize(f.ws.o.back().data());
    ++k;
  }
}

}  // namespace

BENCHMARK(BM_ForwardKinematics)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_RNEA)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_MassMatrix)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamicsCRBA)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamicsABA)->Arg(3)->Arg(6)->Arg(7);
