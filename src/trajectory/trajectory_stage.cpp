// The trajectory stage (trajectory_stage.hpp): shortcut, optimise, check, simulate, compare.
#include "armplan/trajectory/trajectory_stage.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include <tbb/task_group.h>

#include "../util/parallel.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "blend_problem.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A task run beside the caller's work in the shared arena (whose other thread the optimiser's
/// serial parts leave idle); join() waits for it and rethrows what it threw.
class Background {
 public:
  explicit Background(std::function<void()> task) : arena_(detail::sharedArena(0)) {
    arena_.execute([&] { group_.run(std::move(task)); });
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() {
    try {
      join();
    } catch (...) {  // already unwinding, or the result unused
    }
  }
  void join() {
    if (joined_) return;
    joined_ = true;
    arena_.execute([&] { group_.wait(); });
  }

 private:
  tbb::task_arena& arena_;
  tbb::task_group group_;
  bool joined_ = false;
};

/// The waypoints kept by greedy shortcutting: from each kept waypoint, the farthest later one
/// that a straight collision-free motion reaches.
std::vector<int> shortcut(const CollisionChecker& checker, const Eigen::MatrixXd& route,
                          double resolution) {
  CollisionWorkspace ws(checker);
  const int m = static_cast<int>(route.cols());
  std::vector<int> kept{0};
  int i = 0;
  while (i < m - 1) {
    int next = i + 1;  // the route's own edge is free
    for (int j = m - 1; j > i + 1; --j)
      if (checker.checkMotion(ws, route.col(i), route.col(j), resolution).valid) {
        next = j;
        break;
      }
    kept.push_back(next);
    i = next;
  }
  return kept;
}

/// The kinematics of `tr` on the dense grid (`samples` per segment).
struct Grid {
  double peak_velocity = 0.0;  // max |q̇_j| / v_max_j
  double stretch = 1.0;        // the time scaling that brings q̇ and q̈ within their limits
  double peak_speed = 0.0;     // max ‖q̇‖
  double slowest = kInf;       // min ‖q̇‖ between the first and last 10 % of the motion
  bool position = false;       // a joint leaves its range
};

Grid grid(const RobotModel& model, const SmoothTrajectory& tr, int samples) {
  const int n = model.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  Grid g;
  for (int k = 0; k < tr.segments(); ++k) {
    const double t0 = tr.times()[static_cast<size_t>(k)];
    const double h = tr.times()[static_cast<size_t>(k) + 1] - t0;
    for (int i = 0; i <= samples; ++i) {
      const double t = t0 + h * i / samples;
      tr.sample(t, q, qd, qdd);
      g.peak_speed = std::max(g.peak_speed, qd.norm());
      if (t > 0.1 * tr.duration() && t < 0.9 * tr.duration())
        g.slowest = std::min(g.slowest, qd.norm());
      for (int j = 0; j < n; ++j) {
        const JointLimits& l = model.joint(j).limits;
        g.peak_velocity = std::max(g.peak_velocity, std::abs(qd[j]) / l.velocity);
        g.stretch = std::max({g.stretch, std::abs(qd[j]) / l.velocity,
                              std::sqrt(std::abs(qdd[j]) / l.acceleration)});
        g.position = g.position || q[j] < l.lower || q[j] > l.upper;
      }
    }
  }
  return g;
}

/// Why `tr` cannot be executed (empty if it can): the limits on the dense grid, the nominal
/// currents and torques, collisions along its path, and the RK4 run (`run` receives it).
/// `stretch` receives the time scaling that would bring the velocities and accelerations
/// within their limits (1 if they are). `no_stop` false accepts stops (a braking).
std::string rejectReason(const EdgeSimulator& sim, const CollisionChecker& checker,
                         const SmoothTrajectory& tr, const TrajectoryOptions& o, EdgeWorkspace& ws,
                         EdgeResult& run, double& peak_velocity, double& stretch, double time_cap,
                         bool no_stop = true) {
  const Grid g = grid(sim.model(), tr, o.check_samples);
  peak_velocity = g.peak_velocity;
  stretch = g.stretch;
  if (g.position) return "joint limit";
  if (tr.duration() > time_cap * (1.0 + 1e-9)) return "longer than rest-to-rest";
  if (g.stretch > 1.0 + 1e-9) return "velocity or acceleration limit";
  if (no_stop && std::isfinite(g.slowest) && g.slowest < o.min_speed_fraction * g.peak_speed)
    return "stops";
  const NominalEnergy nominal = sim.nominalEnergy(ws, tr);
  if (!nominal.ok()) return toString(nominal.status);
  if (!trajectoryIsValid(checker, tr, o.resolution)) return "collision";
  run = sim.simulate(ws, tr);
  if (!run.ok()) return std::string("RK4: ") + toString(run.status);
  if (run.saturated) return "voltage limit";
  return {};
}

}  // namespace

