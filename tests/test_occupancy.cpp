// Sensed occupancy: scans mark their returns' cells and clear the cells their rays cross (the
// crossing cells by an exact slab test of every cell near the ray, not the traversal), maps are
// validated, the checker's octree touches what the same cells as boxes touch, and after 200
// random scans every roadmap flag equals a full re-check and the plan equals Dijkstra.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/collision/point_cloud_io.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"
#include "planner_oracle.hpp"

#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>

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
  // A large scan, traced on one thread and on two: the same map and differences.
  std::vector<Eigen::Vector3d> seed, points;
  for (int k = 0; k < 4000; ++k) seed.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.6);
  for (int k = 0; k < 30000; ++k) points.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.7);
  const Shape full = occupancyFromPoints(seed, 0.04);
  const ScanChange one = integrateScan(full, points, {0.1, 0.0, 0.05}, 0.8, 1);
  const ScanChange two = integrateScan(full, points, {0.1, 0.0, 0.05}, 0.8, 2);
  EXPECT_FALSE(one.added.empty());
  EXPECT_FALSE(one.removed.empty());
  EXPECT_EQ(one.map.voxels, two.map.voxels);
  EXPECT_EQ(one.added, two.added);
  EXPECT_EQ(one.removed, two.removed);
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

namespace {

/// `map`'s cells as FCL boxes, one obstacle each.
World cellBoxes(const Shape& map) {
  World boxes;
  for (size_t k = 0; k < map.voxels.size(); ++k) {
    Shape b;
    b.kind = Shape::Kind::Box;
    b.size = Eigen::Vector3d::Constant(map.voxel_size);
    b.pose = map.pose * Eigen::Translation3d(map.voxels[k]);
    boxes.obstacles.push_back({"b" + std::to_string(k), b});
  }
  return boxes;
}

}  // namespace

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
    World octree;
    octree.obstacles.push_back({"scan", map});
    const CollisionChecker a(arm, octree, {false, pad}), b(arm, cellBoxes(map), {false, pad});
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

namespace {

/// planar3 carrying tool shapes the checker tests against cells directly: a tilted box, a
/// sphere and a capsule beyond the last link.
RobotModel planar3WithTool() {
  RobotSpec spec = planar3().spec();
  Shape box, ball, rod;
  box.kind = Shape::Kind::Box;
  box.size = {0.12, 0.06, 0.09};
  box.pose = Eigen::Translation3d(0.08, 0.0, 0.02) *
             Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 0.5).normalized());
  ball.kind = Shape::Kind::Sphere;
  ball.radius = 0.05;
  ball.pose.translation() = Eigen::Vector3d(0.18, 0.03, 0.0);
  rod.kind = Shape::Kind::Capsule;
  rod.radius = 0.02;
  rod.length = 0.2;
  rod.pose = Eigen::Translation3d(0.1, -0.05, 0.0) *
             Eigen::AngleAxisd(1.2, Eigen::Vector3d(0.3, 1.0, 0.0).normalized());
  spec.tool_shapes = {box, ball, rod};
  return RobotModel(spec);
}

}  // namespace

// Capsule links and box, sphere and capsule tool pieces are tested against an occupancy map's
// cells directly (certain hits and misses from the centres' distances, an exact test in
// between): random maps of coarse and fine cells, posed anywhere, with the arm's links often just
// touching a cell, against the same cells as FCL boxes.
TEST(Occupancy, CapsulesTouchExactlyTheCellsFclBoxesTouch) {
  for (const RobotModel& arm : {planar3(), planar3WithTool()}) {
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int hits = 0, misses = 0;
    for (int trial = 0; trial < 60; ++trial) {
      const double h = trial % 3 == 0   ? 0.1
                       : trial % 3 == 1 ? 0.05
                                        : 0.02,
                   pad = 0.01 * (trial % 4);
      std::vector<Eigen::Vector3d> pts;
      for (int k = 0; k < 30; ++k) pts.push_back({0.9 * u(rng), 0.9 * u(rng), 0.08 * u(rng)});
      Shape map = occupancyFromPoints(pts, h);
      map.pose =
          Eigen::Translation3d(0.05 * u(rng), 0.05 * u(rng), 0.02 * u(rng)) *
          Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
      World octree;
      octree.obstacles.push_back({"scan", map});
      const CollisionChecker a(arm, octree, {false, pad}), b(arm, cellBoxes(map), {false, pad});
      ASSERT_TRUE(a.cellsOnly());
      EXPECT_FALSE(b.cellsOnly());
      CollisionWorkspace wa(a), wb(b);
      for (int k = 0; k < 400; ++k) {
        const Eigen::Vector3d q(3 * u(rng), 3 * u(rng), 3 * u(rng));
        const bool ca = a.inCollision(wa, q), cb = b.inCollision(wb, q);
        ASSERT_EQ(ca, cb) << "q = " << q.transpose() << " cell " << h << " padding " << pad;
        (ca ? hits : misses) += 1;
      }
    }
    EXPECT_GT(hits, 2000);
    EXPECT_GT(misses, 2000);
  }
}

