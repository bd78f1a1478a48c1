// PRM roadmaps: validity of nodes and edges (dense re-check), swept boxes, connectivity,
// determinism across thread counts, samplers, IK, hazards, costs vs the heuristic bound, files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <set>
#include <tuple>

#include <ompl/util/Console.h>

#include "armplan/error.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/inverse_kinematics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/search/heuristics.hpp"

using namespace armplan;

namespace {

Obstacle boxAt(const std::string& name, double x, double y, double sx, double sy) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::Box;
  o.shape.pose = Eigen::Translation3d(x, y, 0.0) * Eigen::Isometry3d::Identity();
  o.shape.size = Eigen::Vector3d(sx, sy, 1.0);
  return o;
}

World clutter() {
  World w;
  w.obstacles.push_back(boxAt("left", -0.8, 0.6, 0.3, 0.4));
  w.obstacles.push_back(boxAt("right", 0.9, 0.2, 0.2, 0.6));
  Obstacle tri;
  tri.name = "tri";
  tri.shape.kind = Shape::Kind::Prism;
  tri.shape.polygon = {{-0.2, 1.0}, {0.3, 1.0}, {0.05, 1.4}};
  tri.shape.height = 1.0;
  w.obstacles.push_back(tri);
  return w;
}

RobotModel planar3() {
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.03);
  for (auto& j : spec.joints) {
    j.limits.velocity = 3.0;  // short edges keep the energy tests quick
    j.limits.acceleration = 6.0;
  }
  return RobotModel(spec);
}

int reachable(const Roadmap& rm, NodeId from) {
  std::vector<char> seen(static_cast<size_t>(rm.numNodes()), 0);
  std::queue<NodeId> q;
  q.push(from);
  seen[static_cast<size_t>(from)] = 1;
  int count = 1;
  while (!q.empty()) {
    const NodeId u = q.front();
    q.pop();
    for (const Arc& a : rm.graph.successors(u))
      if (rm.collision_free[static_cast<size_t>(a.edge)] && !seen[static_cast<size_t>(a.node)]) {
        seen[static_cast<size_t>(a.node)] = 1;
        ++count;
        q.push(a.node);
      }
  }
  return count;
}

EdgeSimulator thesisSim(const RobotModel& arm,
                        EnergyEvaluation evaluation = EnergyEvaluation::Eager) {
  SimulationParams sp;
  sp.dt = 2e-3;
  sp.evaluation = evaluation;
  return EdgeSimulator(
      arm,
      std::vector<MotorParams>(static_cast<size_t>(arm.dof()), motorPreset(MotorPreset::Thesis)),
      {}, sp);
}

}  // namespace

TEST(Roadmap, BuildingLeavesOmplsProcessWideLogLevelAlone) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, {});
  PrmParams p;
  p.nodes = 30;
  for (const ompl::msg::LogLevel level : {ompl::msg::LOG_DEBUG, ompl::msg::LOG_ERROR}) {
    ompl::msg::setLogLevel(level);
    (void)buildRoadmap(checker, p, {});
    EXPECT_EQ(ompl::msg::getLogLevel(), level);
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_INFO);
}

TEST(Roadmap, FreeSpaceRoadmapIsConnected) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, {});
  PrmParams p;
  p.nodes = 300;
  const Roadmap rm = buildRoadmap(checker, p, {});
  EXPECT_EQ(rm.numNodes(), 300);
  EXPECT_GE(rm.numEdges(), 2 * 300 * 10 / 2);
  EXPECT_EQ(reachable(rm, 0), rm.numNodes());
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    EXPECT_EQ(rm.reverse[static_cast<size_t>(rm.reverse[static_cast<size_t>(e)])], e);
    EXPECT_EQ(rm.graph.source(rm.reverse[static_cast<size_t>(e)]), rm.graph.target(e));
  }
}