const char* toString(TrajectoryStatus s) {
  switch (s) {
    case TrajectoryStatus::Smooth:
      return "smooth";
    case TrajectoryStatus::RestToRest:
      return "rest_to_rest";
    case TrajectoryStatus::Braking:
      return "braking";
    case TrajectoryStatus::Unsafe:
      return "unsafe";
    case TrajectoryStatus::Continuing:
      return "continuing";
  }
  return "?";
}

bool trajectoryIsValid(const CollisionChecker& checker, const SmoothTrajectory& tr,
                       double resolution, double* first_hit) {
  if (!(std::isfinite(resolution) && resolution > 0.0))
    throw Error("trajectoryIsValid: resolution must be finite and > 0");
  checkSize(checker.model(), tr.dof(), "trajectoryIsValid: the trajectory");
  CollisionWorkspace ws(checker);
  const int n = tr.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k < tr.segments(); ++k) {
    const double t0 = tr.times()[static_cast<size_t>(k)];
    const double h = tr.times()[static_cast<size_t>(k) + 1] - t0;
    double vmax = 0.0;
    for (int j = 0; j < n; ++j) vmax = std::max(vmax, tr.velocityBound(k, j));
    const double steps = std::ceil(h * vmax / resolution - 1e-12);
    if (!(steps <= CollisionChecker::kMaxCheckSegments))
      throw Error("trajectoryIsValid: a segment needs more than 10^7 check points");
    const int count = std::max(1, static_cast<int>(steps));
    for (int i = k == 0 ? 0 : 1; i <= count; ++i) {
      const double t = t0 + h * i / count;
      tr.sample(t, q, qd, qdd);
      if (!checker.isValid(ws, q)) {
        if (first_hit) *first_hit = t;
        return false;
      }
    }
  }
  return true;
}