// cellClearances: the same verdict as the checker, and per link a clearance that is one: with
// the padding grown by the smallest clearance the arm clears the cells (as FCL boxes), grown by
// that plus half a cell's diagonal it touches them (the bound is tight to that).
TEST(Occupancy, CellClearancesAreTightLowerBounds) {
  const RobotModel arm = planar3WithTool();
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<double> enough(3, std::numeric_limits<double>::infinity());
  std::vector<double> clearance(3);
  int hits = 0, bounded = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const double h = trial % 2 ? 0.05 : 0.03, pad = 0.01 * (trial % 3);
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < 25; ++k) pts.push_back({0.9 * u(rng), 0.9 * u(rng), 0.1 * u(rng)});
    Shape map = occupancyFromPoints(pts, h);
    map.pose = Eigen::Translation3d(0.05 * u(rng), 0.05 * u(rng), 0.0) *
               Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1.0).normalized());
    World octree;
    octree.obstacles.push_back({"scan", map});
    const World boxes = cellBoxes(map);
    const CollisionChecker a(arm, octree, {false, pad}), b(arm, boxes, {false, pad});
    CollisionWorkspace wa(a), wb(b);
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d q(3 * u(rng), 3 * u(rng), 3 * u(rng));
      forwardKinematics(arm, wa.robot, q);
      const bool hit = a.cellClearances(wa, enough, clearance);
      ASSERT_EQ(hit, b.inCollision(wb, q)) << "q = " << q.transpose();
      if (hit) {
        ++hits;
        continue;
      }
      const double c = *std::min_element(clearance.begin(), clearance.end());
      ASSERT_GT(c, 0.0);
      // Finite `enough` and `beyond`: the same bound where it is below enough, at least enough
      // elsewhere, never above beyond.
      std::vector<double> e(3), far(3), capped(3);
      std::mt19937_64 caps(static_cast<std::uint64_t>(100 * trial + k));
      for (size_t i = 0; i < 3; ++i) {
        e[i] = 0.1 * (1.0 + u(caps));
        far[i] = e[i] * (1.5 + u(caps));
      }
      ASSERT_FALSE(a.cellClearances(wa, e, capped, {}, far));
      for (size_t i = 0; i < 3; ++i) {
        EXPECT_LE(capped[i], std::max(e[i], far[i]) + 1e-12) << "link " << i;
        EXPECT_LE(capped[i], clearance[i] + 1e-12) << "link " << i;
        EXPECT_GE(capped[i], std::min(clearance[i], e[i]) - 1e-12) << "link " << i;
      }
      // Rounded pieces only below: a box grown on every side also grows at its corners.
      const CollisionChecker below(planar3(), boxes, {false, pad + c - 1e-7});
      CollisionWorkspace wl(below);
      const CollisionChecker above(arm, boxes, {false, pad + c + 0.5 * std::sqrt(3.0) * h + 1e-7});
      CollisionWorkspace wh(above);
      EXPECT_TRUE(above.inCollision(wh, q)) << "q = " << q.transpose() << " bound " << c;
      if (std::min({clearance[0], clearance[1]}) == c) {  // a capsule link's bound is the least
        EXPECT_FALSE(below.inCollision(wl, q)) << "q = " << q.transpose() << " bound " << c;
      }
      ++bounded;
    }
  }
  EXPECT_GT(hits, 50);
  EXPECT_GT(bounded, 100);
}

namespace {

/// 200 random scans into a roadmap of `arm`: after each, every flag equals a fresh full
/// re-check and the plan equals Dijkstra's.
void randomScansMatchAFullRecheck(const RobotModel& arm) {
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
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("200 scans: %d cells added, %d removed; %d edges blocked, %d freed\n", added, removed,
              blocked, freed);
  EXPECT_GT(blocked, 100);
  EXPECT_GT(freed, 100);
  EXPECT_GT(added, 100);
  EXPECT_GT(removed, 100);
  EXPECT_THROW((void)s.integrateScan("nothing", {}, Eigen::Vector3d::Zero()), Error);
}

}  // namespace

TEST(Occupancy, RandomScansMatchAFullRecheckAndDijkstra) {
  randomScansMatchAFullRecheck(planar3());
}

// The same with tool shapes (box, sphere, capsule) on the last link: every piece is tested
// against the cells directly, in the re-check and in the full check alike.
TEST(Occupancy, RandomScansWithToolShapesMatchAFullRecheck) {
  randomScansMatchAFullRecheck(planar3WithTool());
}