TEST(Roadmap, EdgesSurviveADenseRecheckAndSweptBoxesHoldTheLinks) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  CollisionWorkspace ws(checker);
  PrmParams p;
  p.nodes = 150;
  p.seed = 9;
  const Roadmap rm = buildRoadmap(checker, p, {});
  int free_edges = 0, blocked = 0;
  for (int i = 0; i < rm.numNodes(); ++i) EXPECT_TRUE(checker.isValid(ws, rm.configs.col(i)));
  // Nodes keep the conservative padding's clearance.
  for (int i = 0; i < rm.numNodes(); ++i)
    EXPECT_GE(checker.clearance(ws, rm.configs.col(i)),
              motionPadding(checker, p.resolution) - 1e-9);
  for (EdgeId e = 0; e < rm.numEdges(); e += 2) {
    const auto i = static_cast<size_t>(e);
    const Eigen::VectorXd a = rm.configs.col(rm.graph.source(e)),
                          b = rm.configs.col(rm.graph.target(e));
    if (!rm.collision_free[i]) {
      ++blocked;
      continue;
    }
    ++free_edges;
    const MotionCheck dense = checker.checkMotion(ws, a, b, p.resolution / 20.0);
    EXPECT_TRUE(dense.valid) << "edge " << e;
    for (int k = 0; k <= 50; ++k)
      ASSERT_TRUE(rm.swept[i].contains(checker.linkAabb(ws, a + (b - a) * (k / 50.0)), 1e-12));
  }
  EXPECT_GT(free_edges, 100);
  EXPECT_GT(blocked, 10);  // the obstacles do cut connections
}

TEST(Roadmap, SameSeedSameRoadmapForAnyThreadCount) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  const EdgeSimulator sim = thesisSim(arm);
  PrmParams p;
  p.nodes = 30;
  p.seed = 4;
  Eigen::VectorXd start(3);
  start << -0.4, 0.0, 0.0;
  p.threads = 1;
  const Roadmap a = buildRoadmap(checker, p, {start}, &sim);
  p.threads = 2;
  const Roadmap b = buildRoadmap(checker, p, {start}, &sim);
  p.threads = 0;
  const Roadmap c = buildRoadmap(checker, p, {start}, &sim);
  for (const Roadmap* r : {&b, &c}) {
    ASSERT_EQ(r->numNodes(), a.numNodes());
    ASSERT_EQ(r->numEdges(), a.numEdges());
    EXPECT_EQ(r->configs, a.configs);
    EXPECT_EQ(r->energy, a.energy);
    EXPECT_EQ(r->cost, a.cost);
    EXPECT_EQ(r->collision_free, a.collision_free);
    for (EdgeId e = 0; e < a.numEdges(); ++e) EXPECT_EQ(r->graph.target(e), a.graph.target(e));
  }
  EXPECT_EQ(a.configs.col(0), start);
  p.seed = 5;
  const Roadmap d = buildRoadmap(checker, p, {start}, &sim);
  EXPECT_NE(d.configs, a.configs);
}

TEST(Roadmap, CostsAreDirectedAndNeverBelowTheConsistentHeuristic) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  const EdgeSimulator sim = thesisSim(arm);
  PrmParams p;
  p.nodes = 30;
  CostWeights w;
  w.energy = 1e-6;
  w.length = 0.5;
  const Roadmap rm = buildRoadmap(checker, p, {}, &sim, w);
  const Heuristic h =
      energyBoundHeuristic(rm.potential, rm.configs, w.energy, w.length, sim.energyBoundFactor());
  int finite = 0, asymmetric = 0;
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    const NodeId u = rm.graph.source(e), v = rm.graph.target(e);
    EXPECT_GE(rm.cost[i], h(u, v)) << "edge " << e;
    if (!std::isfinite(rm.cost[i])) {
      EXPECT_TRUE(!rm.collision_free[i] || !std::isfinite(rm.energy[i]));
      continue;
    }
    ++finite;
    EXPECT_GT(rm.energy[i], 0.0);
    if (std::abs(rm.cost[i] - rm.cost[static_cast<size_t>(rm.reverse[i])]) > 1e-9 * rm.cost[i])
      ++asymmetric;
  }
  EXPECT_GT(finite, 60);
  EXPECT_GT(asymmetric, finite * 9 / 10);  // lifting costs more than lowering
}