namespace {

void validate(const TrajectoryOptions& o) {
  if (!(std::isfinite(o.time_weight) && o.time_weight >= 0.0))
    throw Error("smoothRoute: time_weight must be finite and >= 0");
  if (!(o.limit_margin >= 0.0 && o.limit_margin < 0.5))
    throw Error("smoothRoute: limit_margin must be in [0, 0.5)");
  if (!(o.min_speed_fraction >= 0.0 && o.min_speed_fraction < 0.5))
    throw Error("smoothRoute: min_speed_fraction must be in [0, 0.5)");
  if (o.max_evaluations < 1 || o.check_samples < 1)
    throw Error("smoothRoute: max_evaluations and check_samples must be >= 1");
  if (!(std::isfinite(o.resolution) && o.resolution > 0.0))
    throw Error("smoothRoute: resolution must be finite and > 0");
}

void validate(const RobotModel& model, const Eigen::MatrixXd& route, const TrajectoryOptions& o) {
  if (route.rows() != model.dof() || route.cols() < 2)
    throw Error("smoothRoute: the route must be dof × m with m >= 2, got " +
                std::to_string(route.rows()) + " × " + std::to_string(route.cols()));
  if (!route.allFinite()) throw Error("smoothRoute: the route must be finite");
  validate(o);
}

void take(TrajectoryResult& out, SmoothTrajectory tr, const EdgeResult& run, double peak,
          TrajectoryStatus status, int waypoints) {
  out.trajectory = std::move(tr);
  out.status = status;
  out.energy = run.energy;
  out.joint_energy = run.joint_energy;
  out.duration = out.trajectory.duration();
  out.peak_velocity = peak;
  out.peak_current = run.peak_current;
  out.max_tracking_error = run.max_tracking_error;
  out.waypoints = waypoints;
}

/// The optimised trajectories through `route` (the shortcut one, then every waypoint; each
/// with the blend shrunk toward rest when it fails), from `start` (velocity and acceleration
/// of route.col(0)), until one passes every check and its objective is below `beat()` (asked
/// only then; of the optimiser's results for one set of waypoints, the lowest such). Returns
/// true and fills `out` with it; else `reason` says why the last one failed.
bool optimiseRoute(const EdgeSimulator& sim, const CollisionChecker& checker,
                   const Eigen::MatrixXd& route, const Eigen::VectorXd& v0,
                   const Eigen::VectorXd& a0, double time_cap, const std::function<double()>& beat,
                   const TrajectoryOptions& o, EdgeWorkspace& ws, TrajectoryResult& out,
                   std::string& reason) {
  const RobotModel& model = sim.model();
  const int n = model.dof();
  std::vector<Eigen::MatrixXd> attempts;
  auto pick = [&](const std::vector<int>& keep) {
    Eigen::MatrixXd w(n, static_cast<Eigen::Index>(keep.size()));
    for (size_t k = 0; k < keep.size(); ++k)
      w.col(static_cast<Eigen::Index>(k)) = route.col(keep[k]);
    return w;
  };
  std::vector<int> all(static_cast<size_t>(route.cols()));
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  if (o.shortcut) {
    const std::vector<int> keep = shortcut(checker, route, o.resolution);
    if (keep != all) attempts.push_back(pick(keep));
  }
  attempts.push_back(route);
  if (v0.lpNorm<Eigen::Infinity>() > 0.0 || a0.lpNorm<Eigen::Infinity>() > 0.0) {
    // From a moving state the momentum carries the arm off the route's first edge: waypoints
    // along that edge hold the turn close to it.
    constexpr int kPieces = 4;
    Eigen::MatrixXd w(n, route.cols() + kPieces - 1);
    w.col(0) = route.col(0);
    for (int i = 1; i < kPieces; ++i)
      w.col(i) = route.col(0) + (route.col(1) - route.col(0)) * (static_cast<double>(i) / kPieces);
    w.rightCols(route.cols() - 1) = route.rightCols(route.cols() - 1);
    attempts.push_back(std::move(w));
  }
  for (const Eigen::MatrixXd& w : attempts) {
    detail::BlendProblem p(sim, o, w, time_cap, v0, a0);
    // Each of the optimiser's results with its blend at full scale, else shrunk toward rest:
    // the first scale that passes every check and saves on the rest-to-rest chain; the best
    // of the results so found is taken.
    std::optional<SmoothTrajectory> best;
    EdgeResult best_run;
    double best_peak = 0.0, best_objective = kInf;
    for (const std::vector<double>& x : p.optimise()) {
      auto build = [&](double velocity_scale, double time_scale) {
        return p.build(x, velocity_scale, time_scale);
      };
      for (const double scale : {1.0, 0.5, 0.25}) {
        SmoothTrajectory tr = build(scale, 1.0);
        EdgeResult run;
        double peak = 0.0, stretch = 1.0;
        std::string why = rejectReason(sim, checker, tr, o, ws, run, peak, stretch, time_cap);
        if (!p.moving() && stretch > 1.0 + 1e-9 && stretch * 1.005 * tr.duration() <= time_cap) {
          // Slower along the same path: velocities scale with 1/s, accelerations with 1/s².
          tr = build(scale, stretch * 1.005);  // 0.5 % below the limits found on the grid
          why = rejectReason(sim, checker, tr, o, ws, run, peak, stretch, time_cap);
        } else if (!p.moving() && tr.duration() > time_cap) {
          // The optimiser's point can overrun the time cap a little: faster along the same path.
          tr = build(scale, time_cap / tr.duration() * (1.0 - 1e-9));
          why = rejectReason(sim, checker, tr, o, ws, run, peak, stretch, time_cap);
        }
        if (!why.empty()) {
          reason = why;
          continue;
        }
        const double objective = run.energy + o.time_weight * tr.duration();
        if (!(objective < beat())) {
          reason = "no saving";
          continue;
        }
        if (objective < best_objective)
          best = std::move(tr), best_run = run, best_peak = peak, best_objective = objective;
        break;
      }
    }
    out.evaluations += p.evaluations();
    if (best) {
      take(out, std::move(*best), best_run, best_peak, TrajectoryStatus::Smooth,
           static_cast<int>(w.cols()));
      out.reason.clear();
      return true;
    }
  }
  return false;
}

}  // namespace

