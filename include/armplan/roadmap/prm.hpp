#pragma once
/// \file
/// PRM construction: OMPL valid-state samplers over a RealVectorStateSpace with the joint
/// bounds (or the thesis's Beta(0.5, 0.5) joint sampler), optional thinning to one node per
/// tip cell, k-nearest or radius connection (an exact kd-tree), FCL motion checks and edge
/// energies in parallel (TBB). Deterministic for a seed whatever the thread count.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armplan/collision/checker.hpp"
#include "armplan/config.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

enum class SamplerKind {
  Uniform,        ///< ompl::base::UniformValidStateSampler
  Gaussian,       ///< ompl::base::GaussianValidStateSampler (near obstacle surfaces)
  ObstacleBased,  ///< ompl::base::ObstacleBasedValidStateSampler
  BridgeTest,     ///< ompl::base::BridgeTestValidStateSampler (narrow passages)
  Halton,         ///< ompl::base::HaltonSequence scaled to the joint bounds, invalid points skipped
  Beta,           ///< each joint lo + (hi − lo)·Beta(½, ½) (the thesis's sampler)
};

/// Sampler by name ("uniform", "gaussian", "obstacle_based", "bridge_test", "halton", "beta").
[[nodiscard]] ARMPLAN_API SamplerKind samplerFromName(std::string_view name);
[[nodiscard]] ARMPLAN_API const char* toString(SamplerKind kind);

/// PRM parameters. Plain data with defaults.
struct ARMPLAN_API PrmParams {
  SamplerKind sampler = SamplerKind::Uniform;
  int nodes = 200;               ///< sampled nodes (required nodes come on top), >= 0
  int k = 10;                    ///< neighbours per node for k-nearest connection, >= 1
  std::optional<double> radius;  ///< connect within this joint-space radius instead [rad]
  std::uint64_t seed = 1;
  double resolution = 0.02;  ///< motion-check resolution, max |Δq_j| per step [rad|m]
  /// Pad the links by half the largest arm displacement between two check points
  /// (motionPadding) for sampled nodes and edge checks, so an edge found collision-free is
  /// collision-free between its check points too, not only at them. Costs that much clearance.
  bool conservative = true;
  std::optional<double> tip_cell;  ///< keep one node per cubic tip cell of this size [m]
  int attempts_per_node = 200;     ///< sampler calls per wanted node before giving up
  /// Valid samples needed, as a fraction of `nodes`, before the attempts run out: fewer throws
  /// armplan::Error naming the likely cause (self-collision, padding, obstacles) instead of
  /// returning a far smaller roadmap than asked. 0 accepts any count.
  double min_sampled = 0.5;
  int threads = 0;  ///< 0: all cores
};

/// Link padding [m] that makes a motion check at `resolution` conservative: half the bound on
/// how far any point of the arm moves in one check step (every |Δq_j| <= resolution).
[[nodiscard]] ARMPLAN_API double motionPadding(const CollisionChecker& checker, double resolution);

/// The checker the roadmap's nodes and edges are checked with: `checker` with its padding
/// increased by motionPadding when params.conservative.
[[nodiscard]] ARMPLAN_API std::unique_ptr<CollisionChecker> makeRoadmapChecker(
    const CollisionChecker& checker, const PrmParams& params);

/// The checker of motions off the roadmap's edges (the trajectory stage's smooth motions,
/// shortcuts and brakings) in `world`: its obstacles and every forbidden hazard zone as an
/// obstacle too, with `roadmap_options` (the roadmap checker's padding and self-collision
/// settings). An edge that enters a forbidden zone is blocked by its hazard factor; a motion
/// checked with this checker enters none either, with the same padding.
[[nodiscard]] ARMPLAN_API std::unique_ptr<CollisionChecker> makeMotionChecker(
    const RobotModel& model, World world, CheckerOptions roadmap_options);

/// Progress callback: (phase name, done, total).
using BuildProgress = std::function<void(const char*, size_t, size_t)>;

/// A progress bar on stderr that appears only after `delay` seconds.
[[nodiscard]] ARMPLAN_API BuildProgress stderrProgress(double delay = 1.0);

/// Builds a roadmap. `required` configurations (e.g. start and goal) become nodes 0, 1, ...;
/// each must be valid (without the conservative padding) or armplan::Error names it and the
/// obstacle it hits. Every node and edge is checked with makeRoadmapChecker(checker, params): a
/// node is valid iff that checker accepts it (node_free), an edge is collision-free iff both its
/// nodes are valid and so is every check point between them, so a required node closer to an
/// obstacle than the padding keeps no free edge. If `sim` is given, every collision-free
/// directed edge gets its simulated energy. Costs are computed with `weights` (see
/// computeCosts); hazard zones of the checker's world set edge multipliers.
[[nodiscard]] ARMPLAN_API Roadmap buildRoadmap(const CollisionChecker& checker,
                                               const PrmParams& params,
                                               const std::vector<Eigen::VectorXd>& required,
                                               const EdgeSimulator* sim = nullptr,
                                               const CostWeights& weights = {},
                                               const BuildProgress& progress = {});

/// Makes a roadmap from elsewhere (a file) as trustworthy as a fresh build for `checker`'s world
/// and `params`: checks its structure (edge pairs 2k, 2k + 1 that are each other's reverse,
/// nodes within the joint limits, durations > 0, energies >= 0, +∞ or NaN; with `regenerative`
/// energies may be negative, as motors that feed power back make them) and throws
/// armplan::Error naming what is wrong; then recomputes everything geometric (tips, potentials,
/// lengths, node validity and boxes, collision flags, swept and per-link boxes, hazard
/// multipliers). Energies and durations are kept; costs are not recomputed.
ARMPLAN_API void recheckRoadmap(Roadmap& roadmap, const CollisionChecker& checker,
                                const PrmParams& params, bool regenerative = false);

}  // namespace armplan
