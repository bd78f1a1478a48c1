// Sensed occupancy: scans mark their returns' cells and clear the cells their rays cross (the
// crossing cells by an exact slab test of every cell near the ray, not the traversal), maps are
// validated, the checker's octree touches what the same cells as boxes touch, and after 200
// random scans every roadmap flag equals a full re-check and the plan equals Dijkstra.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "planner_oracle.hpp"

using namespace armplan;

namespace {

using Cell = std::array<long, 3>;

Cell cellOf(const Eigen::Vector3d& p, double s) {
  return {static_cast<long>(std::floor(p.x() / s)), static_cast<long>(std::floor(p.y() / s)),
          static_cast<long>(std::floor(p.z() / s))};
}

std::set<Cell> cellsOf(const std::vector<Eigen::Vector3d>& centres, double s) {
  std::set<Cell> out;
  for (const auto& c : centres) out.insert(cellOf(c, s));
  return out;
}

/// The cells whose interior the segment a → b crosses for a length of at least `eps` (by slabs),
/// and those it touches at all (length > −eps): a traversal must return all of the first and
/// only cells of the second.
void segmentCells(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s, double eps,
                  std::set<Cell>& must, std::set<Cell>& may) {
  const Cell lo = cellOf(a.cwiseMin(b), s), hi = cellOf(a.cwiseMax(b), s);
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  for (long x = lo[0] - 1; x <= hi[0] + 1; ++x)
    for (long y = lo[1] - 1; y <= hi[1] + 1; ++y)
      for (long z = lo[2] - 1; z <= hi[2] + 1; ++z) {
        double t0 = 0.0, t1 = 1.0;
        const long k[3] = {x, y, z};
        for (int i = 0; i < 3; ++i) {
          const double c0 = static_cast<double>(k[i]) * s, c1 = c0 + s;
          if (std::abs(d[i]) < 1e-15) {
            if (a[i] < c0 || a[i] >= c1) t1 = -1.0;
            continue;
          }
          double u0 = (c0 - a[i]) / d[i], u1 = (c1 - a[i]) / d[i];
          if (u0 > u1) std::swap(u0, u1);
          t0 = std::max(t0, u0);
          t1 = std::min(t1, u1);
        }
        const double inside = (t1 - t0) * len;
        if (inside > eps) must.insert({x, y, z});
        if (inside > -eps) may.insert({x, y, z});
      }
}

Shape emptyMap(double s) {
  Shape m;
  m.kind = Shape::Kind::Occupancy;
  m.voxel_size = s;
  return m;
}

RobotModel planar3() {
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  return RobotModel(spec);
}

}  // namespace

TEST(Occupancy, ScansMarkReturnsAndClearTheCellsTheirRaysCross) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const double s = trial % 2 ? 0.05 : 0.037;
    // A map full of cells around the scan, then one scan of a few returns.
    std::vector<Eigen::Vector3d> seed;
    for (int k = 0; k < 3000; ++k) seed.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.6);
    const Shape before = occupancyFromPoints(seed, s);
    const Eigen::Vector3d origin(u(rng) * 0.5, u(rng) * 0.5, u(rng) * 0.5);
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k < 5; ++k) points.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.7);
    const ScanChange c = integrateScan(before, points, origin);
    // Expected: (before ∖ crossed) ∪ returns, crossed cells up to ambiguity at grazing contact.
    std::set<Cell> must, may, hits;
    for (const auto& p : points) {
      segmentCells(origin, p, s, 1e-9, must, may);
      hits.insert(cellOf(p, s));
    }
    const std::set<Cell> old = cellsOf(before.voxels, s), now = cellsOf(c.map.voxels, s);
    for (const Cell& k : hits) EXPECT_TRUE(now.contains(k)) << "a return's cell is occupied";
    for (const Cell& k : old) {
      if (hits.contains(k)) continue;
      if (must.contains(k)) {
        EXPECT_FALSE(now.contains(k)) << "a crossed cell is cleared";
      }
      if (!may.contains(k)) {
        EXPECT_TRUE(now.contains(k)) << "an untouched cell stays";
      }
    }
    for (const Cell& k : now) EXPECT_TRUE(old.contains(k) || hits.contains(k));
    // added / removed are the differences, and the map is a valid occupancy shape.
    std::set<Cell> added, removed;
    for (const Cell& k : now)
      if (!old.contains(k)) added.insert(k);
    for (const Cell& k : old)
      if (!now.contains(k)) removed.insert(k);
    EXPECT_EQ(cellsOf(c.added, s), added);
    EXPECT_EQ(cellsOf(c.removed, s), removed);
    EXPECT_NO_THROW(validateShape(c.map, "map"));
  }
  // A return beyond max_range clears its ray up to the range and marks nothing.
  const ScanChange far = integrateScan(occupancyFromPoints({{0.95, 0.01, 0.01}}, 0.1),
                                       {{2.05, 0.01, 0.01}}, {0.01, 0.01, 0.01}, 1.0);
  EXPECT_TRUE(far.map.voxels.empty());
  EXPECT_EQ(far.removed.size(), 1u);
}

