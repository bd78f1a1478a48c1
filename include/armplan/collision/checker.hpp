#pragma once
/// \file
/// Configuration and motion checks of a robot against a world, with FCL (broad phase: dynamic
/// AABB tree; narrow phase: FCL's shape solvers). FCL types stay behind a pimpl.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/collision/world.hpp"
#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/workspace.hpp"

namespace armplan {

namespace detail {
struct CellPiece;
}

/// Options of a CollisionChecker.
struct ARMPLAN_API CheckerOptions {
  /// Also test links against each other: every pair but adjacent links and the model's
  /// allowed pairs (RobotSpec::allowed_collisions).
  bool self_collision = false;
  /// Every link shape grows by this on every side [m]: capsule, sphere and cylinder radii, box
  /// half-extents; prism and mesh links count as touching what comes closer than it.
  double padding = 0.0;
  /// Refuse obstacles that overlap the robot's base shapes (RobotModel::baseShapes). Off only
  /// for checkers whose "obstacles" are regions, such as hazard zones, which may cover it.
  bool refuse_base_overlap = true;
};

/// True if `shape` (posed in the world) overlaps one of the robot's base shapes, unpadded
/// (closed meshes solid; an occupancy map by its occupied cells).
[[nodiscard]] ARMPLAN_API bool overlapsBase(const RobotModel& model, const Shape& shape);

/// `points` (world) without the returns whose cell on `map`'s grid (an occupancy shape)
/// overlaps the robot's base shapes: the sensor's view of the robot's own base.
[[nodiscard]] ARMPLAN_API std::vector<Eigen::Vector3d> withoutBaseReturns(
    const RobotModel& model, const Shape& map, const std::vector<Eigen::Vector3d>& points);

/// The occupancy shape `map` without its cells that overlap the robot's base shapes.
[[nodiscard]] ARMPLAN_API Shape withoutBaseCells(const RobotModel& model, Shape map);

/// Result of a straight joint-space motion check.
struct [[nodiscard]] ARMPLAN_API MotionCheck {
  bool valid = true;
  /// Bounding box of all links over the whole segment: the union of the link boxes at every
  /// check point, inflated by a bound on how far any point of the arm moves between two check
  /// points. Computed for invalid motions too, so later world changes can revive them.
  Aabb swept;
  /// Configurations tested for collision; the others lie within a clearance bound of a tested
  /// one (their links' boxes farther from every obstacle's box than the links can move).
  int checked = 0;
  int samples = 0;  ///< check points on the segment, endpoints included
};

class CollisionChecker;

/// Per-thread scratch of a CollisionChecker: robot workspace and this thread's FCL objects.
class ARMPLAN_API CollisionWorkspace {
 public:
  explicit CollisionWorkspace(const CollisionChecker& checker);
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  CollisionWorkspace& operator=(CollisionWorkspace&&) noexcept;

  Workspace robot;  ///< forward kinematics of the configuration last placed [m]

 private:
  friend class CollisionChecker;
  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// Immutable checker of one robot in one world. Thread-safe with one workspace per thread.
class ARMPLAN_API CollisionChecker {
 public:
  /// Validates the world (names the obstacle and field; an obstacle that overlaps the robot's
  /// base shapes is refused, see CheckerOptions) and builds the FCL geometry.
  CollisionChecker(const RobotModel& model, World world, CheckerOptions options = {});
  ~CollisionChecker();

  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const CheckerOptions& options() const { return options_; }

