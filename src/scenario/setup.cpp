// Setting up a scenario run: the models, the start and goal (IK for tip targets), the work
// budget checked before any long work, the roadmap built or loaded from its file (re-checked),
// and the MotionPlanner over it.
#include "armplan/scenario/executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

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

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string vecStr(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(4);
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

PrmParams effectivePrm(const Scenario& s, const ExecutionOptions& o) {
  PrmParams p = s.roadmap;
  if (o.seed) p.seed = *o.seed;
  if (o.threads) p.threads = *o.threads;
  return p;
}

/// Resolves and checks one of start/goal.
/// Resolves and checks one of start/goal. A tip target is solved in the roadmap checker's world
/// (motion padding included) first, so the node's edges can be checked conservatively.
Eigen::VectorXd resolveTarget(const Scenario& s, const CollisionChecker& checker,
                              const CollisionChecker& padded, const Target& t, const char* field,
                              const Eigen::VectorXd& reference) {
  const RobotModel& model = checker.model();
  CollisionWorkspace ws(checker);
  Eigen::VectorXd q;
  if (t.q) {
    q = *t.q;
    for (int j = 0; j < model.dof(); ++j) {
      const JointLimits& l = model.joint(j).limits;
      if (q[j] < l.lower || q[j] > l.upper)
        throw Error(s.where(field) + "joint " + std::to_string(j + 1) + " value " +
                    std::to_string(q[j]) + " is outside its limits [" + std::to_string(l.lower) +
                    ", " + std::to_string(l.upper) + "]");
    }
  } else {
    IkOptions io;
    io.seed = 12345;
    auto sol = inverseKinematics(padded, *t.tip, reference, io);
    if (!sol) sol = inverseKinematics(checker, *t.tip, reference, io);
    if (!sol)
      throw Error(s.where(field) + "tip [" + std::to_string(t.tip->x()) + ", " +
                  std::to_string(t.tip->y()) + ", " + std::to_string(t.tip->z()) +
                  "] is not reachable by a collision-free inverse-kinematics solution");
    q = *sol;
  }
  const int hit = checker.firstObstacleHit(ws, q);
  if (hit >= 0)
    throw Error(s.where(field) + std::string(field) + " configuration " + vecStr(q) +
                " collides with obstacle '" +
                checker.world().obstacles[static_cast<size_t>(hit)].name + "'");
  if (checker.inCollision(ws, q))
    throw Error(s.where(field) + std::string(field) + " configuration " + vecStr(q) +
                " is in self-collision");
  CollisionWorkspace pws(padded);
  if (padded.inCollision(pws, q)) {
    const double pad = padded.options().padding - checker.options().padding;
    const int near = padded.firstObstacleHit(pws, q);
    throw Error(s.where(field) + std::string(field) + " configuration " + vecStr(q) +
                " is closer than the roadmap's motion padding (" + std::to_string(pad) + " m) to " +
                (near >= 0
                     ? "obstacle '" + padded.world().obstacles[static_cast<size_t>(near)].name + "'"
                     : std::string("another link")) +
                ", so its edges cannot be checked conservatively: move it further away or use "
                "a finer roadmap.resolution (the padding is half the arm's largest motion in one "
                "resolution step)");
  }
  return q;
}

std::uint64_t roadmapHash(const Scenario& s, const RobotModel& model, const PrmParams& prm,
                          const EdgeSimulator* sim, const Eigen::VectorXd& q0,
                          const Eigen::VectorXd& q1) {
  SetupHash h;
  h.add(static_cast<std::int64_t>(setupHash(model, s.world, prm, sim)));
  h.add(q0.data(), static_cast<size_t>(q0.size()) * sizeof(double));
  h.add(q1.data(), static_cast<size_t>(q1.size()) * sizeof(double));
  h.add(static_cast<std::int64_t>(s.collision.self_collision)).add(s.collision.padding);
  return h.value();
}

struct Models {
  std::unique_ptr<RobotModel> model;
  std::unique_ptr<EdgeSimulator> sim;
  std::unique_ptr<CollisionChecker> checker;
};

Models buildModels(const Scenario& s) {
  Models m;
  try {
    m.model = std::make_unique<RobotModel>(s.robot);
  } catch (const Error& e) {
    throw Error(s.where("robot") + e.what());
  }
  if (s.energy) {
    try {
      m.sim = std::make_unique<EdgeSimulator>(*m.model, s.motors, s.controller, s.simulation);
    } catch (const Error& e) {
      throw Error(s.where(s.locations.count("simulation.dt") ? "simulation.dt" : "simulation") +
                  e.what());
    }
  }
  m.checker = std::make_unique<CollisionChecker>(*m.model, s.world, s.collision);
  return m;
}

std::string sci(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

/// Refuses, before any allocation, a scenario whose worst-case work exceeds the budget.
void checkBudget(const Scenario& s, const RobotModel& model, const EdgeSimulator* sim,
                 const PrmParams& prm, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0))
    throw Error("the budget scale must be finite and > 0");
  const WorkBudget b;
  const double N = static_cast<double>(prm.nodes) + 2.0;
  const double conn = prm.radius ? N * (N - 1.0) / 2.0 : N * static_cast<double>(prm.k);
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  const double span = (hi - lo).maxCoeff();
  const double points = conn * std::max(1.0, std::ceil(span / prm.resolution));
  const std::string how = " (raise it with --budget FACTOR)";
  if (conn > b.connections * scale)
    throw Error(s.where("roadmap.nodes") + "the roadmap implies up to " + sci(conn) +
                " connections (nodes x k), above the budget of " + sci(b.connections * scale) +
                how);
  if (points > b.check_points * scale)
    throw Error(s.where("roadmap.resolution") + "the roadmap implies up to " + sci(points) +
                " motion-check points (connections x largest joint range / resolution), above "
                "the budget of " +
                sci(b.check_points * scale) + "; raise the resolution, narrow the joint limits" +
                " or lower nodes or k" + how);
  if (!sim) {  // the executed motion is written every kUntimedSampleStep instead
    const double T = quinticDuration(model, lo, hi, ControllerParams{}.min_duration);
    const double rows = T / kUntimedSampleStep;
    if (rows > b.steps_per_edge * scale)
      throw Error(s.where("robot") + "the longest possible edge (" + sci(T) +
                  " s at the joint velocity and acceleration limits) would be written as " +
                  sci(rows) + " trajectory rows, above the budget of " +
                  sci(b.steps_per_edge * scale) + " per edge; raise the velocity limits" + how);
    return;
  }
  const double T = quinticDuration(model, lo, hi, sim->controller().min_duration) +
                   sim->controller().max_settle_time;
  const double per_edge = T / sim->simulation().dt;
  if (per_edge > b.steps_per_edge * scale)
    throw Error(s.where("simulation.dt") + "the longest possible edge (" + sci(T) +
                " s at the velocity and acceleration limits) needs " + sci(per_edge) +
                " RK4 steps, above the budget of " + sci(b.steps_per_edge * scale) +
                " per edge; raise dt or the joint velocity limits" + how);
  if (2.0 * conn * per_edge > b.steps * scale)
    throw Error(s.where("simulation.dt") + "the roadmap's energies imply up to " +
                sci(2.0 * conn * per_edge) + " RK4 steps, above the budget of " +
                sci(b.steps * scale) + how);
}

}  // namespace