TEST(Roadmap, SamplersProduceValidNodes) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  CollisionWorkspace ws(checker);
  for (SamplerKind s : {SamplerKind::Uniform, SamplerKind::Gaussian, SamplerKind::ObstacleBased,
                        SamplerKind::BridgeTest, SamplerKind::Halton, SamplerKind::Beta}) {
    PrmParams p;
    p.sampler = s;
    p.nodes = 40;
    const Roadmap rm = buildRoadmap(checker, p, {});
    EXPECT_GE(rm.numNodes(), s == SamplerKind::BridgeTest ? 5 : 40) << toString(s);
    for (int i = 0; i < rm.numNodes(); ++i) EXPECT_TRUE(checker.isValid(ws, rm.configs.col(i)));
    EXPECT_EQ(samplerFromName(toString(s)), s);
  }
  // Beta(½, ½) piles samples near the joint limits: the outer 10 % bands hold ~41 %.
  const CollisionChecker free_space(arm, {});
  PrmParams p;
  p.sampler = SamplerKind::Beta;
  p.nodes = 2000;
  p.k = 1;
  const Roadmap rm = buildRoadmap(free_space, p, {});
  int outer = 0;
  for (int i = 0; i < rm.numNodes(); ++i) {
    const double u = (rm.configs(0, i) + M_PI) / (2 * M_PI);
    outer += (u < 0.1 || u > 0.9) ? 1 : 0;
  }
  EXPECT_NEAR(outer / 2000.0, 0.4097, 0.04);
  EXPECT_THROW((void)samplerFromName("sobol"), Error);
}

TEST(Roadmap, TipThinningKeepsOneNodePerCell) {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, {});
  PrmParams p;
  p.nodes = 500;
  p.tip_cell = 0.25;
  p.attempts_per_node = 20;
  const Roadmap rm = buildRoadmap(checker, p, {});
  std::set<std::tuple<long, long, long>> cells;
  for (int i = 0; i < rm.numNodes(); ++i) {
    const Eigen::Vector3d c = rm.tips.col(i) / 0.25;
    EXPECT_TRUE(cells
                    .insert({std::lround(std::floor(c.x())), std::lround(std::floor(c.y())),
                             std::lround(std::floor(c.z()))})
                    .second);
  }
  EXPECT_LT(rm.numNodes(), 500);  // the reachable disc of radius 1.2 m has ~75 cells
  EXPECT_GT(rm.numNodes(), 40);
}

TEST(Roadmap, InverseKinematicsFindsACollisionFreeSolution) {
  std::mt19937_64 rng(2);
  for (const RobotSpec& spec : {planarArm({0.5, 0.4, 0.3}, {1, 1, 1}, 0.03), puma560()}) {
    const RobotModel arm(spec);
    const CollisionChecker checker(arm, {});
    Workspace ws(arm);
    for (int t = 0; t < 5; ++t) {
      Eigen::VectorXd q(arm.dof());
      for (int j = 0; j < arm.dof(); ++j)
        q[j] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      const Eigen::Vector3d target = tipPose(arm, ws, q).translation();
      const auto sol = inverseKinematics(checker, target, Eigen::VectorXd::Zero(arm.dof()));
      ASSERT_TRUE(sol.has_value()) << spec.name;
      EXPECT_LT((tipPose(arm, ws, *sol).translation() - target).norm(), 1e-4);
    }
    // Out of reach.
    EXPECT_FALSE(
        inverseKinematics(checker, Eigen::Vector3d(10, 0, 0), Eigen::VectorXd::Zero(arm.dof())));
  }
}

TEST(Roadmap, HazardZonesMultiplyOrForbidEdges) {
  const RobotModel arm = planar3();
  World w;
  HazardZone hot;
  hot.name = "hot";
  hot.shape.kind = Shape::Kind::Prism;
  hot.shape.polygon = {{0.6, -0.2}, {1.0, -0.2}, {0.8, 0.2}};
  hot.shape.height = 1.0;
  hot.multiplier = 3.0;
  HazardZone no;
  no = hot;
  no.name = "no";
  no.forbidden = true;
  no.shape.polygon = {{-1.0, -0.2}, {-0.6, -0.2}, {-0.8, 0.2}};
  w.hazards = {hot, no};
  const CollisionChecker checker(arm, w);
  PrmParams p;
  p.nodes = 120;
  CostWeights cw;
  cw.energy = 0.0;
  cw.length = 1.0;
  const Roadmap rm = buildRoadmap(checker, p, {}, nullptr, cw);
  int hot_edges = 0, forbidden = 0;
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    if (rm.hazard[i] == 3.0) {
      ++hot_edges;
      EXPECT_NEAR(rm.cost[i], 3.0 * rm.length[i], 1e-12);
    } else if (std::isinf(rm.hazard[i])) {
      ++forbidden;
      EXPECT_TRUE(std::isinf(rm.cost[i]));
    } else {
      EXPECT_EQ(rm.hazard[i], 1.0);
      EXPECT_NEAR(rm.cost[i], rm.length[i], 1e-12);
    }
  }
  EXPECT_GT(hot_edges, 0);
  EXPECT_GT(forbidden, 0);
}