  /// True if q is within the joint limits and no link touches an obstacle (or, with
  /// self_collision, a non-adjacent link).
  [[nodiscard]] bool isValid(CollisionWorkspace& ws,
                             const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// True if some link touches an obstacle or (with self_collision) another link; ignores limits.
  [[nodiscard]] bool inCollision(CollisionWorkspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Every pair of non-adjacent links (i < j, 0-based; kBaseLink for the base shapes) that
  /// touch at q with the checker's padding, allowed pairs included (what allowedCollisionPairs
  /// counts).
  void selfContacts(CollisionWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                    std::vector<std::pair<int, int>>& out) const;
  /// Index of the first obstacle some link touches at q, or -1.
  [[nodiscard]] int firstObstacleHit(CollisionWorkspace& ws,
                                     const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// True if every obstacle is an occupancy map and every link piece a capsule, sphere or box:
  /// then cellClearances gives the obstacle part of inCollision from the cells alone.
  [[nodiscard]] bool cellsOnly() const;
  /// For a cellsOnly() checker, at the configuration whose forward kinematics ws.robot holds
  /// (forwardKinematics(model(), ws.robot, q)): true if a padded link touches an occupied cell,
  /// the same answer as firstObstacleHit(ws, q) >= 0. Otherwise clearance[i] gets a lower bound
  /// on the distance from padded link i to every cell [m], short of the true distance by at
  /// most half a cell's diagonal where it is below enough[i] (one entry per link each), and at
  /// most max(enough[i], beyond[i]) [m]: cells farther than that are not visited (`beyond`
  /// defaults to `enough`). With `links` (one entry per link), only the links with a nonzero
  /// entry are tested; the others' clearances are +∞. With `within` (one world box per link),
  /// only the cells that meet link i's box count for link i, in the answer and in its clearance:
  /// for a caller that knows padded link i lies in that box wherever it asks.
  [[nodiscard]] bool cellClearances(CollisionWorkspace& ws, std::span<const double> enough,
                                    std::span<double> clearance,
                                    std::span<const std::uint8_t> links = {},
                                    std::span<const double> beyond = {},
                                    std::span<const Aabb> within = {}) const;
  /// Smallest distance between any link and any obstacle [m]; 0 when touching; +∞ without
  /// obstacles.
  [[nodiscard]] double clearance(CollisionWorkspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Checks the straight segment q0 → q1 at joint-space `resolution` (max |Δq_j| between check
  /// points [rad|m]) in bisection order like OMPL's DiscreteMotionValidator; endpoints are
  /// checked too unless `check_endpoints` is false. Stops collision tests at the first hit but
  /// always completes the swept box.
  /// `link_swept`, if not empty (one box per link), receives each link's own swept box (the
  /// same union and inflation, link by link).
  [[nodiscard]] MotionCheck checkMotion(CollisionWorkspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& q0,
                                        const Eigen::Ref<const Eigen::VectorXd>& q1,
                                        double resolution, bool check_endpoints = true,
                                        std::span<Aabb> link_swept = {}) const;
  /// Number of check intervals checkMotion uses for a joint step dq at `resolution`:
  /// ceil(max_j |dq_j| / resolution), at least 1. Throws armplan::Error above
  /// kMaxCheckSegments (or for a resolution that is not finite and > 0).
  [[nodiscard]] static int checkSegments(const Eigen::Ref<const Eigen::VectorXd>& dq,
                                         double resolution);
  static constexpr int kMaxCheckSegments = 10'000'000;
  /// Union of the links' world boxes at q (forward kinematics left in ws.robot).
  [[nodiscard]] Aabb linkAabb(CollisionWorkspace& ws,
                              const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Bound on how far any point of the arm moves for a joint step δq [m].
  [[nodiscard]] double motionBound(const Eigen::Ref<const Eigen::VectorXd>& dq) const;
  /// Per link i: bound on how far any point of link i (and of its padding) moves for a joint
  /// step δq [m]; only joints 0..i move it. Each entry is at most motionBound(δq). `out` holds
  /// one entry per link.
  void linkMotionBounds(const Eigen::Ref<const Eigen::VectorXd>& dq, std::span<double> out) const;
  /// Second-order motion bounds of an arm whose joints are all revolute: over the straight
  /// motion q(s) = q + s·δq (s real), every point of padded link i stays within
  /// rate[i]·|s| + curvature[i]·s²/2 of its place at s = 0 [m], with rate from
  /// linkMotionRates at q and curvature[i] a bound on the points' second derivative in s
  /// anywhere (it depends on δq only). Returns false, leaving `curvature` untouched, if a joint
  /// is prismatic. One entry per link.
  bool linkMotionCurvature(const Eigen::Ref<const Eigen::VectorXd>& dq,
                           std::span<double> curvature) const;
  /// Per link i: the largest speed |dp/ds| of a point of padded link i for the motion
  /// q + s·δq at s = 0 [m per unit s], at the configuration whose forward kinematics `robot`
  /// holds (all joints revolute). One entry per link; with `links` (one entry per link), only
  /// the links with a nonzero entry get theirs (the others' are left as they are).
  void linkMotionRates(const Workspace& robot, const Eigen::Ref<const Eigen::VectorXd>& dq,
                       std::span<double> rate, std::span<const std::uint8_t> links = {}) const;
  /// Third-order motion bounds of an arm whose joints are all revolute: over the straight
  /// motion q(s) = q + s·δq (s real), every point of link i's segment (a capsule link: the
  /// padded capsule is the ball sum of that segment, so it stays within the same distance of
  /// its place) and of its padded shapes stays within
  /// rate[i]·|s| + accel[i]·s²/2 + jerk[i]·|s|³/6 of its place at s = 0 [m]. rate and accel
  /// come from linkMotionTaylor at q; jerk[i] bounds the third derivative anywhere: with W_m
  /// the sum of |δ_j| over joints 0..m and A_im a bound on the distance of the link's points
  /// from joint m's origin, jerk[i] = Σ_m A_im (W_m³ − W_{m−1}³). Returns false, leaving
  /// `jerk` untouched, if a joint is prismatic. One entry per link.
  bool linkMotionJerk(const Eigen::Ref<const Eigen::VectorXd>& dq, std::span<double> jerk) const;
  /// The rates and accelerations of linkMotionJerk at the configuration whose forward
  /// kinematics `robot` holds (per unit s): the largest |dp/ds| and |d²p/ds²| over the ends of a
  /// capsule link's segment or a shape link's frame origin; a shape link's rate adds its padded
  /// shapes' reach times Σ_j |δ_j| (the link frame turns at most that fast). With `links`, only
  /// the links with a nonzero entry get theirs.
  void linkMotionTaylor(const Workspace& robot, const Eigen::Ref<const Eigen::VectorXd>& dq,
                        std::span<double> rate, std::span<double> accel,
                        std::span<const std::uint8_t> links = {}) const;
  /// The check steps (a real number, a lower bound) over which rate·s + accel·s²/2 +
  /// jerk·s³/6 stays at most `slack` (linkMotionJerk); 0 if slack is not > 0.
  [[nodiscard]] static double stepsWithinCubic(double slack, double rate, double accel,
                                               double jerk) {
    if (!(slack > 0.0)) return 0.0;
    const double c1 = rate, c2 = 0.5 * accel, c3 = jerk / 6.0;
    auto g = [&](double x) { return ((c3 * x + c2) * x + c1) * x; };
    // Each term alone crosses the slack beyond the root of the convex increasing g; Newton
    // from there stays beyond it, and the chord from 0 crosses below it.
    double x = std::numeric_limits<double>::infinity();
    if (c1 > 0.0) x = slack / c1;
    if (c2 > 0.0) x = std::min(x, std::sqrt(slack / c2));
    if (c3 > 0.0 && !(c3 * x * x * x <= slack)) x = std::cbrt(slack / c3);  // a nearer one
    if (!std::isfinite(x)) return x;
    for (int it = 0; it < 4; ++it) x -= (g(x) - slack) / ((3.0 * c3 * x + 2.0 * c2) * x + c1);
    const double gx = g(x);
    return gx > slack ? x * (slack / gx) : x;
  }
  /// The check steps (at most `need`) over which every link with a nonzero entry in `links`
  /// (all when empty) moves less than its slack: per link the first-order bound slack / step,
  /// or where that falls short of `need` and `third`, the third-order one (stepsWithinCubic
  /// of rate, accel, jerk). −1 if a slack is not > 0. One entry per link in each span.
  [[nodiscard]] static double stepsWithinAllCubic(std::span<const double> slack,
                                                  std::span<const double> step, bool third,
                                                  std::span<const double> rate,
                                                  std::span<const double> accel,
                                                  std::span<const double> jerk, double need,
                                                  std::span<const std::uint8_t> links = {}) {
    double reach = need;
    for (size_t i = 0; i < slack.size(); ++i) {
      if (!links.empty() && !links[i]) continue;
      const double c = slack[i];
      if (!(c > 0.0)) return -1.0;
      double k = stepsWithin(c, step[i], false, 0.0, 0.0);
      if (third && k < need) {
        const double r = rate[i], a = accel[i], j = jerk[i];
        k = ((j * need / 6.0 + 0.5 * a) * need + r) * need <= c
                ? need
                : std::max(k, stepsWithinCubic(c, r, a, j));
      }
      reach = std::min(reach, k);
    }
    return reach;
  }
  /// Check steps (a real number) over which a link moves less than `slack` [m]: by the
  /// first-order bound `step` [m] per step, or, where it gives more and `second_order`, by
  /// rate·k + curvature·k²/2 (linkMotionRates, linkMotionCurvature). +∞ for a link that does
  /// not move.
  [[nodiscard]] static double stepsWithin(double slack, double step, bool second_order, double rate,
                                          double curvature) {
    double k = step > 0.0 ? slack / step : std::numeric_limits<double>::infinity();
    if (second_order) {
      const double root = rate + std::sqrt(rate * rate + 2.0 * curvature * slack);
      k = std::max(k, root > 0.0 ? 2.0 * slack / root : std::numeric_limits<double>::infinity());
    }
    return k;
  }
  /// The inverse of stepsWithin: how far a link moves over `steps` check steps [m], by the
  /// first-order bound step·steps or, where it is smaller and `second_order`,
  /// rate·steps + curvature·steps²/2.
  [[nodiscard]] static double movesWithin(double steps, double step, bool second_order, double rate,
                                          double curvature) {
    const double first = step * steps;
    return second_order ? std::min(first, (rate + 0.5 * curvature * steps) * steps) : first;
  }
  /// The check steps over which every link i moves less than slack[i] (stepsWithin), at most
  /// `cap`; −1 if some slack is not > 0. One entry per link in each span.
  [[nodiscard]] static double stepsWithinAll(std::span<const double> slack,
                                             std::span<const double> step, bool second_order,
                                             std::span<const double> rate,
                                             std::span<const double> curvature, double cap) {
    double reach = cap;
    for (size_t i = 0; i < slack.size(); ++i) {
      if (!(slack[i] > 0.0)) return -1.0;
      reach = std::min(reach, stepsWithin(slack[i], step[i], second_order, rate[i], curvature[i]));
    }
    return reach;
  }

 private:
  struct Impl;
  friend class CollisionWorkspace;
  // Forward kinematics and the link pieces' poses and world boxes; with `boxes_only`, the
  // world boxes only (the poses are left stale).
  void placeLinks(CollisionWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                  bool boxes_only = false) const;
  // From ws.robot's frames; with `links`, only the links with a nonzero entry (the others'
  // pieces are left stale).
  void placeCellPieces(CollisionWorkspace& ws, std::span<const std::uint8_t> links = {}) const;
  // How far link i's padded points reach from its frame's origin, beyond its segment [m].
  [[nodiscard]] double linkExtent(int i) const;
  // checkMotion: marks the points its clearance bounds clear around point s (links placed).
  void certifyAround(CollisionWorkspace& ws, int s, int segments) const;
  static constexpr size_t kBoundedObstacles = 64;  // more: FCL's broad phase alone
  // The placed cell pieces in map `map`'s frame (link i's from cell_first[i]; with `links`,
  // only those of the links with a nonzero entry).
  const detail::CellPiece* cellPiecesInMap(CollisionWorkspace& ws, size_t map,
                                           std::span<const std::uint8_t> links = {}) const;
  RobotModel model_;
  World world_;
  CheckerOptions options_;
  std::vector<double> reach_;  // per joint: max distance of the arm beyond it from its axis [m]
  std::vector<double> span_;   // per joint: |o_{i+1} − o_i| bound (joint i's link length) [m]
  double extent_ = 0.0;        // largest link radius or shape reach, padding included [m]
  // Per link: its capsule's radius with the padding (−1 if not a capsule), and the reach of its
  // shapes from its frame's origin with the padding (−1 if none) [m].
  std::vector<double> capsule_radius_, shape_reach_;
  bool revolute_ = true;  // every joint revolute
  std::unique_ptr<Impl> impl_;
};

}  // namespace armplan
