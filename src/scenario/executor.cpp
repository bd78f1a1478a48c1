// The run loop of a scenario: plan, follow the path edge by edge, fire events (path index,
// time, sensing), update the world, replan from where the arm is, and record it all.
#include "armplan/scenario/executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <utility>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/inverse_kinematics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/search/heuristics.hpp"
#include "armplan/sim/edge_batch.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string triggerText(const EventTrigger& t) {
  std::ostringstream os;
  switch (t.kind) {
    case EventTrigger::Kind::PathIndex:
      os << "path index " << t.path_index;
      break;
    case EventTrigger::Kind::Time:
      os << "time " << t.time << " s";
      break;
    case EventTrigger::Kind::Distance:
      os << "within " << t.distance << " m";
      break;
  }
  return os.str();
}

/// Lower bound on the smallest distance between the arm and a shape along the whole segment
/// q0 → q1 [m]: the distance at check points `resolution` apart, less half the arm's motion
/// bound between two of them (every configuration in between is that close to one of them), so
/// a thin shape between check points is sensed too.
double sensedDistance(const CollisionChecker& single, const Eigen::VectorXd& q0,
                      const Eigen::VectorXd& q1, double resolution) {
  CollisionWorkspace ws(single);
  const Eigen::VectorXd dq = q1 - q0;
  const int steps = CollisionChecker::checkSegments(dq, resolution);
  const double half_step = 0.5 * single.motionBound(dq / steps);
  double best = kInf;
  for (int k = 0; k <= steps; ++k) {
    best = std::min(best, single.clearance(ws, q0 + dq * (static_cast<double>(k) / steps)));
    if (best <= half_step) return 0.0;
  }
  return best - half_step;
}

}  // namespace

