// The trajectory stage on the shipped scenarios' planned routes: never worse than the route's
// rest-to-rest chain, within every limit on a dense grid, collision-free by an independent
// dense check of the bare arm in the known world, and passing the interior waypoints without
// stopping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/presets.hpp"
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

TEST(TrajectoryStage, RandomArmsWorldsAndRoutesKeepEveryPromise) {
  // Seeded: planar arms of random link lengths among random boxes, random start and goal; the
  // stage's output through MotionPlanner::smoothTrajectory is within every limit on a dense
  // grid, collision-free by a dense check of the bare arm, and never worse than rest-to-rest.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int smooth = 0, cases = 0;
  for (int trial = 0; trial < 8; ++trial) {
    RobotSpec spec = planarArm({0.3 + 0.3 * u(rng), 0.2 + 0.3 * u(rng), 0.1 + 0.2 * u(rng)},
                               {2.0, 1.5, 1.0}, 0.03);
    for (auto& j : spec.joints) {
      j.limits.velocity = 1.0 + u(rng);
      j.limits.acceleration = 2.0 + 2.0 * u(rng);
    }
    const RobotModel arm(spec);
    World world;
    for (int k = 0; k < 3; ++k) {
      Obstacle o;
      o.name = "box" + std::to_string(k);
      o.shape.kind = Shape::Kind::Box;
      const double a = 2 * M_PI * u(rng), r = 0.5 + 0.5 * u(rng);
      o.shape.pose = Eigen::Translation3d(r * std::cos(a), r * std::sin(a), 0.0) *
                     Eigen::Isometry3d::Identity();
      o.shape.size = Eigen::Vector3d(0.05 + 0.15 * u(rng), 0.05 + 0.15 * u(rng), 1.0);
      world.obstacles.push_back(o);
    }
    SimulationParams sp;
    sp.dt = 1e-3;
    sp.evaluation = EnergyEvaluation::Fast;
    auto sim = std::make_unique<EdgeSimulator>(
        arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)), ControllerParams{}, sp);
    MotionPlannerOptions opt;
    opt.roadmap.nodes = 80;
    opt.roadmap.seed = static_cast<std::uint64_t>(trial + 1);
    const CollisionChecker base(arm, world);
    const auto padded = makeRoadmapChecker(base, opt.roadmap);
    CollisionWorkspace pws(*padded);
    Eigen::VectorXd start(3), goal(3);
    bool found = false;
    for (int attempt = 0; attempt < 200 && !found; ++attempt) {
      for (int j = 0; j < 3; ++j) start[j] = -3.0 + 6.0 * u(rng), goal[j] = -3.0 + 6.0 * u(rng);
      found =
          padded->isValid(pws, start) && padded->isValid(pws, goal) && (goal - start).norm() > 2.0;
    }
    ASSERT_TRUE(found);
    MotionPlanner planner(arm, std::move(sim), world, start, goal, opt);
    const PlanResult plan = planner.plan();
    if (!plan.found() || plan.path.size() < 3) continue;
    ++cases;
    const TrajectoryResult t = planner.smoothTrajectory(plan.path);
    smooth += t.status == TrajectoryStatus::Smooth;
    EXPECT_LE(t.energy, t.rest_to_rest_energy * (1 + 1e-12)) << "trial " << trial;
    EXPECT_LE(t.duration, t.rest_to_rest_duration * (1 + 1e-9)) << "trial " << trial;
    const RobotModel& model = planner.simulator()->model();
    CollisionWorkspace ws(base);
    Eigen::VectorXd q(3), qd(3), qdd(3);
    for (double s = 0.0; s <= t.duration; s += 5e-4) {
      t.trajectory.sample(s, q, qd, qdd);
      ASSERT_TRUE(base.isValid(ws, q)) << "trial " << trial << " t " << s;
      for (int j = 0; j < 3; ++j) {
        const JointLimits& l = model.joint(j).limits;
        ASSERT_LE(std::abs(qd[j]), l.velocity * (1 + 1e-6)) << "trial " << trial;
        ASSERT_LE(std::abs(qdd[j]), l.acceleration * (1 + 1e-6)) << "trial " << trial;
      }
    }
  }
  EXPECT_GE(cases, 5);
  EXPECT_GE(smooth, cases / 2);  // most routes do get a smooth trajectory
  std::printf("%d of %d random routes smooth\n", smooth, cases);
}
