// The trajectory stage on the shipped scenarios' planned routes: never worse than the route's
// rest-to-rest chain, within every limit on a dense grid, collision-free by an independent
// dense check of the bare arm in the known world, and passing the interior waypoints without
// stopping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"

using namespace armplan;

namespace {

struct Planned {
  Scenario scenario;
  std::unique_ptr<MotionPlanner> planner;
  Eigen::MatrixXd route;
};

Planned plan(const std::string& name) {
  Planned p{loadScenario(std::string(ARMPLAN_SCENARIO_DIR) + "/" + name + ".yaml"), nullptr, {}};
  p.planner = makeMotionPlanner(p.scenario, ExecutionOptions{});
  const PlanResult r = p.planner->plan();
  EXPECT_TRUE(r.found()) << name;
  p.route.resize(p.planner->model().dof(), static_cast<Eigen::Index>(r.path.size()));
  for (size_t k = 0; k < r.path.size(); ++k)
    p.route.col(static_cast<Eigen::Index>(k)) = p.planner->roadmap().configs.col(r.path[k]);
  return p;
}

/// Every configuration sampled every 0.5 ms along the trajectory is valid for the bare arm
/// (no padding) in the scenario's world.
void expectCollisionFree(const Planned& p, const SmoothTrajectory& tr, const std::string& what) {
  const CollisionChecker bare(p.planner->model(), p.planner->world(), p.scenario.collision);
  CollisionWorkspace ws(bare);
  const int n = tr.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (double t = 0.0; t <= tr.duration(); t += 5e-4) {
    tr.sample(t, q, qd, qdd);
    ASSERT_TRUE(bare.isValid(ws, q)) << what << " at t = " << t;
  }
}

}  // namespace

class TrajectoryStage : public ::testing::TestWithParam<std::string> {};

TEST_P(TrajectoryStage, NeverWorseLimitedCollisionFreeAndWithoutStops) {
  const Planned p = plan(GetParam());
  TrajectoryOptions o;
  o.resolution = p.planner->options().roadmap.resolution;
  const TrajectoryResult t =
      smoothRoute(*p.planner->simulator(), p.planner->roadmapChecker(), p.route, o);
  std::printf(
      "%s: %d waypoints, rest-to-rest %.2f J in %.2f s, %s %.2f J in %.2f s (%.1f %% less),"
      " %d kept, %d evaluations%s%s\n",
      GetParam().c_str(), static_cast<int>(p.route.cols()), t.rest_to_rest_energy,
      t.rest_to_rest_duration, toString(t.status), t.energy, t.duration,
      100.0 * (1.0 - t.energy / t.rest_to_rest_energy), t.waypoints, t.evaluations,
      t.reason.empty() ? "" : ", ", t.reason.c_str());
  EXPECT_LE(t.energy, t.rest_to_rest_energy * (1.0 + 1e-12));
  EXPECT_TRUE(std::isfinite(t.energy));
  // Limits on a dense grid, independent of the stage's own check.
  const RobotModel& model = p.planner->simulator()->model();
  const int n = model.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  double peak = 0.0;
  for (double s = 0.0; s <= t.duration; s += 1e-3) {
    t.trajectory.sample(s, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joint(j).limits;
      ASSERT_LE(std::abs(qd[j]), l.velocity * (1 + 1e-6)) << "joint " << j << " t " << s;
      ASSERT_LE(std::abs(qdd[j]), l.acceleration * (1 + 1e-6)) << "joint " << j << " t " << s;
      ASSERT_TRUE(q[j] >= l.lower - 1e-9 && q[j] <= l.upper + 1e-9) << "joint " << j;
    }
    peak = std::max(peak, qd.norm());
  }
  expectCollisionFree(p, t.trajectory, GetParam());
  if (t.status == TrajectoryStatus::Smooth) {
    EXPECT_LT(t.duration, t.rest_to_rest_duration * (1 + 1e-9));
    // No stop inside: |q̇| above 5 % of its peak except in the first and last 10 %.
    for (double s = 0.1 * t.duration; s <= 0.9 * t.duration; s += 1e-3) {
      t.trajectory.sample(s, q, qd, qdd);
      EXPECT_GT(qd.norm(), 0.05 * peak) << GetParam() << " stops at t = " << s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, TrajectoryStage,
                         ::testing::Values("default", "case2_large_obstacle",
                                           "case3_pick_and_place", "case4_two_zones",
                                           "case5_tight_workspace", "puma560_cell",
                                           "generic7dof_cell"),
                         [](const auto& info) { return info.param; });