TEST(Roadmap, ThinForbiddenZonesAreCheckedWithTheRoadmapsPadding) {
  // A 2 mm light curtain at x = 0.7, forbidden, on a roadmap checked at a coarse resolution:
  // every edge whose motion crosses it (a dense check of the bare arm against it) is forbidden,
  // also those whose check points all lie on one side of it (thin links, so there are some).
  RobotSpec spec = planarArm({0.5, 0.4, 0.3}, {2.0, 1.5, 1.0}, 0.005);
  const RobotModel arm(spec);
  HazardZone curtain;
  curtain.name = "curtain";
  curtain.forbidden = true;
  curtain.shape.kind = Shape::Kind::Box;
  curtain.shape.size = Eigen::Vector3d(0.002, 3.0, 1.0);
  curtain.shape.pose = Eigen::Translation3d(0.7, 0.0, 0.0) * Eigen::Isometry3d::Identity();
  World w;
  w.hazards = {curtain};
  const CollisionChecker checker(arm, w);
  PrmParams p;
  p.nodes = 300;
  p.k = 15;
  p.resolution = 0.3;
  CostWeights cw;
  cw.energy = 0.0;
  cw.length = 1.0;
  const Roadmap rm = buildRoadmap(checker, p, {}, nullptr, cw);
  World as_obstacle;
  as_obstacle.obstacles.push_back({"curtain", curtain.shape});
  const CollisionChecker bare(arm, as_obstacle);
  CollisionWorkspace ws(bare);
  int crossing = 0, between_check_points = 0;
  for (EdgeId e = 0; e < rm.numEdges(); e += 2) {
    const auto i = static_cast<size_t>(e);
    const Eigen::VectorXd a = rm.configs.col(rm.graph.source(e)),
                          b = rm.configs.col(rm.graph.target(e));
    if (bare.checkMotion(ws, a, b, p.resolution / 50).valid) continue;
    ++crossing;
    between_check_points += bare.checkMotion(ws, a, b, p.resolution).valid;
    EXPECT_TRUE(std::isinf(rm.hazard[i]) && std::isinf(rm.hazard[i + 1])) << "edge " << e;
    EXPECT_TRUE(std::isinf(rm.cost[i])) << "edge " << e;
  }
  EXPECT_GT(crossing, 20);
  EXPECT_GT(between_check_points, 3);  // an unpadded sampled check would miss these
  // The same through updateHazards with the roadmap checker's padding.
  Roadmap copy = rm;
  std::vector<EdgeId> all(static_cast<size_t>(rm.numEdges()));
  std::iota(all.begin(), all.end(), 0);
  updateHazards(copy, arm, roadmapChecker(checker, p)->options().padding, w.hazards, all,
                p.resolution);
  EXPECT_EQ(copy.hazard, rm.hazard);
}

TEST(Roadmap, FastEnergiesAreTheNominalOnesAndEqualRk4) {
  // EnergyEvaluation::Fast: every collision-free edge gets the nominal energy (exact with the
  // default controller), marked as not simulated, within RK4's error of the eager roadmap's;
  // the evaluation mode is part of the setup hash, and the flags survive a round trip.
  const RobotModel arm = planar3();
  const World world = clutter();
  const CollisionChecker checker(arm, world);
  PrmParams p;
  p.nodes = 25;
  const EdgeSimulator eager = thesisSim(arm), fast = thesisSim(arm, EnergyEvaluation::Fast);
  const Roadmap a = buildRoadmap(checker, p, {}, &eager);
  const Roadmap b = buildRoadmap(checker, p, {}, &fast);
  ASSERT_EQ(a.numEdges(), b.numEdges());
  int nominal = 0;
  for (size_t i = 0; i < a.energy.size(); ++i) {
    EXPECT_EQ(a.energy_simulated[i], 1);
    if (!a.collision_free[i]) continue;
    nominal += b.energy_simulated[i] ? 0 : 1;
    // RK4 at dt = 2 ms is second order where the clipped power has kinks.
    EXPECT_NEAR(b.energy[i], a.energy[i], 5e-5 * std::abs(a.energy[i])) << "edge " << i;
    EXPECT_NEAR(b.duration[i], a.duration[i], 1e-9) << "edge " << i;
  }
  EXPECT_GT(nominal, 0);
  EXPECT_NE(setupHash(arm, world, p, &eager), setupHash(arm, world, p, &fast));
  const std::string path =
      ::testing::TempDir() + "/armplan_fast_" + std::to_string(::getpid()) + ".bin";
  saveRoadmap(b, 7, path);
  EXPECT_EQ(loadRoadmap(path, 7).energy_simulated, b.energy_simulated);
  std::remove(path.c_str());
}