TrajectoryResult smoothRoute(const EdgeSimulator& sim, const CollisionChecker& checker,
                             const Eigen::MatrixXd& route, const TrajectoryOptions& o) {
  const RobotModel& model = sim.model();
  validate(model, route, o);
  EdgeWorkspace ws(sim), ws_chain(sim);
  // The baseline: the route's rest-to-rest chain, simulated as one reference while the
  // optimiser runs.
  const SmoothTrajectory chain =
      SmoothTrajectory::restToRest(model, route, sim.controller().min_duration);
  EdgeResult base;
  Background baseline([&] { base = sim.simulate(ws_chain, chain); });
  TrajectoryResult rest;
  std::optional<double> beat;  // the chain's objective, once its run is joined
  auto restToRest = [&] {
    if (!beat) {
      baseline.join();
      rest.rest_to_rest_energy = base.ok() ? base.energy : kInf;
      rest.rest_to_rest_duration = chain.duration();
      take(rest, chain, base, grid(model, chain, o.check_samples).peak_velocity,
           TrajectoryStatus::RestToRest, static_cast<int>(route.cols()));
      rest.energy = rest.rest_to_rest_energy;
      beat = rest.objective(o.time_weight);
    }
    return *beat;
  };
  if (route.cols() == 2) {
    restToRest();
    rest.reason = "a single edge";
    return rest;
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.dof());
  std::string reason = "no saving";
  TrajectoryResult out;
  const bool smooth = optimiseRoute(sim, checker, route, zero, zero, chain.duration(), restToRest,
                                    o, ws, out, reason);
  restToRest();
  if (smooth) {
    out.rest_to_rest_energy = rest.rest_to_rest_energy;
    out.rest_to_rest_duration = rest.rest_to_rest_duration;
    return out;
  }
  rest.evaluations = out.evaluations;
  rest.reason = reason;
  return rest;
}

TrajectoryResult brakeToRest(const EdgeSimulator& sim, const CollisionChecker& checker,
                             const SmoothTrajectory& current, double t,
                             const TrajectoryOptions& o) {
  const RobotModel& model = sim.model();
  const int n = model.dof();
  checkSize(model, current.dof(), "brakeToRest: the current trajectory");
  validate(o);
  if (!(t >= 0.0 && t < current.duration()))
    throw Error("brakeToRest: t must be in [0, duration) of the current trajectory");
  EdgeWorkspace ws(sim);
  TrajectoryResult out;
  out.rest_to_rest_energy = std::numeric_limits<double>::quiet_NaN();
  out.rest_to_rest_duration = std::numeric_limits<double>::quiet_NaN();
  const SmoothTrajectory rest = current.tail(t);
  // Path-following braking: q(τ) = p(σ(τ)) with σ̇ = 1 − 3u² + 2u³ (u = τ/T_b) falling from
  // 1 to 0 with σ̈ = 0 at both ends, so the motion leaves the current state C² and stays on
  // the current path. It is stored as quintic pieces through exact knots of that motion and
  // checked as it is stored. The shortest T_b whose motion keeps every limit is taken; if
  // braking needs longer than the rest of the path, the rest of the path is the braking.
  constexpr int kKnots = 8;
  Eigen::VectorXd q(n), qd(n), qdd(n), p1(n), p2(n);
  std::string reason = "the rest of the current motion";
  for (double Tb = 0.05; 0.5 * Tb < rest.duration(); Tb *= 1.25) {
    Eigen::MatrixXd Q(n, kKnots + 1), Qd(n, kKnots + 1), Qdd(n, kKnots + 1);
    std::vector<double> times;
    for (int i = 0; i <= kKnots; ++i) {
      const double u = static_cast<double>(i) / kKnots;
      const double sigma = Tb * (u - u * u * u + 0.5 * u * u * u * u);
      const double sd = 1.0 - 3.0 * u * u + 2.0 * u * u * u, sdd = (-6.0 * u + 6.0 * u * u) / Tb;
      rest.sample(sigma, q, p1, p2);
      Q.col(i) = q;
      Qd.col(i) = p1 * sd;
      Qdd.col(i) = p2 * sd * sd + p1 * sdd;
      times.push_back(u * Tb);
    }
    Qd.col(kKnots).setZero(), Qdd.col(kKnots).setZero();
    SmoothTrajectory brake(Q, Qd, Qdd, std::move(times));
    EdgeResult run;
    double peak = 0.0, stretch = 1.0;
    const std::string why =
        rejectReason(sim, checker, brake, o, ws, run, peak, stretch, kInf, false);
    if (why.empty()) {
      take(out, std::move(brake), run, peak, TrajectoryStatus::Braking, kKnots + 1);
      return out;
    }
    if (why == "collision") {  // a longer braking runs farther along the path
      reason = "braking collides";
      break;
    }
  }
  EdgeResult run;
  double peak = 0.0, stretch = 1.0;
  const std::string why = rejectReason(sim, checker, rest, o, ws, run, peak, stretch, kInf, false);
  take(out, rest, run, peak, why.empty() ? TrajectoryStatus::Braking : TrajectoryStatus::Unsafe,
       rest.segments() + 1);
  out.reason = why.empty() ? reason : "braking: " + why;
  if (!why.empty() && !run.ok()) out.energy = std::numeric_limits<double>::quiet_NaN();
  return out;
}

