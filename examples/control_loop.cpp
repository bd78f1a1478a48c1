// A simulated 1 kHz controller following the smooth, energy-optimal trajectory. Part-way a new
// obstacle is sensed on the path ahead: the world is updated and the planner replans from the
// state the arm will have 0.5 s later (it keeps moving meanwhile), and the controller switches
// to the new trajectory at that instant without stopping the arm. If no new trajectory joins
// smoothly, the planner's answer is a checked braking to rest along the current path.
// Each tick samples the reference (q, q̇, q̈) and the motors' feedforward currents and
// voltages. Prints the switch, the speed across it, the replan time against the 0.5 s
// look-ahead, the peak current, and the allocations made by the 1 kHz part (none).
#include <algorithm>
#include <armplan/planning/motion_planner.hpp>
#include <armplan/robot/dynamics.hpp>
#include <armplan/robot/kinematics.hpp>
#include <armplan/robot/presets.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>

static std::atomic<long> g_allocations{0};
static std::atomic<bool> g_counting{false};
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)  // sanitizers own malloc
constexpr bool kCounts = true;
extern "C" void* __libc_malloc(size_t);
extern "C" void* malloc(size_t size) {  // counts this process's allocations (glibc)
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_malloc(size);
}
#else
constexpr bool kCounts = false;
#endif

int main() {
  using namespace armplan;
  using Clock = std::chrono::steady_clock;
  const RobotModel arm(planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03));
  auto motors = std::make_unique<EdgeSimulator>(  // RK4 at 1 ms, the controller's rate
      arm, std::vector<MotorParams>(3, motorPreset(MotorPreset::Geared)), ControllerParams{},
      SimulationParams{.dt = 1e-3, .electrical = ElectricalModel::Auto});
  MotionPlannerOptions options;
  options.roadmap.nodes = 150;
  MotionPlanner planner(arm, std::move(motors), World{}, Eigen::Vector3d(-2.0, 0.5, 0.3),
                        Eigen::Vector3d(0.3, -0.6, 0.4), options);
  const PlanResult first = planner.plan();
  if (!first.found() || first.path.size() < 3) return 1;
  TrajectoryResult motion = planner.smoothTrajectory(first.path);
  std::cout << "plan: " << toString(motion.status) << ", " << motion.energy << " J in "
            << motion.duration << " s (rest-to-rest " << motion.rest_to_rest_energy << " J in "
            << motion.rest_to_rest_duration << " s)\n";

  constexpr double kDt = 1e-3, kLookAhead = 0.5;  // [s]
  const EdgeSimulator& drives = *planner.simulator();
  Workspace dyn(drives.model());
  Eigen::VectorXd q(3), qd(3), qdd(3), q_ahead(3), qd_ahead(3), qdd_ahead(3), amps(3), volts(3);
  double peak_current = 0.0;                                       // [A]
  auto tick = [&](const SmoothTrajectory& reference, double at) {  // the 1 kHz part
    g_counting = true;
    reference.sample(at, q, qd, qdd);
    drives.motorCommands(dyn, q, qd, qdd, amps, volts);  // what the drives are sent
    g_counting = false;
    peak_current = std::max(peak_current, amps.cwiseAbs().maxCoeff());
  };
  double t = 0.0, speed_before = 0.0, speed_after = 0.0, replan_s = 0.0, min_speed = 1e9;
  bool sensed = false, switched = false;
  const double sense_at = 0.3 * motion.duration;
  long ticks = 0;
  for (; ticks < 200000; ++ticks) {
    tick(motion.trajectory, t);
    if (switched && t < 0.9 * motion.duration) min_speed = std::min(min_speed, qd.norm());
    if (!sensed && t >= sense_at) {
      sensed = true;
      // Sensing: a 5 cm ball where the tip will be 60 % of the way along.
      motion.trajectory.sample(0.6 * motion.duration, q_ahead, qd_ahead, qdd_ahead);
      Workspace ws(arm);
      forwardKinematics(arm, ws, q_ahead);
      Obstacle ball{"ball", {}};
      ball.shape.kind = Shape::Kind::Sphere;
      ball.shape.radius = 0.05;
      ball.shape.pose.translation() = tipPose(arm, ws).translation();
      const auto t0 = Clock::now();
      (void)planner.addObstacle(ball);
      const double update_s = std::chrono::duration<double>(Clock::now() - t0).count();
      // The arm keeps moving for the look-ahead; the new motion starts from its state then.
      const double switch_at = t + kLookAhead;
      TrajectoryResult next = planner.replanFrom(motion.trajectory, switch_at);
      replan_s = std::chrono::duration<double>(Clock::now() - t0).count();
      motion.trajectory.sample(switch_at, q_ahead, qd_ahead, qdd_ahead);
      next.trajectory.sample(0.0, q, qd, qdd);
      speed_before = qd_ahead.norm();
      speed_after = qd.norm();
      std::cout << "sensed a ball at t = " << t << " s; replanned from t = " << switch_at
                << " s in " << 1e3 * replan_s << " ms (world update " << 1e3 * update_s
                << " ms, attach " << 1e3 * planner.lastAttach().seconds << " ms; look-ahead "
                << 1e3 * kLookAhead << " ms): " << toString(next.status) << ", " << next.energy
                << " J in " << next.duration << " s, tracking error " << next.max_tracking_error
                << " rad" << (next.reason.empty() ? "" : " (" + next.reason + ")") << "\n";
      if (next.status == TrajectoryStatus::Unsafe) return 1;
      // Follow the current motion until the switch, then the new one from its start.
      for (; t + kDt <= switch_at + 1e-12; t += kDt, ++ticks) tick(motion.trajectory, t);
      const double offset = switch_at - t;  // the new motion's clock at the next tick
      motion = std::move(next);
      switched = true;
      t = -offset;
    }
    t += kDt;
    if (t > motion.duration) break;
  }
  motion.trajectory.sample(motion.duration, q, qd, qdd);
  const bool smooth_switch = std::abs(speed_after - speed_before) < 1e-9 * (1.0 + speed_before);
  std::cout << "reached " << q.transpose() << " at rest after " << ticks
            << " ticks; speed across the switch " << speed_before << " -> " << speed_after
            << " rad/s, slowest after it " << min_speed << " rad/s; peak current " << peak_current
            << " A; allocations at 1 kHz: "
            << (kCounts ? std::to_string(g_allocations.load()) : "not counted here") << "\n";
  return sensed && switched && smooth_switch && g_allocations.load() == 0 ? 0 : 1;
}