TEST(RoadmapFile, RoundTripAndEveryKindOfBadFile) {
  const RobotModel arm = planar3();
  const World world = clutter();
  const CollisionChecker checker(arm, world);
  const EdgeSimulator sim = thesisSim(arm);
  PrmParams p;
  p.nodes = 20;
  const Roadmap rm = buildRoadmap(checker, p, {}, &sim);
  const std::uint64_t hash = setupHash(arm, world, p, &sim);
  const std::string path =
      ::testing::TempDir() + "/armplan_roadmap_" + std::to_string(::getpid()) + ".bin";
  saveRoadmap(rm, hash, path);
  const Roadmap back = loadRoadmap(path, hash);
  EXPECT_EQ(back.configs, rm.configs);
  EXPECT_EQ(back.tips, rm.tips);
  EXPECT_EQ(back.energy, rm.energy);
  EXPECT_EQ(back.joint_energy, rm.joint_energy);
  EXPECT_EQ(back.cost, rm.cost);
  EXPECT_EQ(back.collision_free, rm.collision_free);
  EXPECT_EQ(back.reverse, rm.reverse);
  EXPECT_EQ(back.energy_simulated, rm.energy_simulated);
  ASSERT_EQ(back.numEdges(), rm.numEdges());
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    EXPECT_EQ(back.graph.source(e), rm.graph.source(e));
    EXPECT_EQ(back.swept[static_cast<size_t>(e)].lower, rm.swept[static_cast<size_t>(e)].lower);
  }
  auto expectError = [&](const std::string& file, std::uint64_t h, const char* what) {
    try {
      (void)loadRoadmap(file, h);
      ADD_FAILURE() << "expected an error containing '" << what << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  };
  // Another setup: a moved obstacle changes the hash.
  World moved = world;
  moved.obstacles[0].shape.pose.translation().x() += 0.01;
  expectError(path, setupHash(arm, moved, p, &sim), "another setup");
  PrmParams p2 = p;
  p2.seed = 77;
  EXPECT_NE(setupHash(arm, world, p2, &sim), hash);
  p2 = p;
  p2.threads = 2;
  EXPECT_EQ(setupHash(arm, world, p2, &sim), hash);  // threads do not change the roadmap
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    const std::string f = ::testing::TempDir() + "/" + std::to_string(::getpid()) + "_" + name;
    std::ofstream(f, std::ios::binary) << content;
    return f;
  };
  expectError(write("trunc.bin", bytes.substr(0, bytes.size() / 2)), hash, "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  expectError(write("flip.bin", flipped), hash, "corrupted");
  std::string newer = bytes;
  newer[8] = 9;
  expectError(write("newer.bin", newer), hash, "newer");
  std::string older = bytes;
  older[8] = static_cast<char>(kRoadmapFileVersion - 1);
  expectError(write("older.bin", older), hash, "older armplan");
  expectError(write("junk.bin", "hello world, not a roadmap"), hash, "not an armplan roadmap");
  expectError(::testing::TempDir() + "/does_not_exist.bin", hash, "cannot open");
  // JSON export names every node and edge.
  const std::string json = roadmapToJson(rm);
  EXPECT_NE(json.find("\"nodes\""), std::string::npos);
  EXPECT_NE(json.find("\"id\": " + std::to_string(rm.numEdges() - 1) + ", \"from\""),
            std::string::npos);
  // +∞ (blocked edges) and NaN (not computed) stay distinguishable.
  Roadmap marked = rm;
  marked.cost[0] = std::numeric_limits<double>::infinity();
  marked.energy[0] = std::numeric_limits<double>::quiet_NaN();
  const std::string j0 = roadmapToJson(marked);
  const size_t edge0 = j0.find("{\"id\": 0, \"from\"");
  ASSERT_NE(edge0, std::string::npos);
  const std::string line = j0.substr(edge0, j0.find('}', edge0) - edge0);
  EXPECT_NE(line.find("\"energy\": null"), std::string::npos) << line;
  EXPECT_NE(line.find("\"cost\": \"inf\""), std::string::npos) << line;
  std::remove(path.c_str());
}