namespace {

/// Follows the plan edge by edge, firing events and replanning: the route as executed.
RunResult followRoute(const Scenario& s, const Setup& setup, PlannerKind kind) {
  RunResult out;
  out.planner = kind;
  const std::unique_ptr<MotionPlanner> planner = makeMotionPlanner(s, setup, kind);
  const Roadmap& rm = planner->roadmap();
  const RobotModel& model = planner->model();
  const int n = model.dof();
  out.worlds.push_back(planner->world());
  PlanResult res = planner->plan();
  out.initial_stats = res.stats;
  out.initial_cost = res.cost;
  out.status = res.status;
  out.initial_path = res.path;
  out.joint_energy = Eigen::VectorXd::Zero(n);
  if (setup.sim && rm.has_energy) {
    EdgeWorkspace ws(*setup.sim);
    out.energize_energy =
        setup.sim->energizeEnergy(ws, rm.configs.col(setup.start), &out.joint_energy);
    out.energy = out.energize_energy;
  }

  // Length-optimal path on the same roadmap and world, for the energy comparison.
  {
    std::vector<double> len(static_cast<size_t>(rm.numEdges()));
    for (EdgeId e = 0; e < rm.numEdges(); ++e) {
      const auto i = static_cast<size_t>(e);
      const bool usable = std::isfinite(rm.cost[i]);
      len[i] = usable ? rm.length[i] : kInf;
    }
    auto shortest = makePlanner(PlannerKind::AStar, rm.graph, len, setup.start, setup.goal,
                                euclideanHeuristic(rm.configs, 1.0));
    const PlanResult sp = shortest->plan();
    out.shortest_path = sp.path;
    out.shortest_length = rm.pathLength(sp.path);
    auto pathEnergy = [&](const std::vector<NodeId>& path) {
      if (!rm.has_energy) return std::numeric_limits<double>::quiet_NaN();
      double e = out.energize_energy;
      for (size_t k = 1; k < path.size(); ++k)
        e += rm.energy[static_cast<size_t>(rm.findEdge(path[k - 1], path[k]))];
      return e;
    };
    out.shortest_energy =
        sp.found() ? pathEnergy(sp.path) : std::numeric_limits<double>::quiet_NaN();
    out.initial_energy =
        res.found() ? pathEnergy(res.path) : std::numeric_limits<double>::quiet_NaN();
  }
  double t = 0.0;  // arm time [s]
  // The run as executed up to now: a run that ends without a path reports the motion it made.
  auto finish = [&](PlanStatus status) {
    out.status = status;
    out.duration = t;
    out.roadmap = rm;
    out.lazily_simulated = planner->lazilySimulatedEdges();
    out.lazy_worst_difference = planner->lazyWorstDifference();
    out.lazy_suboptimality_bound = planner->lazySuboptimalityBound();
    return std::move(out);
  };
  if (!res.found()) return finish(res.status);

  const double resolution = setup.prm.resolution;
  std::vector<char> fired(s.events.size(), 0);
  std::vector<NodeId> path = res.path;
  size_t pos = 0;
  NodeId current = setup.start;
  out.executed_path.push_back(current);
  int traversed = 0;

  while (current != setup.goal) {
    const NodeId next = path[pos + 1];
    // Events whose trigger holds at this node (or, for sensing, along the next edge).
    std::vector<size_t> now;
    for (size_t i = 0; i < s.events.size(); ++i) {
      if (fired[i]) continue;
      const EventTrigger& tr = s.events[i].trigger;
      bool fire = false;
      if (tr.kind == EventTrigger::Kind::PathIndex)
        fire = traversed >= tr.path_index;
      else if (tr.kind == EventTrigger::Kind::Time)
        fire = t >= tr.time;
      else {
        World single;
        single.obstacles.push_back(
            {s.events[i].name, eventShape(planner->world(), s.events[i].effect)});
        const CollisionChecker sense(model, single);
        fire = sensedDistance(sense, rm.configs.col(current), rm.configs.col(next), resolution) <=
               tr.distance;
      }
      if (fire) now.push_back(i);
    }
    if (!now.empty()) {
      ReplanRecord rec;
      rec.at = current;
      rec.edges_traversed = traversed;
      rec.motion_time = t;
      for (size_t i : now) {
        const Event& ev = s.events[i];
        fired[i] = 1;
        out.fired.push_back(ev.name);
        rec.events.push_back(ev.name);
        rec.trigger += (rec.trigger.empty() ? "" : "; ") + triggerText(ev.trigger);
        WorldUpdate u;
        try {
          u = applyEvent(*planner, ev.effect);
        } catch (const Error& e) {
          throw Error(ev.location + ": " + ev.name + ": " + e.what());
        }
        rec.affected_edges += static_cast<int>(u.cost_changed.size());
        rec.update_seconds += u.seconds;
        out.worlds.push_back(planner->world());
      }
      (void)planner->setStart(current);
      const PlanResult r = planner->plan();
      rec.stats = r.stats;
      rec.status = r.status;
      rec.path = r.path;
      rec.cost = r.cost;
      out.replans.push_back(rec);
      if (!r.found()) return finish(PlanStatus::NoPath);  // the motion so far, to here
      path = r.path;
      pos = 0;
      continue;  // re-evaluate triggers for the new next edge
    }
    const EdgeId e = rm.findEdge(current, next);
    const auto ei = static_cast<size_t>(e);
    out.executed.push_back({e, current, next, t, static_cast<int>(out.worlds.size()) - 1,
                            rm.has_energy ? rm.energy[ei] : 0.0});
    t += rm.duration[ei] + rm.settle[ei];
    out.cost += rm.cost[ei];
    out.length += rm.length[ei];
    if (rm.has_energy) {
      out.energy += rm.energy[ei];
      for (int j = 0; j < n; ++j)
        out.joint_energy[j] +=
            rm.joint_energy[ei * static_cast<size_t>(n) + static_cast<size_t>(j)];
    }
    ++traversed;
    current = next;
    ++pos;
    out.executed_path.push_back(current);
  }
  return finish(out.executed.empty() ? PlanStatus::StartIsGoal : PlanStatus::Found);
}

/// The time [s] and cumulative energy [J] at which the traced motion passes closest to each
/// configuration of `nodes` in turn (searched forward from the previous one).
void passages(const EdgeTrace& trace, const Eigen::MatrixXd& nodes, std::vector<double>& time,
              std::vector<double>& energy) {
  const int n = trace.dof;
  size_t from = 0;
  time.clear();
  energy.clear();
  for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
    size_t best = from;
    double best_d = kInf;
    for (size_t i = from; i < trace.samples(); ++i) {
      double d = 0.0;
      for (int j = 0; j < n; ++j) {
        const double e = trace.q[i * static_cast<size_t>(n) + static_cast<size_t>(j)] - nodes(j, k);
        d += e * e;
      }
      if (d < best_d) best_d = d, best = i;
    }
    double e = 0.0;
    for (int j = 0; j < n; ++j)
      e += trace.energy[best * static_cast<size_t>(n) + static_cast<size_t>(j)];
    time.push_back(trace.t[best]);
    energy.push_back(e);
    from = best;
  }
}

