// PRM roadmaps: validity of nodes and edges (dense re-check), swept boxes, connectivity,
// determinism across thread counts, samplers, IK, hazards, costs vs the heuristic bound.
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
#include "roadmap_fixtures.hpp"

using namespace armplan;
using namespace armplan::test;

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

TEST(Roadmap, MemoryBytesCountsEveryArrayAndTheGraph) {
  // Per directed edge of a 3-DoF roadmap: 6 doubles and 3 joint energies, the status and two
  // flags, the swept box, half a connection's 3 link boxes, the reverse id; per node its
  // configuration, tip, potential, flag and box. The count is at least that and the graph, and
  // at most what vector growth can add.
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, {});
  PrmParams p;
  p.nodes = 200;
  const EdgeSimulator sim = thesisSim(arm, EnergyEvaluation::Lazy);
  const Roadmap rm = buildRoadmap(checker, p, {}, &sim);
  const auto E = static_cast<size_t>(rm.numEdges()), N = static_cast<size_t>(rm.numNodes());
  const size_t per_edge = 6 * sizeof(double) + 3 * sizeof(double) + sizeof(EdgeStatus) + 2 +
                          sizeof(Aabb) + 3 * sizeof(AabbF) / 2 + sizeof(EdgeId);
  const size_t per_node = (3 + 3 + 1) * sizeof(double) + 1 + sizeof(Aabb);
  const size_t lower = E * per_edge + N * per_node + rm.graph.memoryBytes();
  EXPECT_GE(rm.memoryBytes(), lower);
  EXPECT_LE(rm.memoryBytes(), 2 * lower);
  Roadmap bigger = rm;
  bigger.resize(rm.numNodes() + 10, rm.numEdges() + 20);
  EXPECT_GE(bigger.memoryBytes(), rm.memoryBytes() + 20 * per_edge + 10 * per_node);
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
  updateHazards(copy, arm, makeRoadmapChecker(checker, p)->options().padding, w.hazards, all,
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

TEST(Roadmap, AFarSmallerRoadmapThanAskedIsAnErrorNamingTheCause) {
  // Fewer than half the asked nodes sampled is never a silent tiny graph: the error names the
  // likely cause, measured on random configurations.
  auto causeOf = [](const CollisionChecker& checker, PrmParams p) {
    p.nodes = 60;
    p.attempts_per_node = 5;
    try {
      (void)buildRoadmap(checker, p, {});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("built");
  };
  // The PUMA 560's wrist links always overlap with self-collision on (without its allowed
  // pairs); with them it builds.
  RobotSpec bare = puma560();
  bare.allowed_collisions.clear();
  const RobotModel puma(bare);
  EXPECT_EQ(causeOf(CollisionChecker(RobotModel(puma560()), {}, {true, 0.0}), PrmParams{}),
            "built");
  const std::string self = causeOf(CollisionChecker(puma, {}, {true, 0.0}), PrmParams{});
  EXPECT_NE(self.find("roadmap: only"), std::string::npos) << self;
  EXPECT_NE(self.find("self-collision"), std::string::npos) << self;
  // A padding that leaves the planar arm almost no room between two walls.
  const RobotModel arm = planar3();
  World walls;
  walls.obstacles = {boxAt("left", -0.9, 0.0, 0.4, 3.0), boxAt("right", 0.9, 0.0, 0.4, 3.0),
                     boxAt("top", 0.0, 0.9, 3.0, 0.4), boxAt("bottom", 0.0, -0.9, 3.0, 0.4)};
  const std::string pad = causeOf(CollisionChecker(arm, walls, {false, 0.25}), PrmParams{});
  EXPECT_NE(pad.find("the padding"), std::string::npos) << pad;
  // Obstacles that fill the joint space without any padding.
  World filled;
  filled.obstacles = {boxAt("slab", 0.0, 0.0, 0.9, 0.9)};
  PrmParams exact;
  exact.conservative = false;
  const std::string full = causeOf(CollisionChecker(arm, filled), exact);
  EXPECT_NE(full.find("obstacles: only"), std::string::npos) << full;
  // The same arm in free space builds as asked.
  EXPECT_EQ(causeOf(CollisionChecker(arm, {}), PrmParams{}), "built");
}
