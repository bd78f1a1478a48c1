// The trajectory stage on the shipped scenarios' planned routes: never worse than the route's
// rest-to-rest chain, within every limit on a dense grid, collision-free by an independent
// dense check of the bare arm in the known world, and passing the interior waypoints without
// stopping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>

#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"
#include "random_robot.hpp"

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

/// A planar 3-link arm's simulator: thesis motors, dt = 1 ms, `fast` energies.
std::unique_ptr<EdgeSimulator> thesisFastSimulator(const RobotModel& arm) {
  SimulationParams sp;
  sp.dt = 1e-3;
  sp.evaluation = EnergyEvaluation::Fast;
  return std::make_unique<EdgeSimulator>(
      arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Thesis)), ControllerParams{}, sp);
}

/// A seeded planar 3-link arm (random link lengths and joint limits) among three random boxes,
/// with thesis motors and `fast` energies, and its planner (an 80-node roadmap) from a random
/// start to a random goal at least 2 rad apart, both valid for the padded roadmap checker
/// (`planner` is null if 200 draws find none).
struct RandomPlanarCell {
  World world;
  Eigen::VectorXd start, goal;
  std::unique_ptr<MotionPlanner> planner;
};

RandomPlanarCell randomPlanarCell(std::mt19937_64& rng, int trial) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotSpec spec = planarArm({0.3 + 0.3 * u(rng), 0.2 + 0.3 * u(rng), 0.1 + 0.2 * u(rng)},
                             {2.0, 1.5, 1.0}, 0.03);
  for (auto& j : spec.joints) {
    j.limits.velocity = 1.0 + u(rng);
    j.limits.acceleration = 2.0 + 2.0 * u(rng);
  }
  const RobotModel arm(spec);
  RandomPlanarCell cell;
  for (int k = 0; k < 3; ++k) {
    Obstacle o;
    o.name = "box" + std::to_string(k);
    o.shape.kind = Shape::Kind::Box;
    const double a = 2 * M_PI * u(rng), r = 0.5 + 0.5 * u(rng);
    o.shape.pose =
        Eigen::Translation3d(r * std::cos(a), r * std::sin(a), 0.0) * Eigen::Isometry3d::Identity();
    o.shape.size = Eigen::Vector3d(0.05 + 0.15 * u(rng), 0.05 + 0.15 * u(rng), 1.0);
    cell.world.obstacles.push_back(o);
  }
  auto sim = thesisFastSimulator(arm);
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 80;
  opt.roadmap.seed = static_cast<std::uint64_t>(trial + 1);
  const auto padded = makeRoadmapChecker(CollisionChecker(arm, cell.world), opt.roadmap);
  CollisionWorkspace pws(*padded);
  cell.start.resize(3), cell.goal.resize(3);
  for (int attempt = 0; attempt < 200; ++attempt) {
    for (int j = 0; j < 3; ++j)
      cell.start[j] = -3.0 + 6.0 * u(rng), cell.goal[j] = -3.0 + 6.0 * u(rng);
    if (padded->isValid(pws, cell.start) && padded->isValid(pws, cell.goal) &&
        (cell.goal - cell.start).norm() > 2.0) {
      cell.planner = std::make_unique<MotionPlanner>(arm, std::move(sim), cell.world, cell.start,
                                                     cell.goal, opt);
      break;
    }
  }
  return cell;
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
  int smooth = 0, cases = 0;
  for (int trial = 0; trial < 8; ++trial) {
    RandomPlanarCell cell = randomPlanarCell(rng, trial);
    ASSERT_TRUE(cell.planner);
    MotionPlanner& planner = *cell.planner;
    const CollisionChecker base(planner.model(), cell.world);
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

namespace {

/// Limits on a 1 ms grid of `tr` and its start equal to `current` at t (q, q̇, q̈).
void expectJoinsAndKeepsLimits(const RobotModel& model, const SmoothTrajectory& current, double t,
                               const SmoothTrajectory& tr, const std::string& what) {
  const int n = model.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n), q0(n), qd0(n), qdd0(n);
  current.sample(t, q0, qd0, qdd0);
  tr.sample(0.0, q, qd, qdd);
  EXPECT_LT((q - q0).norm(), 1e-9) << what;
  EXPECT_LT((qd - qd0).norm(), 1e-9) << what;
  EXPECT_LT((qdd - qdd0).norm(), 1e-8 * (1.0 + qdd0.norm())) << what;
  for (double s = 0.0; s <= tr.duration(); s += 1e-3) {
    tr.sample(s, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joint(j).limits;
      ASSERT_LE(std::abs(qd[j]), l.velocity * (1 + 1e-6)) << what << " joint " << j << " t " << s;
      ASSERT_LE(std::abs(qdd[j]), l.acceleration * (1 + 1e-6)) << what << " joint " << j;
      ASSERT_TRUE(q[j] >= l.lower - 1e-9 && q[j] <= l.upper + 1e-9) << what << " joint " << j;
    }
  }
  tr.sample(tr.duration(), q, qd, qdd);
  EXPECT_LT(qd.norm(), 1e-12) << what << ": does not end at rest";
}

}  // namespace

