// Proves that the dynamics hot path performs no heap allocation once a Workspace exists, by
// interposing malloc for this binary (counts every allocation: Eigen, std, everything).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <random>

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

#ifndef ARMPLAN_NO_INTERPOSE
extern "C" void* __libc_malloc(size_t);
namespace {
std::atomic<long> g_mallocs{0};
}
extern "C" void* malloc(size_t size) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

using namespace armplan;

TEST(NoAlloc, DynamicsHotPath) {
#ifdef ARMPLAN_NO_INTERPOSE
  GTEST_SKIP() << "malloc interposition is disabled under sanitizers";
#else
  for (const RobotSpec& spec : {puma560(), generic7Dof(), planarArm({0.4, 0.3, 0.2}, {1, 1, 1})}) {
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
#endif
}

TEST(NoAlloc, EdgeSimulationDoesNotAllocatePerStep) {
#ifdef ARMPLAN_NO_INTERPOSE
  GTEST_SKIP() << "malloc interposition is disabled under sanitizers";
#else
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
#endif
}
