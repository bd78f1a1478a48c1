// Building a PRM (OMPL samplers and GNAT, FCL edge checks, energies) and re-checking one.
#include "armplan/roadmap/prm.hpp"

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/samplers/BridgeTestValidStateSampler.h>
#include <ompl/base/samplers/GaussianValidStateSampler.h>
#include <ompl/base/samplers/ObstacleBasedValidStateSampler.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/samplers/deterministic/HaltonSequence.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <unordered_set>

#include "../util/parallel.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "nearest_neighbors.hpp"

namespace ob = ompl::base;

namespace armplan {
namespace {

/// OMPL's RealVectorStateSampler with its own seeded generator (OMPL otherwise seeds every
/// sampler from one process-wide seed, so two builds in one process would differ).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

std::uint_fast32_t seed32(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (salt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<std::uint_fast32_t>((z ^ (z >> 31)) & 0xFFFFFFFFu);
}

using detail::parallelFor;

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  size_t operator()(const CellKey& c) const {
    return std::hash<std::int64_t>()(c.x * 73856093 ^ c.y * 19349663 ^ c.z * 83492791);
  }
};

/// Sequential node sampling (OMPL samplers are not thread-safe; one stream keeps determinism).
std::string percent(int count, int total) {
  std::ostringstream os;
  os.precision(3);
  os << 100.0 * count / total << " %";
  return os.str();
}

/// The likely cause of a sparse roadmap, from the share of uniform random configurations that
/// each part of `checker` (the roadmap's) accepts: obstacles alone, with the padding, and the
/// arm against itself.
std::string sparseCause(const CollisionChecker& checker, std::uint64_t seed) {
  const RobotModel& model = checker.model();
  const CheckerOptions& o = checker.options();
  const CollisionChecker bare(model, checker.world(), CheckerOptions{false, 0.0});
  const CollisionChecker padded(model, checker.world(), CheckerOptions{false, o.padding});
  const CollisionChecker self(model, World{}, o);
  CollisionWorkspace wb(bare), wp(padded), ws(self);
  std::mt19937_64 rng(seed ^ 0x5eedULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  Eigen::VectorXd q(model.dof());
  constexpr int kSamples = 400;
  int clear = 0, clear_padded = 0, self_clear = 0;
  for (int k = 0; k < kSamples; ++k) {
    for (int j = 0; j < model.dof(); ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
    clear += bare.isValid(wb, q) ? 1 : 0;
    clear_padded += padded.isValid(wp, q) ? 1 : 0;
    self_clear += !o.self_collision || self.isValid(ws, q) ? 1 : 0;
  }
  std::ostringstream pad;
  pad.precision(3);
  pad << o.padding;
  if (o.self_collision && 2 * self_clear < kSamples)
    return "self-collision: in " + percent(kSamples - self_clear, kSamples) +
           " of random configurations two links are closer than the padding (" + pad.str() +
           " m) to each other; turn collision.self_collision off or lower the padding";
  if (2 * clear_padded < clear)
    return "the padding: " + percent(clear, kSamples) +
           " of random configurations clear the obstacles, " + percent(clear_padded, kSamples) +
           " with the padding of " + pad.str() +
           " m (collision.padding plus the motion padding of roadmap.resolution); lower the "
           "resolution or the padding";
  return "obstacles: only " + percent(clear_padded, kSamples) +
         " of random configurations within the joint limits clear them; widen the limits, "
         "move the obstacles or raise roadmap.attempts_per_node";
}

std::vector<Eigen::VectorXd> sampleNodes(const CollisionChecker& checker, const PrmParams& p,
                                         const std::vector<Eigen::VectorXd>& required,
                                         const BuildProgress& progress) {
  const RobotModel& model = checker.model();
  const int n = model.dof();
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  CollisionWorkspace ws(checker);
  std::vector<Eigen::VectorXd> nodes = required;

  std::unordered_set<CellKey, CellHash> cells;
  Workspace& rws = ws.robot;
  auto cellOf = [&](const Eigen::VectorXd& q) {
    const Eigen::Vector3d t = tipPose(model, rws, q).translation() / *p.tip_cell;
    return CellKey{static_cast<std::int64_t>(std::floor(t.x())),
                   static_cast<std::int64_t>(std::floor(t.y())),
                   static_cast<std::int64_t>(std::floor(t.z()))};
  };
  if (p.tip_cell)
    for (const auto& q : required) cells.insert(cellOf(q));
  auto accept = [&](const Eigen::VectorXd& q) {
    if (!p.tip_cell) return true;
    return cells.insert(cellOf(q)).second;
  };

  // OMPL set-up: bounds = joint limits, seeded state sampler, our validity checker.
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int j = 0; j < n; ++j) {
    bounds.setLow(static_cast<unsigned>(j), lo[j]);
    bounds.setHigh(static_cast<unsigned>(j), std::max(hi[j], lo[j] + 1e-12));
  }
  space->setBounds(bounds);
  const auto s32 = seed32(p.seed, 1);
  space->setStateSamplerAllocator(
      [s32](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, s32); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  Eigen::VectorXd q(n);
  auto toEigen = [n](const ob::State* st, Eigen::VectorXd& out) {
    const auto* rv = st->as<ob::RealVectorStateSpace::StateType>();
    for (int j = 0; j < n; ++j) out[j] = rv->values[j];
  };
  Eigen::VectorXd q_check(n);
  si->setStateValidityChecker([&](const ob::State* st) {
    toEigen(st, q_check);
    return checker.isValid(ws, q_check);
  });
  si->setup();

  ob::ValidStateSamplerPtr vss;
  switch (p.sampler) {
    case SamplerKind::Uniform:
      vss = std::make_shared<ob::UniformValidStateSampler>(si.get());
      break;
    case SamplerKind::Gaussian:
      vss = std::make_shared<ob::GaussianValidStateSampler>(si.get());
      break;
    case SamplerKind::ObstacleBased:
      vss = std::make_shared<ob::ObstacleBasedValidStateSampler>(si.get());
      break;
    case SamplerKind::BridgeTest:
      vss = std::make_shared<ob::BridgeTestValidStateSampler>(si.get());
      break;
    default:
      break;
  }
  if (vss) vss->setNrAttempts(1);
  ob::HaltonSequence halton(static_cast<unsigned>(n));
  for (std::uint64_t skip = p.seed % 4096; skip > 0; --skip) (void)halton.sample();
  std::mt19937_64 rng(seed32(p.seed, 2));
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  ob::State* state = si->allocState();
  const long long wanted = p.nodes;
  const long long max_calls = wanted * std::max(1, p.attempts_per_node);
  long long sampled = 0, valid = 0, calls = 0;
  for (long long call = 0; sampled < wanted && call < max_calls; ++call, ++calls) {
    bool ok = false;
    switch (p.sampler) {
      case SamplerKind::Halton: {
        const std::vector<double> u = halton.sample();
        for (int j = 0; j < n; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * u[static_cast<size_t>(j)];
        ok = checker.isValid(ws, q);
        break;
      }
      case SamplerKind::Beta:
        for (int j = 0; j < n; ++j) {
          const double s = std::sin(0.5 * M_PI * unit(rng));  // arcsine law = Beta(½, ½)
          q[j] = lo[j] + (hi[j] - lo[j]) * s * s;
        }
        ok = checker.isValid(ws, q);
        break;
      default:
        ok = vss->sample(state);
        if (ok) toEigen(state, q);
        break;
    }
    valid += ok ? 1 : 0;
    if (ok && accept(q)) {
      nodes.push_back(q);
      ++sampled;
      if (progress && sampled % 64 == 0)
        progress("sampling", static_cast<size_t>(sampled), static_cast<size_t>(wanted));
    }
  }
  si->freeState(state);
  if (progress) progress("sampling", static_cast<size_t>(wanted), static_cast<size_t>(wanted));
  // Far fewer valid samples than asked for (tip thinning aside) is a setup problem: say which.
  if (static_cast<double>(valid) < p.min_sampled * static_cast<double>(wanted))
    throw Error("roadmap: only " + std::to_string(valid) + " of " + std::to_string(calls) +
                " sampled configurations are valid, for " + std::to_string(wanted) +
                " nodes asked: " + sparseCause(checker, p.seed));
  return nodes;
}

/// Node validity (nodes from `check_nodes_from` on; the others keep node_free) and link boxes,
/// then every connection (edges 2k, 2k + 1): collision flag, swept and per-link boxes, all by
/// the roadmap checker. The graph must consist of such pairs.
void checkGeometry(Roadmap& rm, const CollisionChecker& checker, const PrmParams& p,
                   size_t check_nodes_until, const BuildProgress& progress) {
  const int n = rm.dof;
  const auto N = static_cast<size_t>(rm.numNodes());
  {
    tbb::enumerable_thread_specific<CollisionWorkspace> wss(
        [&checker] { return CollisionWorkspace(checker); });
    parallelFor(N, p.threads, [&](const tbb::blocked_range<size_t>& r) {
      CollisionWorkspace& ws = wss.local();
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const auto col = static_cast<Eigen::Index>(i);
        if (i < check_nodes_until)
          rm.node_free[i] = checker.isValid(ws, rm.configs.col(col)) ? 1 : 0;
        rm.node_box[i] = checker.linkAabb(ws, rm.configs.col(col));
      }
    });
  }
  // Motion checks in parallel, one workspace per thread.
  const size_t P = static_cast<size_t>(rm.numEdges()) / 2;
  tbb::enumerable_thread_specific<CollisionWorkspace> wss(
      [&checker] { return CollisionWorkspace(checker); });
  const size_t chunk = std::max<size_t>(1024, P / 50);
  for (size_t begin = 0; begin < P; begin += chunk) {
    const size_t end = std::min(P, begin + chunk);
    parallelFor(end - begin, p.threads, [&](const tbb::blocked_range<size_t>& r) {
      CollisionWorkspace& ws = wss.local();
      std::vector<Aabb> links(static_cast<size_t>(n));
      for (size_t k = r.begin() + begin; k != r.end() + begin; ++k) {
        const auto e = static_cast<EdgeId>(2 * k);
        const NodeId a = rm.graph.source(e), b = rm.graph.target(e);
        const MotionCheck m = checker.checkMotion(ws, rm.configs.col(a), rm.configs.col(b),
                                                  p.resolution, false, links);
        for (size_t j = 0; j < links.size(); ++j)
          rm.link_swept[k * links.size() + j] = AabbF(links[j]);
        const std::uint8_t free =
            m.valid && rm.node_free[static_cast<size_t>(a)] && rm.node_free[static_cast<size_t>(b)]
                ? 1
                : 0;
        rm.collision_free[2 * k] = rm.collision_free[2 * k + 1] = free;
        rm.swept[2 * k] = rm.swept[2 * k + 1] = m.swept;
      }
    });
    if (progress) progress("checking", end, P);
  }
}

}  // namespace

SamplerKind samplerFromName(std::string_view name) {
  if (name == "uniform") return SamplerKind::Uniform;
  if (name == "gaussian") return SamplerKind::Gaussian;
  if (name == "obstacle_based") return SamplerKind::ObstacleBased;
  if (name == "bridge_test") return SamplerKind::BridgeTest;
  if (name == "halton") return SamplerKind::Halton;
  if (name == "beta") return SamplerKind::Beta;
  throw Error("unknown sampler '" + std::string(name) +
              "' (expected uniform, gaussian, obstacle_based, bridge_test, halton or beta)");
}

const char* toString(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::Uniform:
      return "uniform";
    case SamplerKind::Gaussian:
      return "gaussian";
    case SamplerKind::ObstacleBased:
      return "obstacle_based";
    case SamplerKind::BridgeTest:
      return "bridge_test";
    case SamplerKind::Halton:
      return "halton";
    case SamplerKind::Beta:
      return "beta";
  }
  return "unknown";
}

BuildProgress stderrProgress(double delay) {
  struct State {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    bool shown = false;
    int last_percent = -1;
    std::string phase;
  };
  auto st = std::make_shared<State>();
  return [st, delay](const char* phase, size_t done, size_t total) {
    if (st->phase != phase) {
      if (st->shown) std::fputc('\n', stderr);
      st->phase = phase;
      st->shown = false;
      st->last_percent = -1;
      st->start = std::chrono::steady_clock::now();
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - st->start).count();
    if (!st->shown && (elapsed < delay || done >= total)) return;
    const int percent =
        total ? static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total))
              : 100;
    if (percent == st->last_percent) return;
    st->shown = true;
    st->last_percent = percent;
    const int bar = percent / 4;
    std::fprintf(stderr, "\r%-10s [%.*s%*s] %3d%% (%zu/%zu)", phase, bar,
                 "#########################", 25 - bar, "", percent, done, total);
    if (done >= total) {
      std::fputc('\n', stderr);
      st->shown = false;
      st->phase.clear();
    }
    std::fflush(stderr);
  };
}