namespace {

template <class T>
std::string bytesOf(const std::vector<T>& a) {
  return {reinterpret_cast<const char*>(a.data()), a.size() * sizeof(T)};
}
template <class M>
std::string bytesOf(const M& a) {
  return {reinterpret_cast<const char*>(a.data()),
          static_cast<size_t>(a.size()) * sizeof(typename M::Scalar)};
}
template <class T>
void growByOne(std::vector<T>& a) {
  a.emplace_back();
}
template <class M>
void growByOne(M& a) {
  a.conservativeResize(a.rows(), a.cols() + 1);
}

/// A roadmap with every array filled by a build with energies.
Roadmap builtRoadmap() {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  const EdgeSimulator sim = thesisSim(arm, EnergyEvaluation::Fast);
  PrmParams p;
  p.nodes = 25;
  return buildRoadmap(checker, p, {}, &sim);
}

}  // namespace

// The array list of forEachRoadmapArray drives resizing, the layout check and the file: each
// listed array is checked here through all three, so an array added to the list is covered
// without a line more; RoadmapLayout.ListsEveryMember fails for a member left off the list.
TEST(RoadmapLayout, EveryListedArrayIsResizedCheckedAndStored) {
  const Roadmap rm = builtRoadmap();
  const int N = rm.numNodes(), E = rm.numEdges();
  ASSERT_NO_THROW(rm.checkLayout("built"));
  const std::string path =
      ::testing::TempDir() + "/armplan_layout_" + std::to_string(::getpid()) + ".bin";
  saveRoadmap(rm, 1, path);
  const Roadmap back = loadRoadmap(path, 1);
  std::remove(path.c_str());
  std::vector<std::string> names;
  forEachRoadmapArray(
      rm, [&](const auto& a, RoadmapItem item, int width, auto fill, const char* name) {
        names.emplace_back(name);
        // The file stores it bit for bit.
        forEachRoadmapArray(back, [&](const auto& b, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) == name) {
            EXPECT_EQ(bytesOf(b), bytesOf(a)) << name;
          }
        });
        // Resizing keeps the entries and fills the new ones.
        Roadmap grown = rm;
        grown.resize(N + 2, E + 4);
        forEachRoadmapArray(grown, [&](const auto& g, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) != name) return;
          const std::string old = bytesOf(a), now = bytesOf(g);
          ASSERT_GT(now.size(), old.size()) << name;
          EXPECT_EQ(now.substr(0, old.size()), old) << name;
          const size_t items = item == RoadmapItem::Node ? 2 : item == RoadmapItem::Edge ? 4 : 2;
          using Fill = decltype(fill);
          const size_t bytes = sizeof(Fill);
          ASSERT_EQ(now.size() - old.size(), items * static_cast<size_t>(width) * bytes) << name;
          const std::string f(reinterpret_cast<const char*>(&fill), bytes);
          for (size_t k = old.size(); k < now.size(); k += bytes)
            EXPECT_EQ(now.substr(k, bytes), f) << name << " entry " << (k - old.size()) / bytes;
        });
        EXPECT_EQ(grown.reverse.size(), static_cast<size_t>(E + 4));
        for (size_t e = 0; e < grown.reverse.size(); ++e)
          EXPECT_EQ(grown.reverse[e], static_cast<EdgeId>(e ^ 1u));
        // One entry too many is named by the layout check and refused by the file writer.
        Roadmap wrong = rm;
        forEachRoadmapArray(wrong, [&](auto& w, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) == name) growByOne(w);
        });
        try {
          wrong.checkLayout("here");
          ADD_FAILURE() << name << ": a wrong size passed";
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find(std::string("here: the roadmap's ") + name),
                    std::string::npos)
              << e.what();
        }
        EXPECT_THROW(saveRoadmap(wrong, 1, path), Error) << name;
      });
  EXPECT_GE(names.size(), 16u);
}

