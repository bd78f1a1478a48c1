// armplan.MotionPlanner: build a roadmap, plan within a budget, update the world, attach start
// and goal configurations, read the path's edges, references and smooth trajectory as arrays.
// Long calls (construction, plans, world updates, attaches, the trajectory stage) release the GIL.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "bindings.hpp"
#include "robot.hpp"

namespace armplan::python {

namespace {

Eigen::VectorXd vectorOf(const InArray& a, int dof, const char* what) {
  requireShape(a, what, {dof});
  return Eigen::Map<const Eigen::VectorXd>(a.data(), dof);
}

SearchBudget budgetOf(std::int64_t max_expansions, std::optional<double> seconds) {
  SearchBudget b;
  b.max_expansions = max_expansions;
  if (seconds) {
    if (!(*seconds >= 0.0) || !std::isfinite(*seconds))
      throw Error("plan: seconds must be finite and >= 0");
    b.deadline = std::chrono::steady_clock::now() +
                 std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                     std::chrono::duration<double>(*seconds));
  }
  return b;
}

/// Columns of a dof × n matrix as an (n, dof) array.
OutArray rowsOfColumns(const Eigen::MatrixXd& m) {
  double* out = nullptr;
  OutArray a = newArray({static_cast<size_t>(m.cols()), static_cast<size_t>(m.rows())}, out);
  Eigen::Map<Eigen::MatrixXd>(out, m.rows(), m.cols()) = m;
  return a;
}

nb::dict worldUpdate(const WorldUpdate& u) {
  nb::dict d;
  d["nodes_checked"] = u.nodes_checked;
  d["edges_checked"] = u.edges_checked;
  d["nodes_blocked"] = intArray(u.nodes_blocked);
  d["nodes_freed"] = intArray(u.nodes_freed);
  d["edges_blocked"] = intArray(u.edges_blocked);
  d["edges_freed"] = intArray(u.edges_freed);
  d["cost_changed"] = intArray(u.cost_changed);
  d["energies_simulated"] = u.energies_simulated;
  d["voxels_added"] = u.voxels_added;
  d["voxels_removed"] = u.voxels_removed;
  d["scan_seconds"] = u.scan_seconds;
  d["recheck_seconds"] = u.recheck_seconds;
  d["energy_seconds"] = u.energy_seconds;
  d["seconds"] = u.seconds;
  return d;
}

/// The roadmap's per-node and per-edge arrays (copies).
nb::dict roadmapArrays(const Roadmap& rm) {
  nb::dict d;
  d["configs"] = rowsOfColumns(rm.configs);
  d["tips"] = rowsOfColumns(rm.tips);
  d["node_free"] = intArray(rm.node_free);
  const auto src = rm.graph.sources(), dst = rm.graph.targets();
  d["edge_from"] = intArray(std::vector<NodeId>(src.begin(), src.end()));
  d["edge_to"] = intArray(std::vector<NodeId>(dst.begin(), dst.end()));
  d["collision_free"] = intArray(rm.collision_free);
  d["length"] = doubleArray(rm.length);
  d["duration"] = doubleArray(rm.duration);
  d["energy"] = doubleArray(rm.energy);
  d["hazard"] = doubleArray(rm.hazard);
  d["cost"] = doubleArray(rm.cost);
  return d;
}

template <class F>
auto released(F&& f) {
  nb::gil_scoped_release release;
  return f();
}

}  // namespace