std::pair<Eigen::VectorXd, Eigen::VectorXd> validateSetup(const Scenario& s,
                                                          const ExecutionOptions& o) {
  Models m = buildModels(s);
  checkBudget(s, *m.model, m.sim.get(), effectivePrm(s, o), o.budget_scale);
  const Eigen::VectorXd mid = 0.5 * (m.model->lowerLimits() + m.model->upperLimits());
  const auto padded = makeRoadmapChecker(*m.checker, effectivePrm(s, o));
  const Eigen::VectorXd q0 = resolveTarget(s, *m.checker, *padded, s.start, "start", mid);
  const Eigen::VectorXd q1 = resolveTarget(s, *m.checker, *padded, s.goal, "goal", q0);
  const auto file = o.roadmap_file ? o.roadmap_file : s.roadmap_file;
  // Only armplan's own roadmap files are ever replaced, --force or not (checked before the
  // long work).
  if (file && std::filesystem::exists(*file) && !isRoadmapFile(*file))
    throw Error(s.where("roadmap.file") + *file +
                ": exists and is not an armplan roadmap file; not overwriting it");
  if (file && std::filesystem::exists(*file) && !o.force) {
    const PrmParams prm = effectivePrm(s, o);
    try {
      (void)loadRoadmap(*file, roadmapHash(s, *m.model, prm, m.sim.get(), q0, q1));
    } catch (const Error& e) {
      throw Error(s.where("roadmap.file") + e.what() + " (use --force to rebuild it)");
    }
  }
  return {q0, q1};
}

