// A simulated 1 kHz controller: the arm (the motor model, integrated by the plant) tracks the
// planned edges; part-way a new obstacle is sensed, the world is updated, and the planner
// replans from the arm's actual configuration within 0.5 ms per tick, resuming across ticks.
// Prints the worst replan latency per tick and the allocations made by those replans.
#include <armplan/planning/motion_planner.hpp>
#include <armplan/robot/kinematics.hpp>
#include <armplan/robot/presets.hpp>
#include <atomic>
#include <chrono>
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
  std::vector<NodeId> path;
  path.reserve(static_cast<size_t>(planner.numNodes()) + 2);
  if (planner.plan(path) != PlanStatus::Found || path.size() < 4) return 1;

  const EdgeSimulator& plant = *planner.simulator();
  EdgeWorkspace plant_ws(plant);
  EdgeTrace trace;
  size_t edge = 0, sample = 0;  // the arm is at `sample` of the simulated edge path[edge] → +1
  auto track = [&] {            // the plant integrates arm and motors along the next edge
    const Eigen::MatrixXd& c = planner.roadmap().configs;
    (void)plant.simulate(plant_ws, c.col(path[edge]), c.col(path[edge + 1]), &trace);
    sample = 0;
  };
  track();
  Eigen::VectorXd q(3);  // the arm's actual configuration
  bool sensed = false, replanning = false;
  double worst = 0.0, update_ms = 0.0;  // [s], [ms]
  int ticks = 0, replan_ticks = 0;
  for (; ticks < 100000; ++ticks) {
    if (!replanning && ++sample >= trace.samples()) {  // plant: reached the next node
      if (path[++edge] == planner.goal()) break;
      track();
    }
    for (int j = 0; j < 3; ++j) q[j] = trace.q[sample * 3 + static_cast<size_t>(j)];
    const auto t0 = Clock::now();
    if (!sensed && edge == 1 && sample == trace.samples() / 2) {  // sensing: not steady state
      sensed = true;
      Workspace ws(arm);
      forwardKinematics(arm, ws, planner.roadmap().configs.col(path[3]));
      Obstacle ball{"ball", {}};  // a 5 cm sphere where the path's third node puts the tip
      ball.shape.kind = Shape::Kind::Sphere;
      ball.shape.radius = 0.05;
      ball.shape.pose.translation() = tipPose(arm, ws).translation();
      (void)planner.addObstacle(ball);
      if (planner.setStart(q).status != AttachStatus::Attached) return 1;
      update_ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
      replanning = true;
      continue;
    }
    if (!replanning) continue;  // a real controller would also watch its sensors here
    g_counting = true;          // resumable, budgeted replan: at most 0.5 ms of this tick
    const PlanStatus st = planner.plan(path, {0, t0 + std::chrono::microseconds(500)});
    g_counting = false;
    worst = std::max(worst, std::chrono::duration<double>(Clock::now() - t0).count());
    ++replan_ticks;
    if (st == PlanStatus::BudgetExhausted) continue;
    if (st != PlanStatus::Found) return 1;
    replanning = false;
    edge = 0;
    track();
  }
  std::cout << "reached goal after " << ticks << " ticks; world update + attach " << update_ms
            << " ms; replan over " << replan_ticks << " tick(s), worst " << 1e3 * worst
            << " ms per tick; allocations while replanning: ";
  std::cout << (kCounts ? std::to_string(g_allocations.load()) : "not counted here") << "\n";
  return sensed && g_allocations.load() == 0 ? 0 : 1;
}