TEST(TrajectoryStage, BrakesToRestAlongTheCurrentPath) {
  // From several moments of the default scenario's smooth trajectory: the braking leaves the
  // arm's state C², keeps every limit, ends at rest on the current path, and is collision-free.
  Planned p = plan("default");
  TrajectoryOptions o;
  o.resolution = p.planner->options().roadmap.resolution;
  const TrajectoryResult smooth =
      smoothRoute(*p.planner->simulator(), p.planner->roadmapChecker(), p.route, o);
  ASSERT_EQ(smooth.status, TrajectoryStatus::Smooth);
  const SmoothTrajectory& current = smooth.trajectory;
  const int n = current.dof();
  for (const double f : {0.1, 0.35, 0.6, 0.97}) {
    const double t = f * current.duration();
    const TrajectoryResult b =
        brakeToRest(*p.planner->simulator(), p.planner->roadmapChecker(), current, t, o);
    const std::string what = "braking at " + std::to_string(t);
    ASSERT_EQ(b.status, TrajectoryStatus::Braking) << what << ": " << b.reason;
    expectJoinsAndKeepsLimits(p.planner->model(), current, t, b.trajectory, what);
    expectCollisionFree(p, b.trajectory, what);
    EXPECT_TRUE(std::isfinite(b.energy)) << what;
    // On the current path: the stop is the current trajectory's configuration at t + T_b/2
    // (the time scaling's end), or the current trajectory's own end.
    Eigen::VectorXd q(n), qd(n), qdd(n), qe(n);
    b.trajectory.sample(b.trajectory.duration(), qe, qd, qdd);
    current.sample(std::min(t + 0.5 * b.trajectory.duration(), current.duration()), q, qd, qdd);
    const bool rest_of_path = b.reason == "the rest of the current motion";
    if (!rest_of_path) {
      EXPECT_LT((q - qe).norm(), 1e-9) << what;
    }
    std::printf("%s: %.3f s, %.2f J%s\n", what.c_str(), b.duration, b.energy,
                rest_of_path ? " (the rest of the motion)" : "");
  }
}

