// Rigid-body dynamics kernels on 3-DoF (thesis planar), 6-DoF (PUMA 560) and 7-DoF chains, and
// the UR5e from its URDF (joint placements) against the same arm from its DH rows.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <random>

#include "../src/robot/dynamics_batch.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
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

/// The batched RNEA over detail::kLanes states (the nominal evaluator's quadrature nodes), and
/// `vs_single`: its time over kLanes single inverseDynamics calls at the same states,
/// interleaved in the same loop. Time per iteration is one batch.
void BM_RNEABatch(benchmark::State& state) {
  using detail::kLanes;
  using Clock = std::chrono::steady_clock;
  Fixture f(static_cast<int>(state.range(0)));
  const int n = f.model.dof();
  std::vector<double> storage;
  detail::DynamicsBatch batch(storage, n);
  std::vector<double> q(static_cast<size_t>(64 * n)), qd(q.size()), qdd(q.size()),
      tau(static_cast<size_t>(n * kLanes));
  for (int k = 0; k < 64; ++k)  // lane l of batch b is state (16b + l) mod 64, joint-major
    for (int j = 0; j < n; ++j) {
      const auto at = static_cast<size_t>((k / kLanes) * n * kLanes + j * kLanes + k % kLanes);
      q[at] = f.qs[static_cast<size_t>(k)][j];
      qd[at] = f.qds[static_cast<size_t>(k)][j];
      qdd[at] = f.xs[static_cast<size_t>(k)][j];
    }
  const DynamicsTerms rigid{.friction = false};
  size_t b = 0;
  double batched = 0.0, single = 0.0;
  for (auto _ : state) {
    const size_t off = (b % (64 / kLanes)) * static_cast<size_t>(n * kLanes);
    const auto t0 = Clock::now();
    detail::batchInverseDynamics(f.model, batch, &q[off], &qd[off], &qdd[off], tau.data(), rigid);
    benchmark::DoNotOptimize(tau.data());
    const auto t1 = Clock::now();
    for (int l = 0; l < kLanes; ++l) {
      const size_t k = (b % (64 / kLanes)) * kLanes + static_cast<size_t>(l);
      inverseDynamics(f.model, f.ws, f.qs[k], f.qds[k], f.xs[k], f.out, rigid);
      benchmark::DoNotOptimize(f.out.data());
    }
    const auto t2 = Clock::now();
    batched += std::chrono::duration<double>(t1 - t0).count();
    single += std::chrono::duration<double>(t2 - t1).count();
    ++b;
  }
  state.counters["vs_single"] = batched / single;
  state.counters["ns/state"] = 1e9 * batched / (static_cast<double>(state.iterations()) * kLanes);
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

/// One kernel call: 0 forward kinematics, 1 RNEA, 2 mass matrix, 3 ABA.
void kernel(int which, const RobotModel& m, Workspace& ws, const Eigen::VectorXd& q,
            const Eigen::VectorXd& qd, const Eigen::VectorXd& x, Eigen::VectorXd& out,
            Eigen::MatrixXd& M) {
  switch (which) {
    case 0:
      forwardKinematics(m, ws, q);
      benchmark::DoNotOptimize(ws.o.back().data());
      break;
    case 1:
      inverseDynamics(m, ws, q, qd, x, out);
      benchmark::DoNotOptimize(out.data());
      break;
    case 2:
      massMatrix(m, ws, q, M);
      benchmark::DoNotOptimize(M.data());
      break;
    default:
      forwardDynamicsABA(m, ws, q, qd, x, out);
      benchmark::DoNotOptimize(out.data());
  }
}

/// The UR5e from its URDF against the same arm from its DH rows, interleaved: each iteration
/// times 64 calls of one then 64 of the other (the order alternating), on the same states.
/// Counters: ns per call of each, and their ratio urdf_over_dh.
void BM_UrdfVsDh(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const RobotModel dh(ur5e());
  const RobotModel urdf(loadUrdf(ARMPLAN_SOURCE_DIR "/scenarios/robots/ur5e.urdf"));
  Workspace wd(dh), wu(urdf);
  Fixture f(6);
  using Clock = std::chrono::steady_clock;
  double t_dh = 0.0, t_urdf = 0.0;
  long calls = 0;
  bool dh_first = true;
  auto batch = [&](const RobotModel& m, Workspace& ws) {
    const auto t0 = Clock::now();
    for (size_t k = 0; k < 64; ++k) kernel(which, m, ws, f.qs[k], f.qds[k], f.xs[k], f.out, f.M);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (auto _ : state) {
    if (dh_first) {
      t_dh += batch(dh, wd);
      t_urdf += batch(urdf, wu);
    } else {
      t_urdf += batch(urdf, wu);
      t_dh += batch(dh, wd);
    }
    dh_first = !dh_first;
    calls += 64;
  }
  state.counters["dh_ns"] = 1e9 * t_dh / static_cast<double>(calls);
  state.counters["urdf_ns"] = 1e9 * t_urdf / static_cast<double>(calls);
  state.counters["urdf_over_dh"] = t_urdf / t_dh;
  state.SetLabel(
      std::array<const char*, 4>{"fk", "rnea", "mass_matrix", "aba"}[static_cast<size_t>(which)]);
}

}  // namespace

BENCHMARK(BM_UrdfVsDh)->DenseRange(0, 3);
BENCHMARK(BM_ForwardKinematics)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_RNEA)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_RNEABatch)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_MassMatrix)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamicsCRBA)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamicsABA)->Arg(3)->Arg(6)->Arg(7);
