// The smooth run loop of a scenario: plan, follow the trajectory stage's motion, fire events
// where they happen along it (the node passed, the time, the sensed distance), update the world
// and replan from the arm's moving state (MotionPlanner::replanFrom), braking to rest where no
// new motion joins smoothly; record the legs, the nodes passed and the energies.
#include <algorithm>
#include <cmath>
#include <limits>

#include "armplan/error.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"
#include "run_steps.hpp"

namespace armplan::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The first time [s] along `tr` at which the arm is within `distance` of the single obstacle
/// of `single` (a lower bound at check points no joint moves more than `resolution` apart, less
/// half the arm's motion between two of them), or +inf.
double sensedAlong(const CollisionChecker& single, const SmoothTrajectory& tr, double resolution,
                   double distance) {
  CollisionWorkspace ws(single);
  const int n = tr.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n), step(n);
  for (int k = 0; k < tr.segments(); ++k) {
    const double t0 = tr.times()[static_cast<size_t>(k)];
    const double h = tr.times()[static_cast<size_t>(k) + 1] - t0;
    double vmax = 0.0;
    for (int j = 0; j < n; ++j) vmax = std::max(vmax, tr.velocityBound(k, j));
    const int count = std::max(
        1, static_cast<int>(std::min(std::ceil(h * vmax / resolution - 1e-12),
                                     static_cast<double>(CollisionChecker::kMaxCheckSegments))));
    for (int j = 0; j < n; ++j) step[j] = tr.velocityBound(k, j) * h / count;
    const double half_step = 0.5 * single.motionBound(step);
    for (int i = k == 0 ? 0 : 1; i <= count; ++i) {
      const double t = t0 + h * i / count;
      tr.sample(t, q, qd, qdd);
      if (single.clearance(ws, q) - half_step <= distance) return t;
    }
  }
  return kInf;
}

/// When the motion `tr` passes each node of its route (dof × m) [s]: a waypoint it kept at its
/// knot time; a node a shortcut dropped at the time interpolated by the route's joint-space
/// length between the kept ones around it.
std::vector<double> passageTimes(const SmoothTrajectory& tr, const Eigen::MatrixXd& route) {
  const Eigen::Index m = route.cols();
  const Eigen::MatrixXd& w = tr.waypoints();
  std::vector<double> length(static_cast<size_t>(m), 0.0), time(static_cast<size_t>(m), -1.0);
  for (Eigen::Index k = 1; k < m; ++k)
    length[static_cast<size_t>(k)] =
        length[static_cast<size_t>(k) - 1] + (route.col(k) - route.col(k - 1)).norm();
  Eigen::Index knot = 0;
  for (Eigen::Index k = 0; k < m; ++k)
    for (Eigen::Index i = knot; i < w.cols(); ++i)
      if ((w.col(i) - route.col(k)).lpNorm<Eigen::Infinity>() <= 1e-12) {
        time[static_cast<size_t>(k)] = tr.times()[static_cast<size_t>(i)];
        knot = i + 1;
        break;
      }
  time.front() = 0.0;
  time.back() = tr.duration();
  for (size_t k = 1, a = 0; k + 1 < time.size(); ++k) {
    if (time[k] >= 0.0) {
      a = k;
      continue;
    }
    size_t b = k + 1;
    while (time[b] < 0.0) ++b;
    const double span = length[b] - length[a];
    const double u = span > 0.0 ? (length[k] - length[a]) / span : 0.0;
    time[k] = time[a] + u * (time[b] - time[a]);
  }
  return time;
}

}  // namespace

