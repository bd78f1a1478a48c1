// EdgeRun: an edge simulation advanced in random slices gives simulate()'s result bit for bit,
// failures included, and a run can be cancelled and restarted on the same workspace.
#include <gtest/gtest.h>

#include <random>

#include "armplan/error.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/sim/edge_run.hpp"
#include "random_robot.hpp"
#include "sim_fixtures.hpp"

using namespace armplan;
using namespace armplan::test;

namespace {

void expectSame(const EdgeResult& a, const EdgeResult& b, int trial) {
  EXPECT_EQ(a.status, b.status) << trial;
  EXPECT_EQ(a.energy, b.energy) << trial;
  EXPECT_EQ(a.joint_energy, b.joint_energy) << trial;
  EXPECT_EQ(a.copper_loss, b.copper_loss) << trial;
  EXPECT_EQ(a.friction_loss, b.friction_loss) << trial;
  EXPECT_EQ(a.initial_current, b.initial_current) << trial;
  EXPECT_EQ(a.final_current, b.final_current) << trial;
  EXPECT_EQ(a.final_q, b.final_q) << trial;
  EXPECT_EQ(a.final_qd, b.final_qd) << trial;
  EXPECT_EQ(a.motion_duration, b.motion_duration) << trial;
  EXPECT_EQ(a.duration, b.duration) << trial;
  EXPECT_EQ(a.peak_current, b.peak_current) << trial;
  EXPECT_EQ(a.max_tracking_error, b.max_tracking_error) << trial;
  EXPECT_EQ(a.saturated, b.saturated) << trial;
  EXPECT_EQ(a.steps, b.steps) << trial;
}

}  // namespace

TEST(EdgeRun, SlicedRunsEqualTheSimulationBitForBit) {
  std::mt19937_64 rng(5);
  int failed = 0, ok = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const RandomEdgeSetup setup = randomEdgeSetup(rng, trial);
    const RobotModel& arm = setup.arm;
    const int n = arm.dof();
    MotorParams m = setup.motor;
    if (trial % 5 == 4)
      m.current_limit = 0.05;  // a failing edge: its status and state must match too
    const EdgeSimulator sim(arm, motors(n, m), {}, setup.sim);
    EdgeWorkspace ws(sim), run_ws(sim);
    const Eigen::VectorXd q0 = randomConfig(rng, arm, 1.5), q1 = randomConfig(rng, arm, 1.5);
    const EdgeResult whole = sim.simulate(ws, q0, q1);
    (whole.ok() ? ok : failed)++;
    EdgeRun run(sim, run_ws);
    EXPECT_FALSE(run.active());
    if (trial % 3 == 0) {  // a run dropped half-way leaves nothing behind
      run.start(q1, q0);
      (void)run.advance(100);
      EXPECT_TRUE(run.active());
      run.cancel();
      EXPECT_FALSE(run.active() || run.done());
    }
    run.start(q0, q1);
    std::uniform_int_distribution<int> slice(1, 60);
    int calls = 0;
    while (!run.advance(slice(rng))) ++calls;
    EXPECT_TRUE(run.done());
    EXPECT_GT(calls, whole.steps / 60);
    EXPECT_GE(run.work(), whole.steps);
    EdgeResult sliced;
    run.result(sliced);
    expectSame(sliced, whole, trial);
  }
  EXPECT_GT(ok, 10);
  EXPECT_GT(failed, 0);
}

TEST(EdgeRun, MisuseThrowsAndResultNeedsAFinishedRun) {
  const RobotModel arm(planarArm({0.5, 0.4}, {1.0, 1.0}));
  const EdgeSimulator sim(arm, motors(2, consistentMotor()));
  EdgeWorkspace ws(sim);
  EdgeRun run(sim, ws);
  EdgeResult r;
  EXPECT_THROW(run.result(r), Error);
  EXPECT_THROW(run.start(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)), Error);
  EXPECT_FALSE(run.advance(10));  // nothing started: nothing done
  run.start(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.4, -0.3));
  EXPECT_THROW(run.result(r), Error);
}