double motionPadding(const CollisionChecker& checker, double resolution) {
  return 0.5 * checker.motionBound(Eigen::VectorXd::Constant(checker.model().dof(), resolution));
}

std::unique_ptr<CollisionChecker> makeRoadmapChecker(const CollisionChecker& checker,
                                                     const PrmParams& params) {
  CheckerOptions o = checker.options();
  if (params.conservative) o.padding += motionPadding(checker, params.resolution);
  return std::make_unique<CollisionChecker>(checker.model(), checker.world(), o);
}

std::unique_ptr<CollisionChecker> makeMotionChecker(const RobotModel& model, World world,
                                                    CheckerOptions roadmap_options) {
  for (const HazardZone& z : world.hazards)
    if (z.forbidden) world.obstacles.push_back({"forbidden zone " + z.name, z.shape});
  // A zone may cover the base; the obstacles were refused there by the roadmap's checker.
  roadmap_options.refuse_base_overlap = false;
  return std::make_unique<CollisionChecker>(model, std::move(world), roadmap_options);
}

Roadmap buildRoadmap(const CollisionChecker& user_checker, const PrmParams& p,
                     const std::vector<Eigen::VectorXd>& required, const EdgeSimulator* sim,
                     const CostWeights& weights, const BuildProgress& progress) {
  const RobotModel& model = user_checker.model();
  const int n = model.dof();
  if (p.nodes < 0) throw Error("roadmap.nodes must be >= 0, got " + std::to_string(p.nodes));
  if (p.k < 1) throw Error("roadmap.k must be >= 1, got " + std::to_string(p.k));
  if (p.radius && !(std::isfinite(*p.radius) && *p.radius > 0.0))
    throw Error("roadmap.radius must be finite and > 0");
  if (!(std::isfinite(p.resolution) && p.resolution > 0.0))
    throw Error("roadmap.resolution must be finite and > 0");
  if (!(p.min_sampled >= 0.0 && p.min_sampled <= 1.0))
    throw Error("roadmap.min_sampled must be in [0, 1]");
  // Cells are counted in 64-bit integers: 1 nm cells keep any tip within 10^9 m countable.
  if (p.tip_cell && !(std::isfinite(*p.tip_cell) && *p.tip_cell >= 1e-9))
    throw Error("roadmap.tip_cell must be finite and >= 1e-9 m");
  if (sim && sim->model().dof() != n) throw Error("buildRoadmap: simulator is for another robot");
  {
    const CollisionChecker& checker = user_checker;
    CollisionWorkspace ws(checker);
    for (size_t r = 0; r < required.size(); ++r) {
      checkSize(model, required[r].size(), "buildRoadmap: required node");
      if (!model.withinLimits(required[r]))
        throw Error("required node " + std::to_string(r) + " is outside the joint limits");
      const int hit = checker.firstObstacleHit(ws, required[r]);
      if (hit >= 0)
        throw Error("required node " + std::to_string(r) + " collides with obstacle '" +
                    checker.world().obstacles[static_cast<size_t>(hit)].name + "'");
      if (checker.inCollision(ws, required[r]))
        throw Error("required node " + std::to_string(r) + " is in self-collision");
    }
  }

  const std::unique_ptr<CollisionChecker> padded = makeRoadmapChecker(user_checker, p);
  const CollisionChecker& checker = *padded;
  Roadmap rm;
  rm.dof = n;
  const std::vector<Eigen::VectorXd> nodes = sampleNodes(checker, p, required, progress);
  const int N = static_cast<int>(nodes.size());
  rm.resize(N, 0);
  {
    Workspace ws(model);
    for (int i = 0; i < N; ++i) {
      rm.configs.col(i) = nodes[static_cast<size_t>(i)];
      forwardKinematics(model, ws, rm.configs.col(i));
      rm.tips.col(i) = tipPose(model, ws).translation();
      rm.potential[static_cast<size_t>(i)] = potentialEnergy(model, ws);
    }
  }

  // Connection candidates: each node's k nearest (or those within the radius) in joint space,
  // by an exact kd-tree queried in parallel, each node's list written in its own slot.
  std::vector<std::pair<NodeId, NodeId>> pairs;
  if (N > 1) {
    const detail::KdTree tree(rm.configs);
    std::vector<std::vector<int>> near(static_cast<size_t>(N));
    tbb::enumerable_thread_specific<std::vector<std::pair<double, int>>> scratch;
    detail::parallelFor(
        static_cast<size_t>(N), p.threads,
        [&](const tbb::blocked_range<size_t>& r) {
          std::vector<std::pair<double, int>>& found = scratch.local();
          for (size_t a = r.begin(); a != r.end(); ++a) {
            std::vector<int>& out = near[a];
            if (p.radius) {
              tree.withinRadius(rm.configs.col(static_cast<Eigen::Index>(a)), *p.radius, out);
              continue;
            }
            tree.nearestK(rm.configs.col(static_cast<Eigen::Index>(a)), p.k + 1, found);
            out.clear();
            for (const auto& [d2, b] : found) out.push_back(b);
          }
        },
        64);
    for (int a = 0; a < N; ++a)
      for (int b : near[static_cast<size_t>(a)])
        if (b != a) pairs.emplace_back(std::min(a, b), std::max(a, b));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  }

  // Directed edges 2k (a → b) and 2k+1 (b → a).
  std::vector<std::pair<NodeId, NodeId>> directed;
  directed.reserve(2 * pairs.size());
  for (const auto& [a, b] : pairs) {
    directed.emplace_back(a, b);
    directed.emplace_back(b, a);
  }
  rm.graph = DirectedGraph(N, directed);
  const size_t E = directed.size();
  rm.resize(N, static_cast<int>(E));
  // Sampled nodes passed the roadmap checker already (node_free is 1); required nodes passed
  // the unpadded check only, and their edges need the padded one.
  checkGeometry(rm, checker, p, required.size(), progress);
  const double min_duration =
      sim ? sim->controller().min_duration : ControllerParams{}.min_duration;
  for (size_t e = 0; e < E; ++e) {
    rm.length[e] = (rm.configs.col(directed[e].second) - rm.configs.col(directed[e].first)).norm();
    rm.duration[e] = quinticDuration(model, rm.configs.col(directed[e].first),
                                     rm.configs.col(directed[e].second), min_duration);
  }
  if (!checker.world().hazards.empty()) {
    std::vector<EdgeId> all(E);
    std::iota(all.begin(), all.end(), 0);
    updateHazards(rm, model, checker.options().padding, checker.world().hazards, all, p.resolution,
                  p.threads);
  }
  if (sim) {
    std::vector<EdgeId> all(E);
    std::iota(all.begin(), all.end(), 0);
    fillEdgeEnergies(rm, *sim, all, p.threads, progress);
  }
  computeCosts(rm, weights, sim ? sim->energyBoundFactor() : 0.0);
  return rm;
}