RunResult followSmooth(const Scenario& s, const Setup& setup, PlannerKind kind) {
  RunResult out;
  out.planner = kind;
  out.mode = TrajectoryMode::Smooth;
  const std::unique_ptr<MotionPlanner> planner = makeMotionPlanner(s, setup, kind);
  const EdgeSimulator& sim = *setup.sim;
  const int n = planner->model().dof();
  PlanResult res = beginRun(setup, *planner, out);
  double t = 0.0;  // arm time [s]
  auto finish = [&](PlanStatus status) {
    out.status = status;
    out.duration = t;
    out.roadmap = planner->roadmap();
    out.lazily_simulated = planner->lazilySimulatedEdges();
    out.lazy_worst_difference = planner->lazyWorstDifference();
    out.lazy_suboptimality_bound = planner->lazySuboptimalityBound();
    return std::move(out);
  };
  if (!res.found()) return finish(res.status);

  TrajectoryOptions o;
  o.time_weight = s.trajectory.time_weight;
  o.resolution = setup.prm.resolution;
  EdgeWorkspace ws(sim);
  EdgeTrace trace;
  std::vector<char> fired(s.events.size(), 0);
  int traversed = 0;                // route edges passed, over all legs
  NodeId last = setup.start;        // the last roadmap node passed
  double last_time = 0.0;           // when [s]
  double last_energy = out.energy;  // the run's energy then [J]
  out.executed_path.push_back(last);
  TrajectoryResult motion = planner->smoothTrajectory(res.path, o);
  std::vector<NodeId> path = res.path;  // the leg's route (its first node may be attached)
  bool at_rest = true;                  // the leg starts at rest

  // What the roadmap says of the route's edges (k − 1 → k) before events change it: the edge,
  // or -1 for the motion that joined the route while moving; its cost, length, energy, time.
  struct Edge {
    EdgeId id = -1;
    double cost = 0.0, length = 0.0, energy = 0.0, duration = 0.0;
  };
  auto edges = [&](const std::vector<NodeId>& route) {
    const Roadmap& rm = planner->roadmap();
    std::vector<Edge> out_edges(route.size());
    for (size_t k = 1; k < route.size(); ++k) {
      Edge& e = out_edges[k];
      if (!(k > 1 || route[0] == last)) {
        e.length = (rm.configs.col(route[1]) - rm.configs.col(last)).norm();
        continue;
      }
      e.id = rm.findEdge(route[k - 1], route[k]);
      const auto i = static_cast<size_t>(e.id);
      e.cost = rm.cost[i];
      e.length = rm.length[i];
      e.energy = rm.energy[i];
      e.duration = rm.duration[i] + rm.settle[i];
    }
    return out_edges;
  };
  // Records a leg: `m` (its RK4 run in `trace`) followed until `until` [s] (+inf: to rest,
  // settling included before the next leg unless it is the goal's) in world `version`, passing
  // the nodes of `route` at `pass` [s] along `route_edges`.
  auto record = [&](TrajectoryResult m, const std::vector<NodeId>& route,
                    const std::vector<double>& pass, const std::vector<Edge>& route_edges,
                    double until, int version, bool goal = false) {
    ExecutedLeg leg;
    leg.start_time = t;
    leg.first = out.executed.size();
    leg.world_version = version;
    for (size_t k = 1; k < route.size() && pass[k] <= until + 1e-12; ++k) {
      const Edge& e = route_edges[k];
      double energy = out.energy;
      const size_t sample = lastSampleAt(trace, pass[k]);
      for (int j = 0; j < n; ++j)
        energy += trace.energy[sample * static_cast<size_t>(n) + static_cast<size_t>(j)];
      out.executed.push_back({e.id, last, route[k], last_time, version, energy - last_energy});
      out.cost += e.cost;
      out.length += e.length;
      leg.rest_to_rest_energy += e.energy;
      leg.rest_to_rest_duration += e.duration;
      out.executed_path.push_back(route[k]);
      last = route[k];
      last_time = t + pass[k];
      last_energy = energy;
      ++traversed;
    }
    leg.last = out.executed.size();
    leg.followed = std::isfinite(until) ? until : m.duration;
    const size_t end = lastSampleAt(trace, until);
    for (int j = 0; j < n; ++j) {
      const double e = trace.energy[end * static_cast<size_t>(n) + static_cast<size_t>(j)];
      out.joint_energy[j] += e;
      leg.energy += e;
    }
    out.energy += leg.energy;
    t += std::isfinite(until) || goal ? leg.followed : std::max(leg.followed, trace.t.back());
    leg.motion = std::move(m);
    out.legs.push_back(std::move(leg));
  };
  auto current = [&] { return static_cast<int>(out.worlds.size()) - 1; };
  auto simulate = [&](const TrajectoryResult& m) {
    const EdgeResult run = sim.simulate(ws, m.trajectory, &trace);
    if (!run.ok())
      throw Error(std::string("the trajectory stage returned a motion RK4 refuses (") +
                  toString(run.status) + ")");
  };
  auto configs = [&](const std::vector<NodeId>& route) {
    Eigen::MatrixXd q(n, static_cast<Eigen::Index>(route.size()));
    for (size_t k = 0; k < route.size(); ++k)
      q.col(static_cast<Eigen::Index>(k)) = planner->roadmap().configs.col(route[k]);
    return q;
  };

  for (;;) {
    simulate(motion);
    const std::vector<double> pass_time = passageTimes(motion.trajectory, configs(path));
    const std::vector<Edge> path_edges = edges(path);
    // Events fire as the arm passes a node of its route, as in the rest-to-rest run: the first
    // node passed at or after the event's time; the node before the motion comes within the
    // sensing distance (so the arm replans an edge ahead); the node of its path index.
    auto nodeBefore = [&](double when) {
      double at = 0.0;
      for (const double p : pass_time)
        if (p <= when) at = p;
      return at;
    };
    double cut = kInf;
    std::vector<size_t> now;
    for (size_t i = 0; i < s.events.size(); ++i) {
      if (fired[i]) continue;
      const EventTrigger& tr = s.events[i].trigger;
      double at = kInf;
      if (tr.kind == EventTrigger::Kind::PathIndex) {
        const int need = tr.path_index - traversed;
        if (need <= 0)
          at = 0.0;
        else if (static_cast<size_t>(need) < path.size())
          at = pass_time[static_cast<size_t>(need)];
      } else if (tr.kind == EventTrigger::Kind::Time) {
        for (const double p : pass_time)
          if (t + p >= tr.time) {
            at = p;
            break;
          }
      } else {
        const double near = sensedAlong(sensingChecker(s, *planner, i), motion.trajectory,
                                        o.resolution, tr.distance);
        if (std::isfinite(near)) at = nodeBefore(near);
      }
      if (!(at < motion.duration)) continue;  // at the goal, at rest: nothing left to replan
      if (at < cut - 1e-12) {
        cut = at;
        now.assign(1, i);
      } else if (at <= cut + 1e-12) {
        now.push_back(i);
      }
    }
    if (now.empty()) {  // to the goal
      record(std::move(motion), path, pass_time, path_edges, kInf, current(), true);
      break;
    }
    // The node the arm passes when the events fire.
    size_t node = 0;
    while (node + 1 < pass_time.size() && pass_time[node + 1] <= cut + 1e-12) ++node;

    // The events fire while the arm moves: replan from its state there.
    ReplanRecord rec;
    rec.at = node > 0 ? path[node] : last;
    rec.edges_traversed = traversed + static_cast<int>(node);
    rec.motion_time = t + cut;
    const int version = current();  // the world it moved in
    double so_far = 0.0;            // the energy of this leg up to the events [J]
    {
      const size_t end = lastSampleAt(trace, cut);
      for (int j = 0; j < n; ++j)
        so_far += trace.energy[end * static_cast<size_t>(n) + static_cast<size_t>(j)];
    }
    fireEvents(s, *planner, now, fired, rec, out);
    // The alternative the rest-to-rest run takes: this leg smoothed to rest at the node (in the
    // world it moved in; a leg that began at rest), then a plan from there.
    TrajectoryResult stop;
    PlanResult from_node;
    TrajectoryResult after_stop;
    const std::vector<NodeId> prefix(path.begin(), path.begin() + static_cast<long>(node) + 1);
    const bool can_stop = at_rest && node > 0;
    double stop_energy = kInf;
    if (can_stop) {
      // The world it moved in, and what the sensing events firing now reveal was there all
      // along: the leg to the node keeps out of that too (the rest-to-rest run senses before
      // each edge, so it never enters it), or there is no stopping at the node.
      const World& moved_in = out.worlds[static_cast<size_t>(version)];
      World revealed;
      for (const size_t i : now) {
        const Event& ev = s.events[i];
        const EventEffect::Kind k = ev.effect.kind;
        if (ev.trigger.kind == EventTrigger::Kind::Distance &&
            (k == EventEffect::Kind::AddObstacle || k == EventEffect::Kind::MoveObstacle ||
             k == EventEffect::Kind::ResizeObstacle))
          revealed.obstacles.push_back({"sensed " + ev.name, eventShape(moved_in, ev.effect)});
      }
      World both = moved_in;
      both.obstacles.insert(both.obstacles.end(), revealed.obstacles.begin(),
                            revealed.obstacles.end());
      auto motionChecker = [&](const World& w) {
        const auto roadmap_checker =
            makeRoadmapChecker(CollisionChecker(*setup.model, w, s.collision), setup.prm);
        return makeMotionChecker(*setup.model, roadmap_checker->world(),
                                 roadmap_checker->options());
      };
      stop = smoothRoute(sim, *motionChecker(both), configs(prefix), o);
      // smoothRoute's fallback, the rest-to-rest chain, is the roadmap's edges, free in the world
      // they were planned in: checked here against what the sensing revealed.
      const bool clear = revealed.obstacles.empty() ||
                         trajectoryIsValid(*motionChecker(revealed), stop.trajectory, o.resolution);
      if (clear && planner->setStart(path[node])) from_node = planner->plan();
      if (from_node.found()) {
        after_stop = planner->smoothTrajectory(from_node.path, o);
        stop_energy = stop.energy + after_stop.energy;
      }
    }
    PlanResult plan;
    TrajectoryResult next = planner->replanFrom(motion.trajectory, cut, o, &plan);
    takePlan(rec, plan);
    rec.motion = next.status;
    rec.reason = next.reason;
    const bool continuing = next.status == TrajectoryStatus::Continuing;
    const bool smooth = next.status == TrajectoryStatus::Smooth || continuing;
    if (smooth && !(so_far + next.energy > stop_energy)) {
      if (continuing) {  // the arm keeps following its motion, uncut
        // The record shows the route it keeps, from the node it passed, at its roadmap edges'
        // costs in the changed world (a join from a moving state has none), not the search's
        // path, which it does not take.
        rec.path.assign(path.begin() + static_cast<long>(node), path.end());
        rec.cost = 0.0;
        for (size_t k = node + 1; k < path_edges.size(); ++k)
          if (path_edges[k].id >= 0)
            rec.cost += planner->roadmap().cost[static_cast<size_t>(path_edges[k].id)];
        out.replans.push_back(rec);
        continue;
      }
      out.replans.push_back(rec);
      simulate(motion);
      record(std::move(motion), path, pass_time, path_edges, cut, version);
      motion = std::move(next);
      path = plan.path;
      at_rest = false;
      continue;
    }
    if (std::isfinite(stop_energy)) {
      simulate(stop);
      record(std::move(stop), prefix, passageTimes(stop.trajectory, configs(prefix)), path_edges,
             kInf, version);
      rec.motion = TrajectoryStatus::RestToRest;
      rec.reason = smooth ? "stopping at the node costs less than the motion from the moving state"
                          : "stopped at the node: " + next.reason;
      rec.motion_time = t;
      takePlan(rec, from_node);
      out.replans.push_back(rec);
      // The planner's start back at the node (replanFrom attached the moving state).
      if (!planner->setStart(path[node])) return finish(PlanStatus::NoPath);
      res = planner->plan();
      if (!res.found()) return finish(PlanStatus::NoPath);
      motion = std::move(after_stop);
      path = res.path;
      continue;
    }
    // Brake to rest along the current path, then plan from where the arm stops.
    out.replans.push_back(rec);
    simulate(motion);
    record(std::move(motion), path, pass_time, path_edges, cut, version);
    Eigen::VectorXd q(n), qd(n), qdd(n);
    next.trajectory.sample(next.trajectory.duration(), q, qd, qdd);
    const bool unsafe = next.status == TrajectoryStatus::Unsafe;
    simulate(next);
    record(std::move(next), {}, {}, {}, kInf, current());
    if (unsafe) return finish(PlanStatus::NoPath);
    ReplanRecord again;
    again.at = last;
    again.edges_traversed = traversed;
    again.motion_time = t;
    again.trigger = "at rest after braking";
    if (planner->setStart(q).status != AttachStatus::Attached) return finish(PlanStatus::NoPath);
    res = planner->plan();
    takePlan(again, res);
    out.replans.push_back(again);
    if (!res.found() || res.path.size() < 2) return finish(PlanStatus::NoPath);
    motion = planner->smoothTrajectory(res.path, o);
    path = res.path;
    at_rest = true;
  }
  return finish(PlanStatus::Found);
}

}  // namespace armplan::detail