TEST(RoadmapLayout, ListsEveryMember) {
  // Roadmap's members are the listed arrays plus dof, graph, reverse and has_energy: their
  // byte ranges must tile the struct up to alignment padding.
  Roadmap rm;
  const char* base = reinterpret_cast<const char*>(&rm);
  std::vector<std::tuple<size_t, size_t, size_t>> ranges;  // offset, size, alignment
  auto add = [&](const auto& member) {
    ranges.emplace_back(static_cast<size_t>(reinterpret_cast<const char*>(&member) - base),
                        sizeof(member), alignof(std::remove_cvref_t<decltype(member)>));
  };
  forEachRoadmapArray(rm, [&](const auto& a, RoadmapItem, int, auto, const char*) { add(a); });
  add(rm.dof);
  add(rm.graph);
  add(rm.reverse);
  add(rm.has_energy);
  std::sort(ranges.begin(), ranges.end());
  size_t end = 0;
  for (const auto& [offset, size, align] : ranges) {
    EXPECT_LT(offset - end, align)  // more than padding before this member
        << "bytes " << end << " to " << offset << " of Roadmap are a member the list lacks";
    end = offset + size;
  }
  EXPECT_LT(sizeof(Roadmap) - end, alignof(Roadmap)) << "Roadmap ends with a member the list lacks";
}

TEST(Roadmap, RequiredNodeInCollisionIsNamed) {
  const RobotModel arm = planar3();
  World w;
  w.obstacles.push_back(boxAt("pillar", 0.9, 0.0, 0.2, 0.2));
  const CollisionChecker checker(arm, w);
  try {
    (void)buildRoadmap(checker, PrmParams{}, {Eigen::VectorXd::Zero(3)});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pillar"), std::string::npos) << e.what();
  }
}

TEST(RoadmapFile, UntrustedRoadmapIsRecheckedLikeAFreshBuild) {
  // A roadmap whose geometry was edited (a valid checksum proves nothing about intent) gets
  // every flag and box back from the checks; broken structure is refused, naming it.
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  PrmParams p;
  p.nodes = 60;
  p.seed = 4;
  const Roadmap rm = buildRoadmap(checker, p, {});
  Roadmap edited = rm;
  int blocked = 0;
  for (size_t e = 0; e < edited.collision_free.size(); ++e) {
    blocked += edited.collision_free[e] == 0;
    edited.collision_free[e] = 1;
    edited.swept[e] = Aabb{};
    edited.length[e] = 0.0;
  }
  ASSERT_GT(blocked, 0);
  for (auto& f : edited.node_free) f = 1;
  for (auto& b : edited.node_box) b = Aabb{};
  for (auto& b : edited.link_swept) b = AabbF{};
  edited.potential.assign(edited.potential.size(), 0.0);
  recheckRoadmap(edited, checker, p);
  EXPECT_EQ(edited.collision_free, rm.collision_free);
  EXPECT_EQ(edited.node_free, rm.node_free);
  EXPECT_EQ(edited.length, rm.length);
  EXPECT_EQ(edited.potential, rm.potential);
  for (size_t e = 0; e < rm.swept.size(); ++e) {
    EXPECT_EQ(edited.swept[e].lower, rm.swept[e].lower);
    EXPECT_EQ(edited.swept[e].upper, rm.swept[e].upper);
  }
  for (size_t k = 0; k < rm.link_swept.size(); ++k)
    EXPECT_EQ(edited.link_swept[k].lower[0], rm.link_swept[k].lower[0]);
  auto refused = [&](Roadmap bad, const char* what) {
    try {
      recheckRoadmap(bad, checker, p);
      ADD_FAILURE() << "expected an error containing '" << what << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Roadmap r1 = rm;
  r1.reverse[3] = 7;
  refused(r1, "reverse");
  Roadmap r2 = rm;
  r2.configs(0, 5) = 40.0;
  refused(r2, "joint limits");
  Roadmap r3 = rm;
  r3.energy[2] = -1.0;
  refused(r3, "energy");
  Roadmap r4 = rm;
  r4.duration[2] = 0.0;
  refused(r4, "duration");
}