/// Smooth mode: each leg of the executed route (the edges between the start, the nodes where an
/// event stopped the arm, and the end) through the trajectory stage in the world of that leg,
/// kept where it beats the leg's edges; the run's times and energies follow the motion.
void smoothLegs(const Scenario& s, const Setup& setup, RunResult& out) {
  const EdgeSimulator& sim = *setup.sim;
  const Roadmap& rm = out.roadmap;
  const int n = rm.dof;
  TrajectoryOptions o;
  o.time_weight = s.trajectory.time_weight;
  o.resolution = setup.prm.resolution;
  EdgeWorkspace ws(sim);
  EdgeTrace trace;
  std::vector<double> times, energies;
  // Energizing the motors at the start, then the legs.
  Eigen::VectorXd joint;
  double energy = sim.energizeEnergy(ws, rm.configs.col(out.executed.front().from), &joint);
  double t = 0.0;
  for (size_t first = 0; first < out.executed.size();) {
    size_t last = first + 1;
    while (last < out.executed.size() &&
           out.executed[last].world_version == out.executed[first].world_version)
      ++last;
    ExecutedLeg leg;
    leg.first = first;
    leg.last = last;
    leg.start_time = t;
    Eigen::MatrixXd route(n, static_cast<Eigen::Index>(last - first + 1));
    for (size_t k = first; k < last; ++k) {
      const ExecutedEdge& ex = out.executed[k];
      route.col(static_cast<Eigen::Index>(k - first)) = rm.configs.col(ex.from);
      leg.rest_to_rest_energy += ex.energy;
      const auto i = static_cast<size_t>(ex.edge);
      leg.rest_to_rest_duration += rm.duration[i] + rm.settle[i];
    }
    route.col(route.cols() - 1) = rm.configs.col(out.executed[last - 1].to);
    const auto checker = makeRoadmapChecker(
        CollisionChecker(*setup.model,
                         out.worlds[static_cast<size_t>(out.executed[first].world_version)],
                         s.collision),
        setup.prm);
    leg.motion = smoothRoute(sim, *checker, route, o);
    const bool smooth = leg.motion.status == TrajectoryStatus::Smooth &&
                        leg.motion.objective(o.time_weight) <
                            leg.rest_to_rest_energy + o.time_weight * leg.rest_to_rest_duration;
    if (smooth) {
      (void)sim.simulate(ws, leg.motion.trajectory, &trace);
      passages(trace, route, times, energies);
      for (size_t k = first; k < last; ++k) {
        ExecutedEdge& ex = out.executed[k];
        ex.start_time = t + times[k - first];
        ex.energy = energies[k - first + 1] - energies[k - first];
      }
      t += leg.motion.duration;
      energy += leg.motion.energy;
      joint += leg.motion.joint_energy;
    } else {
      if (leg.motion.status == TrajectoryStatus::Smooth)
        leg.motion.reason = "no saving over the edges";
      leg.motion.status = TrajectoryStatus::RestToRest;
      for (size_t k = first; k < last; ++k) {
        ExecutedEdge& ex = out.executed[k];
        const auto i = static_cast<size_t>(ex.edge);
        ex.start_time = t;
        t += rm.duration[i] + rm.settle[i];
        energy += ex.energy;
        for (int j = 0; j < n; ++j)
          joint[j] += rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)];
      }
    }
    out.legs.push_back(std::move(leg));
    first = last;
  }
  out.energy = energy;
  out.joint_energy = joint;
  out.duration = t;
  // Events stop the arm between legs: each replan happened where a leg ends, on this timeline.
  for (ReplanRecord& rec : out.replans) {
    const auto at = static_cast<size_t>(rec.edges_traversed);
    rec.motion_time = t;
    for (const ExecutedLeg& leg : out.legs)
      if (leg.first == at) rec.motion_time = leg.start_time;
  }
}

}  // namespace

RunResult execute(const Scenario& s, const Setup& setup, PlannerKind kind) {
  RunResult out = followRoute(s, setup, kind);
  out.rest_to_rest_energy = out.energy;
  out.rest_to_rest_duration = out.duration;
  if (s.trajectory.mode == TrajectoryMode::Smooth && setup.sim && out.roadmap.has_energy &&
      !out.executed.empty()) {
    out.mode = TrajectoryMode::Smooth;
    smoothLegs(s, setup, out);
  }
  return out;
}

}  // namespace armplan