void recheckRoadmap(Roadmap& rm, const CollisionChecker& user_checker, const PrmParams& p,
                    bool regenerative) {
  const RobotModel& model = user_checker.model();
  const int n = model.dof();
  const auto N = static_cast<size_t>(rm.numNodes()), E = static_cast<size_t>(rm.numEdges());
  auto bad = [](const std::string& what) { throw Error("roadmap is corrupted: " + what); };
  if (rm.dof != n) bad("it is for a robot with another joint count");
  rm.checkLayout("roadmap is corrupted");
  for (size_t u = 0; u < N; ++u) {
    const auto col = static_cast<Eigen::Index>(u);
    if (!rm.configs.col(col).allFinite() || !model.withinLimits(rm.configs.col(col)))
      bad("node " + std::to_string(u) + " is outside the joint limits");
  }
  for (size_t e = 0; e < E; ++e) {
    // NaN passes (no energy); −∞ never does.
    const double floor = regenerative ? -std::numeric_limits<double>::max() : 0.0;
    const double en = rm.energy[e];
    if (!(rm.duration[e] > 0.0 && std::isfinite(rm.duration[e])) || en < floor ||
        static_cast<int>(rm.energy_status[e]) < 0 ||
        static_cast<int>(rm.energy_status[e]) > static_cast<int>(EdgeStatus::TooLong))
      bad("edge " + std::to_string(e) + " has an invalid duration, energy or status");
    for (int j = 0; j < n; ++j)
      if (rm.joint_energy[e * static_cast<size_t>(n) + static_cast<size_t>(j)] < floor)
        bad("edge " + std::to_string(e) + " has a negative joint energy");
  }
  // Everything geometric is recomputed, as a build would make it.
  Workspace ws(model);
  for (size_t u = 0; u < N; ++u) {
    const auto col = static_cast<Eigen::Index>(u);
    forwardKinematics(model, ws, rm.configs.col(col));
    rm.tips.col(col) = tipPose(model, ws).translation();
    rm.potential[u] = potentialEnergy(model, ws);
  }
  for (size_t e = 0; e < E; ++e)
    rm.length[e] = (rm.configs.col(rm.graph.target(static_cast<EdgeId>(e))) -
                    rm.configs.col(rm.graph.source(static_cast<EdgeId>(e))))
                       .norm();
  const std::unique_ptr<CollisionChecker> padded = makeRoadmapChecker(user_checker, p);
  checkGeometry(rm, *padded, p, N, {});
  std::vector<EdgeId> all(E);
  std::iota(all.begin(), all.end(), 0);
  updateHazards(rm, model, padded->options().padding, user_checker.world().hazards, all,
                p.resolution, p.threads);
}

}  // namespace armplan