void bindPlanner(nb::module_& m) {
  nb::enum_<PlanStatus>(m, "PlanStatus")
      .value("Found", PlanStatus::Found)
      .value("NoPath", PlanStatus::NoPath)
      .value("StartIsGoal", PlanStatus::StartIsGoal)
      .value("BudgetExhausted", PlanStatus::BudgetExhausted);
  nb::enum_<AttachStatus>(m, "AttachStatus")
      .value("Attached", AttachStatus::Attached)
      .value("OutsideLimits", AttachStatus::OutsideLimits)
      .value("InCollision", AttachStatus::InCollision)
      .value("Isolated", AttachStatus::Isolated)
      .value("WrongSize", AttachStatus::WrongSize);
  nb::enum_<TrajectoryStatus>(m, "TrajectoryStatus")
      .value("Smooth", TrajectoryStatus::Smooth)
      .value("RestToRest", TrajectoryStatus::RestToRest)
      .value("Braking", TrajectoryStatus::Braking)
      .value("Unsafe", TrajectoryStatus::Unsafe)
      .value("Continuing", TrajectoryStatus::Continuing);

  nb::class_<PlanResult>(m, "PlanResult", "A plan: status, node path and cost, search counts.")
      .def_ro("status", &PlanResult::status)
      .def_prop_ro(
          "path", [](const PlanResult& r) { return intArray(r.path); },
          "Node ids from the start to the goal (empty without a path).", nb::rv_policy::move)
      .def_ro("cost", &PlanResult::cost, "Sum of edge costs (inf without a path).")
      .def_prop_ro("expansions", [](const PlanResult& r) { return r.stats.expansions; })
      .def_prop_ro("search_seconds", [](const PlanResult& r) { return r.stats.search_seconds; })
      .def_prop_ro("found", &PlanResult::found)
      .def("__repr__", [](const PlanResult& r) {
        return std::string("<armplan.PlanResult ") + toString(r.status) + ", " +
               std::to_string(r.path.size()) + " nodes, cost " + std::to_string(r.cost) + ">";
      });

  nb::class_<AttachResult>(m, "AttachResult")
      .def_ro("status", &AttachResult::status)
      .def_ro("node", &AttachResult::node, "The node standing for the configuration.")
      .def_ro("free_edges", &AttachResult::free_edges);

  nb::class_<TrajectoryResult>(m, "Trajectory",
                               "The motion to execute: a C²-continuous trajectory through the "
                               "route, RK4-simulated, beside its rest-to-rest baseline.")
      .def_ro("status", &TrajectoryResult::status)
      .def_ro("reason", &TrajectoryResult::reason)
      .def_ro("energy", &TrajectoryResult::energy, "RK4 closed-loop energy [J].")
      .def_ro("rest_to_rest_energy", &TrajectoryResult::rest_to_rest_energy, "[J]")
      .def_ro("duration", &TrajectoryResult::duration, "[s]")
      .def_ro("rest_to_rest_duration", &TrajectoryResult::rest_to_rest_duration, "[s]")
      .def_ro("peak_velocity", &TrajectoryResult::peak_velocity,
              "max |q̇_j| / v_max_j on the dense grid")
      .def_ro("peak_current", &TrajectoryResult::peak_current, "[A]")
      .def_ro("max_tracking_error", &TrajectoryResult::max_tracking_error, "[rad|m]")
      .def_ro("waypoints", &TrajectoryResult::waypoints)
      .def_prop_ro(
          "joint_energy", [](const TrajectoryResult& t) { return doubleArray(t.joint_energy); },
          nb::rv_policy::move)
      .def(
          "sample",
          [](const TrajectoryResult& tr, nb::ndarray<const double, nb::c_contig> times) {
            const SmoothTrajectory& traj = tr.trajectory;
            const int n = traj.dof();
            const size_t count = times.size();
            double *q = nullptr, *qd = nullptr, *qdd = nullptr;
            const auto un = static_cast<size_t>(n);
            OutArray aq = newArray({count, un}, q), aqd = newArray({count, un}, qd),
                     aqdd = newArray({count, un}, qdd);
            {
              nb::gil_scoped_release release;
              for (size_t k = 0; k < count; ++k) {
                Eigen::Map<Eigen::VectorXd> mq(q + k * un, n), mqd(qd + k * un, n),
                    mqdd(qdd + k * un, n);
                traj.sample(times.data()[k], mq, mqd, mqdd);
              }
            }
            return nb::make_tuple(aq, aqd, aqdd);
          },
          nb::arg("times"), "q, q̇, q̈ at each time [s] of a 1-D array, each (len(times), dof).")
      .def_prop_ro(
          "waypoint_times",
          [](const TrajectoryResult& t) { return doubleArray(t.trajectory.times()); },
          nb::rv_policy::move)
      .def_prop_ro(
          "waypoint_configs",
          [](const TrajectoryResult& t) { return rowsOfColumns(t.trajectory.waypoints()); },
          nb::rv_policy::move);

  nb::class_<MotionPlanner>(m, "MotionPlanner",
                            "Roadmap, world, energies and one planner: plan, replan after world "
                            "changes, attach start and goal configurations.")
      .def(
          "__init__",
          [](MotionPlanner* self, const Robot& robot, const World& world, InArray start,
             InArray goal, int nodes, int k, std::uint64_t seed, double resolution,
             const std::string& planner, bool energy, const std::string& motors, int threads,
             bool self_collision) {
            const int n = robot.model->dof();
            const Eigen::VectorXd s = vectorOf(start, n, "MotionPlanner: start");
            const Eigen::VectorXd g = vectorOf(goal, n, "MotionPlanner: goal");
            MotionPlannerOptions o;
            o.roadmap.nodes = nodes;
            o.roadmap.k = k;
            o.roadmap.seed = seed;
            o.roadmap.resolution = resolution;
            o.roadmap.threads = threads;
            o.planner = plannerFromName(planner);
            o.collision.self_collision = self_collision;
            std::unique_ptr<EdgeSimulator> sim;
            if (energy)
              sim = std::make_unique<EdgeSimulator>(
                  *robot.model, std::vector<MotorParams>(static_cast<size_t>(n),
                                                         motorPreset(motorPresetFromName(motors))));
            nb::gil_scoped_release release;
            new (self) MotionPlanner(*robot.model, std::move(sim), world, s, g, o);
          },
          nb::arg("robot"), nb::arg("world"), nb::arg("start"), nb::arg("goal"),
          nb::arg("nodes") = 200, nb::arg("k") = 10, nb::arg("seed") = 1,
          nb::arg("resolution") = 0.02, nb::arg("planner") = "mpdstar", nb::arg("energy") = true,
          nb::arg("motors") = "thesis", nb::arg("threads") = 0, nb::arg("self_collision") = false,
          "Builds a PRM of `nodes` samples (k nearest, motion checks every `resolution` rad) "
          "with start and goal as nodes 0 and 1; with `energy`, every joint gets a DC motor of "
          "the named preset and edges are priced by their electrical energy.")
      .def(
          "plan",
          [](MotionPlanner& p, std::int64_t max_expansions, std::optional<double> seconds) {
            const SearchBudget budget = budgetOf(max_expansions, seconds);
            PlanResult r;
            {
              nb::gil_scoped_release release;
              r.status = p.plan(r.path, budget);
              r.cost = r.found() ? p.lastCost() : std::numeric_limits<double>::infinity();
              r.stats = p.lastStats().search;
            }
            return r;
          },
          nb::arg("max_expansions") = 0, nb::arg("seconds") = nb::none(),
          "Plans or repairs the best path within a budget (expansions, wall-clock seconds); "
          "BudgetExhausted: call again to resume.")
      .def(
          "add_obstacle",
          [](MotionPlanner& p, const std::string& name, const Shape& shape) {
            return worldUpdate(released([&] { return p.addObstacle({name, shape}); }));
          },
          nb::arg("name"), nb::arg("shape"),
          "Adds an obstacle; returns what changed (a dict). Equal to a full re-check.")
      .def(
          "move_obstacle",
          [](MotionPlanner& p, const std::string& name, nb::object pose) {
            const Eigen::Isometry3d T = poseFrom(pose, "move_obstacle: pose");
            return worldUpdate(released([&] { return p.moveObstacle(name, T); }));
          },
          nb::arg("name"), nb::arg("pose"))
      .def(
          "reshape_obstacle",
          [](MotionPlanner& p, const std::string& name, const Shape& shape) {
            return worldUpdate(released([&] { return p.reshapeObstacle(name, shape); }));
          },
          nb::arg("name"), nb::arg("shape"))
      .def(
          "remove_obstacle",
          [](MotionPlanner& p, const std::string& name) {
            return worldUpdate(released([&] { return p.removeObstacle(name); }));
          },
          nb::arg("name"))
      .def(
          "add_hazard",
          [](MotionPlanner& p, const std::string& name, const Shape& shape, double multiplier,
             bool forbidden) {
            return worldUpdate(released([&] {
              return p.addHazard({name, shape, multiplier, forbidden});
            }));
          },
          nb::arg("name"), nb::arg("shape"), nb::arg("multiplier") = 2.0,
          nb::arg("forbidden") = false)
      .def(
          "remove_hazard",
          [](MotionPlanner& p, const std::string& name) {
            return worldUpdate(released([&] { return p.removeHazard(name); }));
          },
          nb::arg("name"))
      .def(
          "integrate_scan",
          [](MotionPlanner& p, const std::string& name, InArray points, InArray origin,
             double max_range) {
            requireShape(points, "integrate_scan: points", {-1, 3});
            requireShape(origin, "integrate_scan: origin", {3});
            std::vector<Eigen::Vector3d> pts;
            pts.reserve(points.shape(0));
            for (size_t i = 0; i < points.shape(0); ++i)
              pts.emplace_back(at(points, i, 0), at(points, i, 1), at(points, i, 2));
            const Eigen::Vector3d o(origin.data()[0], origin.data()[1], origin.data()[2]);
            return worldUpdate(released([&] { return p.integrateScan(name, pts, o, max_range); }));
          },
          nb::arg("name"), nb::arg("points"), nb::arg("origin"),
          nb::arg("max_range") = std::numeric_limits<double>::infinity(),
          "Integrates a depth scan (returns (n, 3) and the sensor origin, world frame) into the "
          "occupancy obstacle `name`: returns mark their cells, rays clear the cells they cross; "
          "re-checks what changed, equal to a full re-check.")
      .def(
          "set_start",
          [](MotionPlanner& p, InArray q) {
            const Eigen::VectorXd v = vectorOf(q, p.model().dof(), "set_start: q");
            return released([&] { return p.setStart(v); });
          },
          nb::arg("q"), "Attaches a configuration as the start (checked, priced edges).")
      .def(
          "set_goal",
          [](MotionPlanner& p, InArray q) {
            const Eigen::VectorXd v = vectorOf(q, p.model().dof(), "set_goal: q");
            return released([&] { return p.setGoal(v); });
          },
          nb::arg("q"))
      .def(
          "set_start_node",
          [](MotionPlanner& p, NodeId node) {
            if (!p.setStart(node)) throw Error("set_start_node: unknown node");
          },
          nb::arg("node"))
      .def(
          "set_goal_node",
          [](MotionPlanner& p, NodeId node) {
            if (!released([&] { return p.setGoal(node); }))
              throw Error("set_goal_node: unknown node");
          },
          nb::arg("node"))
      .def_prop_ro("start", &MotionPlanner::start)
      .def_prop_ro("goal", &MotionPlanner::goal)
      .def_prop_ro("num_nodes", &MotionPlanner::numNodes)
      .def_prop_ro("dof", [](const MotionPlanner& p) { return p.model().dof(); })
      .def(
          "path_edges",
          [](const MotionPlanner& p, std::vector<NodeId> path) {
            const std::vector<PathEdge> edges = p.pathEdges(path);
            std::vector<EdgeId> id;
            std::vector<double> duration, energy, cost;
            for (const PathEdge& e : edges) {
              id.push_back(e.edge);
              duration.push_back(e.duration);
              energy.push_back(e.energy);
              cost.push_back(e.cost);
            }
            nb::dict d;
            d["edge"] = intArray(id);
            d["duration"] = doubleArray(duration);
            d["energy"] = doubleArray(energy);
            d["cost"] = doubleArray(cost);
            return d;
          },
          nb::arg("path"), "The path's edges: ids, durations [s], energies [J], costs.")
      .def(
          "edge_reference",
          [](const MotionPlanner& p, EdgeId edge, double rate) {
            const EdgeReference r = p.edgeReference(edge, rate);
            nb::dict d;
            d["t"] = doubleArray(r.t);
            d["q"] = rowsOfColumns(r.q);
            d["qd"] = rowsOfColumns(r.qd);
            d["qdd"] = rowsOfColumns(r.qdd);
            return d;
          },
          nb::arg("edge"), nb::arg("rate") = 100.0,
          "An edge's quintic reference sampled at `rate` [Hz]: t, and q, qd, qdd (samples, dof).")
      .def(
          "smooth_trajectory",
          [](const MotionPlanner& p, std::vector<NodeId> path, double time_weight) {
            TrajectoryOptions o;
            o.time_weight = time_weight;
            o.resolution = p.options().roadmap.resolution;
            return released([&] { return p.smoothTrajectory(path, o); });
          },
          nb::arg("path"), nb::arg("time_weight") = 0.0,
          "The trajectory stage on a node path: one smooth, energy-optimal, collision-checked, "
          "RK4-simulated motion, never worse than stopping at every node.")
      .def(
          "replan_from",
          [](MotionPlanner& p, const TrajectoryResult& current, double t, double time_weight) {
            TrajectoryOptions o;
            o.time_weight = time_weight;
            o.resolution = p.options().roadmap.resolution;
            PlanResult plan;
            TrajectoryResult next =
                released([&] { return p.replanFrom(current.trajectory, t, o, &plan); });
            return nb::make_tuple(std::move(next), std::move(plan));
          },
          nb::arg("current"), nb::arg("t"), nb::arg("time_weight") = 0.0,
          "Replans while moving: from the arm's state on `current` at t [s]. Returns the new "
          "motion (Smooth, or Braking/Unsafe) and the plan from there.")
      .def_prop_ro(
          "roadmap", [](const MotionPlanner& p) { return roadmapArrays(p.roadmap()); },
          "The roadmap's arrays (copies): configs, tips, node_free, edge_from, edge_to, "
          "collision_free, length, duration, energy, hazard, cost.")
      .def(
          "full_recheck",
          [](const MotionPlanner& p) {
            Roadmap copy = p.roadmap();
            {
              nb::gil_scoped_release release;
              const bool regen = p.simulator() && p.simulator()->simulation().regeneration;
              // As a build would: the world's checker, padded by recheckRoadmap itself.
              const CollisionChecker base(p.model(), p.world(), p.options().collision);
              recheckRoadmap(copy, base, p.options().roadmap, regen);
            }
            nb::dict d;
            d["node_free"] = intArray(copy.node_free);
            d["collision_free"] = intArray(copy.collision_free);
            d["hazard"] = doubleArray(copy.hazard);
            return d;
          },
          "Node and edge flags of the roadmap re-derived from scratch in the current world (the "
          "oracle of the incremental updates).")
      .def(
          "_time_plan",
          [](MotionPlanner& p, int repeats, std::int64_t max_expansions) {
            // The same plan call as plan(max_expansions), timed inside C++ (for benchmarks).
            std::vector<NodeId> path;
            path.reserve(static_cast<size_t>(p.numNodes()));
            SearchBudget budget;
            budget.max_expansions = max_expansions;
            nb::gil_scoped_release release;
            const auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < repeats; ++k) (void)p.plan(path, budget);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                   std::max(1, repeats);
          },
          nb::arg("repeats"), nb::arg("max_expansions") = 0,
          "Seconds per plan call measured inside C++ (for benchmarks).");
}

}  // namespace armplan::python