std::unique_ptr<Setup> prepare(const Scenario& s, const ExecutionOptions& o) {
  auto setup = std::make_unique<Setup>();
  Models m = buildModels(s);
  const auto [q0, q1] = validateSetup(s, o);
  setup->prm = effectivePrm(s, o);
  setup->budget_scale = o.budget_scale;
  setup->kappa = m.sim ? m.sim->energyBoundFactor() : 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto file = o.roadmap_file ? o.roadmap_file : s.roadmap_file;
  const std::uint64_t hash = roadmapHash(s, *m.model, setup->prm, m.sim.get(), q0, q1);
  if (file && std::filesystem::exists(*file) && !o.force) {
    setup->roadmap = loadRoadmap(*file, hash);
    // The file is not trusted: its structure is checked and everything geometric recomputed.
    try {
      recheckRoadmap(setup->roadmap, *m.checker, setup->prm,
                     m.sim && m.sim->simulation().regeneration);
    } catch (const Error& e) {
      throw Error(s.where("roadmap.file") + *file + ": " + e.what() +
                  " (use --force to rebuild it)");
    }
    if (m.sim) {
      if (!setup->roadmap.has_energy)
        throw Error(s.where("roadmap.file") + *file + ": holds no energies");
      fillEdgeEnergies(setup->roadmap, *m.sim, edgesMissingEnergy(setup->roadmap),
                       setup->prm.threads);
    }
    computeCosts(setup->roadmap, s.costs, setup->kappa);
    setup->roadmap_source = "loaded from " + *file;
  } else {
    try {
      setup->roadmap =
          buildRoadmap(*m.checker, setup->prm, {q0, q1}, m.sim.get(), s.costs, o.progress);
    } catch (const Error& e) {
      throw Error(s.where("roadmap") + e.what());
    }
    setup->roadmap_source = "built";
    if (file) {
      saveRoadmap(setup->roadmap, hash, *file);
      setup->roadmap_source = "built and saved to " + *file;
    }
  }
  setup->preprocessing_seconds = seconds(t0);
  setup->start = 0;
  setup->goal = 1;
  setup->model = std::move(m.model);
  setup->sim = std::move(m.sim);
  setup->checker = std::move(m.checker);
  return setup;
}

std::unique_ptr<MotionPlanner> makeMotionPlanner(const Scenario& s, const Setup& setup,
                                                 PlannerKind planner) {
  MotionPlannerOptions so;
  so.collision = s.collision;
  so.roadmap = setup.prm;
  so.costs = s.costs;
  so.planner = planner;
  so.energy_heuristic = s.energy_heuristic;
  std::unique_ptr<EdgeSimulator> sim;
  if (setup.sim)
    sim = std::make_unique<EdgeSimulator>(*setup.model, setup.sim->motors(),
                                          setup.sim->controller(), setup.sim->simulation());
  // prepare() built the roadmap, or loaded and re-checked it.
  return std::make_unique<MotionPlanner>(*setup.model, std::move(sim), s.world, setup.roadmap,
                                         setup.start, setup.goal, so, RoadmapTrust::Checked);
}

std::unique_ptr<MotionPlanner> makeMotionPlanner(const Scenario& s, const ExecutionOptions& o) {
  const std::unique_ptr<Setup> setup = prepare(s, o);
  return makeMotionPlanner(s, *setup, o.planner.value_or(s.planner));
}

}  // namespace armplan