TEST(TrajectoryStage, ReplansFromTheMovingStateWithoutStopping) {
  // The default scenario's smooth trajectory; part-way, an obstacle appears on the rest of the
  // path. replanFrom plans from the arm's state there: the new motion starts from it C², keeps
  // every limit, is collision-free in the new world by a dense bare check, and reaches the goal
  // at rest (or, if no smooth join exists, brakes safely).
  Planned p = plan("default");
  const TrajectoryResult smooth = p.planner->smoothTrajectory(p.planner->plan().path);
  ASSERT_EQ(smooth.status, TrajectoryStatus::Smooth);
  const SmoothTrajectory current = smooth.trajectory;
  const RobotModel& model = p.planner->model();
  const int n = model.dof();
  Workspace fk(model);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  // The obstacle: a 4 cm cube at the tip where the arm will be later on, at the first of a few
  // places that the old motion runs into, that leave the arm at t clear of it and a way to the
  // goal, and from which the arm's moving state joins a new route (elsewhere it brakes).
  const double t = 0.3 * current.duration();
  Eigen::VectorXd q_t(n);
  current.sample(t, q_t, qd, qdd);
  std::optional<TrajectoryResult> replanned;
  for (int i = 0; i < 24; ++i) {
    const double f = 0.4 + 0.025 * i;
    current.sample(f * current.duration(), q, qd, qdd);
    forwardKinematics(model, fk, q);
    Obstacle crate;
    crate.name = "crate";
    crate.shape.kind = Shape::Kind::Box;
    crate.shape.size = Eigen::Vector3d(0.04, 0.04, 1.0);
    crate.shape.pose =
        Eigen::Translation3d(tipPose(model, fk).translation()) * Eigen::Isometry3d::Identity();
    (void)p.planner->addObstacle(crate);
    const CollisionChecker bare(model, p.planner->world(), p.scenario.collision);
    CollisionWorkspace ws(bare);
    bool hits = false;  // the old motion really runs into it
    for (double s = t; s < current.duration() && !hits; s += 1e-3) {
      current.sample(s, q, qd, qdd);
      hits = !bare.isValid(ws, q);
    }
    if (hits && bare.isValid(ws, q_t) && p.planner->plan().found()) {
      TrajectoryResult r = p.planner->replanFrom(current, t);
      std::printf(
          "crate at %.0f %% of the motion, replanned at %.2f s: %s, %.2f J in %.2f s, "
          "%d waypoints%s%s\n",
          100.0 * f, t, toString(r.status), r.energy, r.duration, r.waypoints,
          r.reason.empty() ? "" : ", ", r.reason.c_str());
      if (r.status == TrajectoryStatus::Smooth) {
        replanned = std::move(r);
        break;
      }
    }
    (void)p.planner->removeObstacle("crate");
  }
  ASSERT_TRUE(replanned);
  const TrajectoryResult& r = *replanned;
  expectJoinsAndKeepsLimits(model, current, t, r.trajectory, "replanned");
  expectCollisionFree(p, r.trajectory, "replanned");
  r.trajectory.sample(r.duration, q, qd, qdd);
  EXPECT_LT((q - p.route.col(p.route.cols() - 1)).norm(), 1e-9);
  EXPECT_TRUE(std::isfinite(r.energy));
  EXPECT_LT(r.max_tracking_error, 1e-3);
  // Misuse.
  EXPECT_THROW((void)p.planner->replanFrom(current, current.duration()), Error);
}