TEST(Occupancy, MapsAreValidatedAndOnlyObstacles) {
  const Shape m =
      occupancyFromPoints({{0.33, 0.02, 0.01}, {0.32, 0.01, 0.05}, {-0.2, 0.5, 0.1}}, 0.1);
  ASSERT_EQ(m.voxels.size(), 2u);  // two points share a cell
  EXPECT_TRUE(m.voxels[0].isApprox(Eigen::Vector3d(-0.15, 0.55, 0.15)));
  Shape bad = m;
  bad.voxels[0].x() += 0.01;
  EXPECT_THROW(validateShape(bad, "m"), Error);  // off the grid
  bad = m;
  std::swap(bad.voxels[0], bad.voxels[1]);
  EXPECT_THROW(validateShape(bad, "m"), Error);  // not ascending
  bad = m;
  bad.voxel_size = 0.0;
  EXPECT_THROW(validateShape(bad, "m"), Error);
  EXPECT_THROW((void)occupancyFromPoints({{std::nan(""), 0, 0}}, 0.1), Error);
  EXPECT_THROW((void)integrateScan(m, {{0, 0, 0}}, {1e9, 0, 0}), Error);
  RobotSpec spec = planarArm({0.5, 0.4}, {1.0, 1.0});
  spec.tool_shapes.push_back(m);
  EXPECT_THROW(RobotModel{spec}, Error);
  World w;
  w.hazards.push_back({"zone", m, 2.0, false});
  EXPECT_THROW(CollisionChecker(planar3(), w), Error);
}

TEST(Occupancy, TheOctreeTouchesWhatTheSameCellsAsBoxesTouch) {
  const RobotModel arm = planar3();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double pad : {0.0, 0.02}) {
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < 40; ++k) pts.push_back({u(rng), u(rng), 0.1 * u(rng)});
    Shape map = occupancyFromPoints(pts, 0.06);
    map.pose =
        Eigen::Translation3d(0.01, -0.02, 0.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
    World octree, boxes;
    octree.obstacles.push_back({"scan", map});
    for (size_t k = 0; k < map.voxels.size(); ++k) {
      Shape b;
      b.kind = Shape::Kind::Box;
      b.size = Eigen::Vector3d::Constant(map.voxel_size);
      b.pose = map.pose * Eigen::Translation3d(map.voxels[k]);
      boxes.obstacles.push_back({"b" + std::to_string(k), b});
    }
    const CollisionChecker a(arm, octree, {false, pad}), b(arm, boxes, {false, pad});
    CollisionWorkspace wa(a), wb(b);
    int hits = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d q(3 * u(rng), 3 * u(rng), 3 * u(rng));
      const bool va = a.isValid(wa, q), vb = b.isValid(wb, q);
      ASSERT_EQ(va, vb) << "q = " << q.transpose() << " padding " << pad;
      hits += va ? 0 : 1;
    }
    EXPECT_GT(hits, 100);
    EXPECT_LT(hits, 1900);
  }
}

TEST(Occupancy, RandomScansMatchAFullRecheckAndDijkstra) {
  const RobotModel arm = planar3();
  MotionPlannerOptions opt;
  opt.roadmap.nodes = 60;
  opt.roadmap.k = 5;
  World w;
  w.obstacles.push_back({"scan", emptyMap(0.05)});
  MotionPlanner s(arm, nullptr, w, Eigen::Vector3d(-2.0, 0.5, 0.3),
                  Eigen::Vector3d(-0.3, -0.6, 0.4), opt);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Workspace ws(arm);
  int blocked = 0, freed = 0, added = 0, removed = 0;
  for (int scan = 0; scan < 200; ++scan) {
    // What a sensor on either side sees: a small object somewhere in the arm's reach (a cluster
    // of returns, half of the time on an arm's link at a roadmap configuration: near misses),
    // and the far wall behind it, whose rays sweep the workspace and clear what has moved.
    std::vector<Eigen::Vector3d> points;
    const double side = rng() % 2 ? 1.0 : -1.0;
    Eigen::Vector3d centre(u(rng), u(rng), 0.0);
    if (rng() % 2) {
      forwardKinematics(arm, ws, s.roadmap().configs.col(static_cast<long>(rng() % 60)));
      const size_t link = rng() % 3;
      centre = ws.o[link] + 0.5 * (u(rng) + 1.0) * (ws.o[link + 1] - ws.o[link]);
    }
    const double radius = 0.03 + 0.05 * (u(rng) + 1.0);
    const int n = 5 + static_cast<int>(rng() % 30);
    for (int k = 0; k < n; ++k)
      points.push_back(centre + radius * Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng)));
    for (int k = 0; k < 30; ++k) points.push_back({1.6 * u(rng), -side * 1.8, 0.05 * u(rng)});
    const Eigen::Vector3d origin(1.3 * u(rng), side * 1.5, 0.0);
    const double range = scan % 7 == 0 ? 2.5 : std::numeric_limits<double>::infinity();
    const WorldUpdate up = s.integrateScan("scan", points, origin, range);
    blocked += static_cast<int>(up.edges_blocked.size());
    freed += static_cast<int>(up.edges_freed.size());
    added += up.voxels_added;
    removed += up.voxels_removed;
    if (scan % 3 == 0) (void)s.setStart(static_cast<NodeId>(rng() % 60));
    const PlanResult p = s.plan();
    const double truth = test::dijkstraCost(s);
    if (std::isinf(truth)) {
      EXPECT_EQ(p.status, PlanStatus::NoPath);
    } else {
      ASSERT_TRUE(p.found());
      EXPECT_NEAR(p.cost, truth, 1e-9 * std::max(1.0, truth));
    }
    test::expectLikeFresh(s, "scan " + std::to_string(scan));
    if (HasFatalFailure()) return;
  }
  std::printf("200 scans: %d cells added, %d removed; %d edges blocked, %d freed\n", added, removed,
              blocked, freed);
  EXPECT_GT(blocked, 100);
  EXPECT_GT(freed, 100);
  EXPECT_GT(added, 100);
  EXPECT_GT(removed, 100);
  EXPECT_THROW((void)s.integrateScan("nothing", {}, Eigen::Vector3d::Zero()), Error);
}