TrajectoryResult smoothRouteFrom(const EdgeSimulator& sim, const CollisionChecker& checker,
                                 const SmoothTrajectory& current, double t,
                                 const Eigen::MatrixXd& route, const TrajectoryOptions& o) {
  const RobotModel& model = sim.model();
  validate(model, route, o);
  checkSize(model, current.dof(), "smoothRouteFrom: the current trajectory");
  if (!(t >= 0.0 && t < current.duration()))
    throw Error("smoothRouteFrom: t must be in [0, duration) of the current trajectory");
  const int n = model.dof();
  Eigen::VectorXd q(n), v0(n), a0(n);
  current.sample(t, q, v0, a0);
  if ((route.col(0) - q).lpNorm<Eigen::Infinity>() > 1e-9)
    throw Error("smoothRouteFrom: the route must start at the current trajectory's q(t)");
  EdgeWorkspace ws(sim);
  TrajectoryResult out;
  out.rest_to_rest_energy = std::numeric_limits<double>::quiet_NaN();
  out.rest_to_rest_duration = std::numeric_limits<double>::quiet_NaN();
  // The time cap: the route's rest-to-rest chain, as if the arm stood at q(t), and the time to
  // stop and turn from q̇(t) twice over (the first segment may take it: BlendProblem::start).
  const double cap =
      SmoothTrajectory::restToRest(model, route, sim.controller().min_duration).duration() +
      4.0 * detail::stoppingTime(model, v0);
  std::string reason;
  if (optimiseRoute(
          sim, checker, route, v0, a0, cap, [] { return kInf; }, o, ws, out, reason))
    return out;
  const int evaluations = out.evaluations;
  out = continueOrBrake(sim, checker, current, t, route.col(route.cols() - 1), o);
  out.evaluations = evaluations;
  out.reason = "cannot join the route smoothly (" + reason + "); " + out.reason;
  return out;
}

TrajectoryResult continueOrBrake(const EdgeSimulator& sim, const CollisionChecker& checker,
                                 const SmoothTrajectory& current, double t,
                                 const Eigen::Ref<const Eigen::VectorXd>& goal,
                                 const TrajectoryOptions& o) {
  const RobotModel& model = sim.model();
  const int n = model.dof();
  checkSize(model, current.dof(), "continueOrBrake: the current trajectory");
  checkSize(model, static_cast<int>(goal.size()), "continueOrBrake: the goal");
  validate(o);
  if (!(t >= 0.0 && t < current.duration()))
    throw Error("continueOrBrake: t must be in [0, duration) of the current trajectory");
  const SmoothTrajectory rest = current.tail(t);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  rest.sample(rest.duration(), q, qd, qdd);
  std::string why = "it does not end at the goal";
  if ((q - goal).lpNorm<Eigen::Infinity>() <= 1e-9) {
    EdgeWorkspace ws(sim);
    EdgeResult run;
    double peak = 0.0, stretch = 1.0;
    // Its stops were accepted when it was planned; here only the checks of the world as it is.
    why = rejectReason(sim, checker, rest, o, ws, run, peak, stretch, kInf, false);
    if (why.empty()) {
      TrajectoryResult out;
      out.rest_to_rest_energy = std::numeric_limits<double>::quiet_NaN();
      out.rest_to_rest_duration = std::numeric_limits<double>::quiet_NaN();
      take(out, rest, run, peak, TrajectoryStatus::Continuing, rest.segments() + 1);
      out.reason = "the current motion continues";
      return out;
    }
  }
  TrajectoryResult out = brakeToRest(sim, checker, current, t, o);
  out.reason = "the current motion cannot continue (" + why + ")" +
               (out.reason.empty() ? "" : "; ") + out.reason;
  return out;
}

}  // namespace armplan