TEST(TrajectoryStage, RandomRoutesKeepTheMotorLimitsOnADenseGrid) {
  // Seeded: random 3- and 6-DoF chains (some prismatic) with geared motors, random routes in an
  // empty world. Each joint's current and voltage limits (and on some, its effort limit) are
  // set 0-5 % above the peaks of the route's rest-to-rest chain, so they bind on the faster
  // smooth motion. Oracle: the feedforward current, voltage and torque (motorCommands, the
  // model the drives follow) every 0.2 ms of the returned trajectory. Some 6-DoF routes have
  // 16-20 waypoints: over 100 variables, the Newton solver's problems.
  int smooth = 0, long_smooth = 0, long_routes = 0;
  constexpr int kTrials = 16;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(7000 + trial));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = trial % 2 ? 6 : 3, m = trial % 4 == 1 ? 16 + trial % 5 : 3 + trial % 7;
    RobotSpec spec = test::randomChain(rng, n, trial % 4 == 3);
    for (auto& j : spec.joints) {
      j.limits.lower = -3.0, j.limits.upper = 3.0;
      j.limits.velocity = 1.0 + 0.5 * u(rng);
      j.limits.acceleration = 3.0 + u(rng);
    }
    SimulationParams sp;
    sp.dt = 2e-4;  // stable for the light links the random arms may have
    sp.regeneration = trial % 3 != 0;
    sp.electrical = ElectricalModel::QuasiStatic;
    std::vector<MotorParams> motors(static_cast<size_t>(n), motorPreset(MotorPreset::Geared));
    Eigen::MatrixXd w(n, m);
    w.col(0).setZero();
    for (int k = 1; k < m; ++k)
      for (int j = 0; j < n; ++j) w(j, k) = w(j, k - 1) + 0.4 * u(rng);
    // Peak |i_j| and |V_j| of a trajectory every 0.2 ms, and its worst ratio to the limits.
    struct Peaks {
      Eigen::VectorXd current, voltage;
      double worst = 0.0;
    };
    auto peaks = [&](const EdgeSimulator& sim, const SmoothTrajectory& tr) {
      const RobotModel& model = sim.model();
      Workspace dyn(model);
      Eigen::VectorXd q(n), qd(n), qdd(n), i(n), V(n);
      Peaks p{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
      for (double s = 0.0; s <= tr.duration(); s += 2e-4) {
        tr.sample(s, q, qd, qdd);
        sim.motorCommands(dyn, q, qd, qdd, i, V);
        p.current = p.current.cwiseMax(i.cwiseAbs());
        p.voltage = p.voltage.cwiseMax(V.cwiseAbs());
      }
      for (int j = 0; j < n; ++j) {
        const MotorParams& mo = sim.motors()[static_cast<size_t>(j)];
        if (mo.current_limit) p.worst = std::max(p.worst, p.current[j] / *mo.current_limit);
        if (mo.voltage_limit) p.worst = std::max(p.worst, p.voltage[j] / *mo.voltage_limit);
        if (const auto& e = model.joint(j).limits.effort)
          p.worst = std::max(p.worst, p.current[j] * mo.torquePerAmp() / *e);
      }
      return p;
    };
    const RobotModel unlimited(spec);
    const EdgeSimulator probe(unlimited, motors, ControllerParams{}, sp);
    const Peaks chain =
        peaks(probe, SmoothTrajectory::restToRest(unlimited, w, probe.controller().min_duration));
    for (int j = 0; j < n; ++j) {
      const double f = 1.0 + 0.05 * (0.5 + 0.5 * u(rng));
      MotorParams& mo = motors[static_cast<size_t>(j)];
      if (trial % 3 != 2) mo.current_limit = f * std::max(chain.current[j], 1e-3);
      if (trial % 3 != 1) mo.voltage_limit = f * std::max(chain.voltage[j], 1e-3);
      if (trial % 5 == 4)
        spec.joints[static_cast<size_t>(j)].limits.effort =
            f * std::max(chain.current[j], 1e-3) * mo.torquePerAmp();
    }
    const RobotModel arm(spec);
    const EdgeSimulator sim(arm, motors, ControllerParams{}, sp);
    const CollisionChecker checker(arm, World{});
    TrajectoryOptions o;
    o.shortcut = m < 16;  // the long routes keep every waypoint (an empty world shortcuts all)
    const TrajectoryResult t = smoothRoute(sim, checker, w, o);
    EXPECT_LE(t.energy, t.rest_to_rest_energy) << "trial " << trial;
    smooth += t.status == TrajectoryStatus::Smooth;
    if (m >= 16) {
      // The optimiser's work, not its start's (the start alone saves under 5 % on these).
      ++long_routes, long_smooth += t.status == TrajectoryStatus::Smooth;
      EXPECT_GE(1.0 - t.energy / t.rest_to_rest_energy, 0.10) << "trial " << trial;
    }
    EXPECT_LE(peaks(sim, t.trajectory).worst, 1.0 + 1e-9)
        << "trial " << trial << ": " << toString(t.status);
  }
  EXPECT_GE(smooth, kTrials * 3 / 4);  // the limits bind, yet most routes get a smooth motion
  EXPECT_EQ(long_smooth, long_routes);
  std::printf("%d of %d routes smooth within their motor limits (%d of %d long ones)\n", smooth,
              kTrials, long_smooth, long_routes);
}

