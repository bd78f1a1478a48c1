// The rest-to-rest run loop of a scenario: plan, follow the path edge by edge, fire events (path
// index, time, sensing), update the world, replan from the node the arm is at, and record it
// all; and the steps it shares with the smooth loop (smooth_run.cpp).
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
#include "run_steps.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

namespace detail {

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

PlanResult beginRun(const Setup& setup, MotionPlanner& planner, RunResult& out) {
  const Roadmap& rm = planner.roadmap();
  const int n = planner.model().dof();
  out.worlds.push_back(planner.world());
  out.world_times.push_back(0.0);
  PlanResult res = planner.plan();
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
  return res;
}

void fireEvents(const Scenario& s, MotionPlanner& planner, const std::vector<size_t>& now,
                std::vector<char>& fired, ReplanRecord& rec, RunResult& out) {
  for (size_t i : now) {
    const Event& ev = s.events[i];
    fired[i] = 1;
    out.fired.push_back(ev.name);
    rec.events.push_back(ev.name);
    rec.trigger += (rec.trigger.empty() ? "" : "; ") + triggerText(ev.trigger);
    WorldUpdate u;
    try {
      u = applyEvent(planner, ev.effect);
    } catch (const Error& e) {
      throw Error(ev.location + ": " + ev.name + ": " + e.what());
    }
    rec.affected_edges += static_cast<int>(u.cost_changed.size());
    rec.update_seconds += u.seconds;
    out.worlds.push_back(planner.world());
    out.world_times.push_back(rec.motion_time);
  }
}

CollisionChecker sensingChecker(const Scenario& s, const MotionPlanner& planner, size_t i) {
  World single;
  single.obstacles.push_back({s.events[i].name, eventShape(planner.world(), s.events[i].effect)});
  CheckerOptions o;
  o.refuse_base_overlap = false;  // a hazard zone may cover the base
  return CollisionChecker(planner.model(), single, o);
}

size_t lastSampleAt(const EdgeTrace& trace, double t) {
  size_t k = trace.samples();
  while (k > 1 && trace.t[k - 1] > t + 1e-12) --k;
  return k - 1;
}

}  // namespace detail

namespace {

/// Follows the plan edge by edge, firing events and replanning: the route as executed.
RunResult followRoute(const Scenario& s, const Setup& setup, PlannerKind kind) {
  RunResult out;
  out.planner = kind;
  const std::unique_ptr<MotionPlanner> planner = makeMotionPlanner(s, setup, kind);
  const Roadmap& rm = planner->roadmap();
  const int n = planner->model().dof();
  const PlanResult res = detail::beginRun(setup, *planner, out);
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
        fire =
            detail::sensedDistance(detail::sensingChecker(s, *planner, i), rm.configs.col(current),
                                   rm.configs.col(next), resolution) <= tr.distance;
      }
      if (fire) now.push_back(i);
    }
    if (!now.empty()) {
      ReplanRecord rec;
      rec.at = current;
      rec.edges_traversed = traversed;
      rec.motion_time = t;
      detail::fireEvents(s, *planner, now, fired, rec, out);
      (void)planner->setStart(current);
      const PlanResult r = planner->plan();
      detail::takePlan(rec, r);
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

}  // namespace

RunResult execute(const Scenario& s, const Setup& setup, PlannerKind kind) {
  RunResult out = followRoute(s, setup, kind);
  out.rest_to_rest_energy = out.energy;
  out.rest_to_rest_duration = out.duration;
  if (s.trajectory.mode == TrajectoryMode::Smooth && setup.sim && out.roadmap.has_energy &&
      !out.executed.empty()) {
    // The same scenario followed smoothly, the rest-to-rest run its baseline.
    RunResult smooth = detail::followSmooth(s, setup, kind);
    smooth.rest_to_rest_energy = out.energy;
    smooth.rest_to_rest_duration = out.duration;
    return smooth;
  }
  return out;
}

}  // namespace armplan