namespace {

std::string tempFile(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::temp_directory_path() / "armplan_occupancy_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

}  // namespace

TEST(Occupancy, PointCloudAndOctomapFilesAreRead) {
  const std::vector<Eigen::Vector3d> pts = {{0.1, 0.2, 0.3}, {-0.5, 0.25, 1.0}, {0.0, 0.0, -0.125}};
  // .xyz: comments and blank lines skipped; a malformed line names the file and line.
  const auto xyz =
      loadPointCloud(tempFile("a.xyz", "# scan\n0.1 0.2 0.3\n\n-0.5 0.25 1\n0 0 -0.125\n"));
  ASSERT_EQ(xyz.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(xyz[k].isApprox(pts[k]));
  try {
    (void)loadPointCloud(tempFile("b.xyz", "0 0 0\n1 2\n"));
    ADD_FAILURE() << "a malformed line was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.xyz:2: expected three numbers"), std::string::npos)
        << e.what();
  }
  // .ply, ASCII (with an extra property) and binary little-endian (double).
  const auto ascii = loadPointCloud(
      tempFile("c.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nproperty uchar red\nend_header\n0.1 0.2 0.3 9\n-0.5 0.25 1 9\n0 "
               "0 -0.125 9\n"));
  ASSERT_EQ(ascii.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(ascii[k].isApprox(pts[k], 1e-6));
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  for (const auto& p : pts) bin.append(reinterpret_cast<const char*>(p.data()), 24);
  const auto binary = loadPointCloud(tempFile("d.ply", bin));
  ASSERT_EQ(binary.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(binary[k], pts[k]);
  EXPECT_THROW((void)loadPointCloud(tempFile("e.ply", bin.substr(0, bin.size() - 5))), Error);
  EXPECT_THROW((void)loadPointCloud(tempFile("f.pcd", "x")), Error);
  // An OctoMap written by OctoMap (pruned: a full 2 × 2 × 2 block is one inner leaf) reads back as
  // the same cells as the points voxelized.
  octomap::OcTree tree(0.05);
  std::vector<Eigen::Vector3d> cells;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        cells.push_back({0.025 + 0.05 * a, 0.025 + 0.05 * b, 0.025 + 0.05 * c});
  cells.push_back({0.41, -0.31, 0.21});
  for (const auto& c : cells) tree.updateNode(octomap::point3d(c.x(), c.y(), c.z()), true);
  tree.updateNode(octomap::point3d(0.9, 0.9, 0.9), false);  // free: not an obstacle
  tree.prune();
  const auto dir = std::filesystem::temp_directory_path() / "armplan_occupancy_test";
  ASSERT_TRUE(tree.writeBinary((dir / "g.bt").string()));
  ASSERT_TRUE(tree.write((dir / "h.ot").string()));
  const Shape want = occupancyFromPoints(cells, 0.05);
  EXPECT_EQ(loadOctomap((dir / "g.bt").string()).voxels, want.voxels);
  EXPECT_EQ(loadOctomap((dir / "h.ot").string()).voxels, want.voxels);
  EXPECT_THROW((void)loadOctomap(tempFile("i.bt", "not an octree")), Error);
}

TEST(Occupancy, ScenarioKeysAndEvents) {
  const std::string head =
      "name: t\nrobot: {lengths: [0.5, 0.4], masses: [1, 1]}\nstart: {q: [0, 0]}\n"
      "goal: {q: [1, 1]}\n";
  const Scenario s = parseScenario(
      head +
          "obstacles:\n  - {name: cam, shape: point_cloud, resolution: 0.05, points: [[1, 1, 0], "
          "[1.01, 1.01, 0]]}\nevents:\n  - {name: look, at: {path_index: 1}, sense_cloud: "
          "{obstacle: "
          "cam, points: [[0.61, 0.61, 0.01]], origin: [2, 2, 0], max_range: 3}}\n",
      "t.yaml");
  ASSERT_EQ(s.world.obstacles.size(), 1u);
  EXPECT_EQ(s.world.obstacles[0].shape.kind, Shape::Kind::Occupancy);
  EXPECT_EQ(s.world.obstacles[0].shape.voxels.size(), 1u);
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].effect.kind, EventEffect::Kind::SenseCloud);
  EXPECT_EQ(s.events[0].effect.points.size(), 1u);
  auto fails = [&](const std::string& body, const std::string& what) {
    try {
      (void)parseScenario(head + body, "bad.yaml");
      ADD_FAILURE() << "accepted: " << body;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("obstacles: [{name: c, shape: point_cloud, points: [[0, 0, 0]]}]\n", "resolution");
  fails(
      "obstacles: [{name: c, shape: point_cloud, resolution: 0.05, points: [[0, 0, 0]], size: [1, "
      "1, 1]}]\n",
      "not used by shape");
  fails("hazards: [{name: z, shape: point_cloud, resolution: 0.05, points: []}]\n",
        "is an obstacle shape");
  fails("obstacles: [{name: c, shape: point_cloud, resolution: 0.05, file: nothing.xyz}]\n",
        "bad.yaml:");
  // A scan into an obstacle that is not a map is refused when it fires.
  World w;
  w.obstacles.push_back(s.world.obstacles[0]);
  w.obstacles.back().name = "b";
  w.obstacles.back().shape = Shape{};
  w.obstacles.back().shape.size = Eigen::Vector3d::Ones();
  EventEffect e = s.events[0].effect;
  e.target = "b";
  EXPECT_THROW(applyEffect(w, e), Error);
  World ok = s.world;
  applyEffect(ok, s.events[0].effect);  // the scan: its return's cell marked, the ray clears
  EXPECT_EQ(ok.obstacles[0].shape.voxels.size(), 1u);
  EXPECT_NEAR(ok.obstacles[0].shape.voxels[0].x(), 0.625, 1e-12);
}