TEST(TrajectoryStage, ReplansFromRandomMovingStatesSafely) {
  // Seeded: planar arms among random boxes follow their smooth trajectory; at a random moment
  // replanFrom runs in the unchanged world, then with a small crate where the tip will be a
  // little later (on the motion: it must turn or stop) or anywhere near the arm. Every answer
  // starts from the arm's state C², keeps every limit on a 1 ms grid and is collision-free by a
  // dense bare check of the world it was planned in; a smooth or continuing one ends at the
  // goal. In the unchanged world the arm never brakes: the rest of its motion is still valid.
  std::map<std::string, int> outcome;
  int cases = 0;
  for (int trial = 0; trial < 28; ++trial) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(3000 + trial));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    RandomPlanarCell cell = randomPlanarCell(rng, trial);
    ASSERT_TRUE(cell.planner);
    MotionPlanner& planner = *cell.planner;
    const RobotModel& arm = planner.model();
    const Eigen::VectorXd& goal = cell.goal;
    Eigen::VectorXd q(3), qd(3), qdd(3);
    auto box = [&](const std::string& name, const Eigen::Vector3d& at, double side) {
      Obstacle o;
      o.name = name;
      o.shape.kind = Shape::Kind::Box;
      o.shape.pose = Eigen::Translation3d(at) * Eigen::Isometry3d::Identity();
      o.shape.size = Eigen::Vector3d(side * (0.5 + u(rng)), side * (0.5 + u(rng)), 1.0);
      return o;
    };
    const PlanResult plan = planner.plan();
    if (!plan.found() || plan.path.size() < 3) continue;
    const TrajectoryResult followed = planner.smoothTrajectory(plan.path);
    if (followed.status != TrajectoryStatus::Smooth) continue;
    ++cases;
    const SmoothTrajectory& current = followed.trajectory;
    const double t = (0.05 + 0.8 * u(rng)) * current.duration();
    auto check = [&](const TrajectoryResult& r, const std::string& what) {
      ++outcome[toString(r.status)];
      if (r.status == TrajectoryStatus::Unsafe) return;  // nothing is safe (see below)
      expectJoinsAndKeepsLimits(arm, current, t, r.trajectory, what);
      const CollisionChecker bare(arm, planner.world());
      CollisionWorkspace ws(bare);
      for (double s = 0.0; s <= r.duration; s += 5e-4) {
        r.trajectory.sample(s, q, qd, qdd);
        ASSERT_TRUE(bare.isValid(ws, q)) << what << " at " << s;
      }
      EXPECT_TRUE(std::isfinite(r.energy)) << what;
      if (r.status == TrajectoryStatus::Smooth || r.status == TrajectoryStatus::Continuing) {
        r.trajectory.sample(r.duration, q, qd, qdd);
        EXPECT_LT((q - goal).norm(), 1e-9) << what;
      }
    };
    const std::string what = "trial " + std::to_string(trial);
    const TrajectoryResult same = planner.replanFrom(current, t);
    EXPECT_TRUE(same.status == TrajectoryStatus::Smooth ||
                same.status == TrajectoryStatus::Continuing)
        << what << ", unchanged world: " << toString(same.status) << " (" << same.reason << ")";
    check(same, what + ", unchanged world");
    // The crate: where the tip will be shortly after t, or anywhere within the arm's reach.
    Workspace fk(arm);
    current.sample(std::min(t + (0.05 + 0.3 * u(rng)) * current.duration(), current.duration()), q,
                   qd, qdd);
    forwardKinematics(arm, fk, q);
    Eigen::Vector3d at = tipPose(arm, fk).translation();
    if (trial % 2) {
      const double a = 2 * M_PI * u(rng), r = 1.1 * u(rng);
      at = {r * std::cos(a), r * std::sin(a), 0.0};
    }
    (void)planner.addObstacle(box("crate", at, 0.06));
    const CollisionChecker bare(arm, planner.world());
    CollisionWorkspace ws(bare);
    current.sample(t, q, qd, qdd);
    if (!bare.isValid(ws, q)) continue;  // the crate on the arm itself
    const TrajectoryResult r = planner.replanFrom(current, t);
    check(r, what + " with the crate: " + toString(r.status) + " (" + r.reason + ")");
    if (r.status == TrajectoryStatus::Unsafe) {  // then even the padded braking collides
      const TrajectoryResult b = brakeToRest(*planner.simulator(), planner.roadmapChecker(),
                                             current, t, TrajectoryOptions{});
      EXPECT_EQ(b.status, TrajectoryStatus::Unsafe) << what;
    }
  }
  EXPECT_GE(cases, 12);
  EXPECT_GE(outcome["continuing"], 1);  // a crate off the motion, no smooth join
  for (const auto& [k, v] : outcome) std::printf("%s: %d\n", k.c_str(), v);
}

TEST(TrajectoryStage, SmoothMotionsNeverEnterAForbiddenZone) {
  // Seeded: planar arms with a forbidden zone that the straight joint-space motion from start
  // to goal crosses (the route goes around it; a shortcut or a blend must not cut through).
  // The smooth motion, and the answers of replanFrom after a second zone appears on the rest
  // of the motion, are sampled every 0.5 ms against the zones as obstacles (bare arm).
  int cases = 0, replans = 0;
  for (int trial = 0; trial < 40 && cases < 6; ++trial) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(900 + trial));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03));
    auto zone = [&](const std::string& name, const Eigen::Vector3d& at, double side) {
      HazardZone z;
      z.name = name;
      z.forbidden = true;
      z.shape.kind = Shape::Kind::Box;
      z.shape.pose = Eigen::Translation3d(at) * Eigen::Isometry3d::Identity();
      z.shape.size = Eigen::Vector3d(side, side, 1.0);
      return z;
    };
    Eigen::VectorXd start(3), goal(3), q(3), qd(3), qdd(3);
    for (int j = 0; j < 3; ++j) start[j] = -2.5 + 5.0 * u(rng), goal[j] = -2.5 + 5.0 * u(rng);
    // The zone where the tip is halfway along the straight motion.
    Workspace fk(arm);
    forwardKinematics(arm, fk, 0.5 * (start + goal));
    World world;
    world.hazards.push_back(zone("curtain", tipPose(arm, fk).translation(), 0.12));
    auto zonesAsObstacles = [](const World& w) {
      World out;
      for (const HazardZone& z : w.hazards) out.obstacles.push_back({z.name, z.shape});
      return out;
    };
    CheckerOptions region;
    region.refuse_base_overlap = false;
    const CollisionChecker zones0(arm, zonesAsObstacles(world), region);
    CollisionWorkspace zws(zones0);
    if (!zones0.isValid(zws, start) || !zones0.isValid(zws, goal)) continue;
    auto sim = thesisFastSimulator(arm);
    MotionPlannerOptions opt;
    opt.roadmap.nodes = 120;
    opt.roadmap.seed = static_cast<std::uint64_t>(trial + 1);
    MotionPlanner planner(arm, std::move(sim), world, start, goal, opt);
    const PlanResult plan = planner.plan();
    if (!plan.found() || plan.path.size() < 3) continue;
    ++cases;
    auto expectOutside = [&](const SmoothTrajectory& tr, const World& w, const std::string& what) {
      const CollisionChecker zones(arm, zonesAsObstacles(w), region);
      CollisionWorkspace ws(zones);
      for (double s = 0.0; s <= tr.duration(); s += 5e-4) {
        tr.sample(s, q, qd, qdd);
        ASSERT_TRUE(zones.isValid(ws, q)) << what << " enters a forbidden zone at t = " << s;
      }
    };
    const std::string what = "trial " + std::to_string(trial);
    const TrajectoryResult motion = planner.smoothTrajectory(plan.path);
    expectOutside(motion.trajectory, planner.world(), what);
    if (motion.status != TrajectoryStatus::Smooth) continue;
    // A second zone on the rest of the motion, then a replan from a moment before it.
    const double t = 0.2 * motion.duration;
    motion.trajectory.sample(0.6 * motion.duration, q, qd, qdd);
    forwardKinematics(arm, fk, q);
    (void)planner.addHazard(zone("second", tipPose(arm, fk).translation(), 0.08));
    motion.trajectory.sample(t, q, qd, qdd);
    const CollisionChecker zones1(arm, zonesAsObstacles(planner.world()), region);
    CollisionWorkspace ws1(zones1);
    if (!zones1.isValid(ws1, q)) continue;
    const TrajectoryResult r = planner.replanFrom(motion.trajectory, t);
    ++replans;
    if (r.status != TrajectoryStatus::Unsafe)
      expectOutside(r.trajectory, planner.world(),
                    what + " replanned (" + toString(r.status) + ")");
  }
  EXPECT_GE(cases, 4);
  EXPECT_GE(replans, 2);
  std::printf("%d routes around a forbidden zone, %d replans\n", cases, replans);
}
