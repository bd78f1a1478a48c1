// Allowed-collision pairs: the presets' lists are what the generator finds, self-collision on
// the presets is usable with them, exactly the allowed pairs are skipped, and the scenario key.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "armplan/collision/allowed_pairs.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/scenario/scenario.hpp"

using namespace armplan;

namespace {

std::vector<std::pair<std::string, RobotSpec>> presets() {
  return {{"puma560", puma560()}, {"ur5e", ur5e()}, {"generic7Dof", generic7Dof()}};
}

Eigen::VectorXd randomQ(std::mt19937_64& rng, const RobotModel& m) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(m.dof());
  for (int j = 0; j < m.dof(); ++j)
    q[j] = m.lowerLimits()[j] + (m.upperLimits()[j] - m.lowerLimits()[j]) * u(rng);
  return q;
}

}  // namespace

TEST(AllowedPairs, ThePresetsListsAreWhatTheGeneratorFinds) {
  for (const auto& [name, spec] : presets()) {
    RobotSpec bare = spec;
    bare.allowed_collisions.clear();
    AllowedPairsOptions o;
    o.padding = 0.05;
    EXPECT_EQ(allowedCollisionPairs(RobotModel(bare), o), spec.allowed_collisions) << name;
  }
}

TEST(AllowedPairs, SelfCollisionIsUsableOnThePresets) {
  // Without the lists every configuration of these arms is in self-collision at the roadmap's
  // padding; with them the zero pose is valid and most of the joint space is.
  std::mt19937_64 rng(4);
  for (const auto& [name, spec] : presets()) {
    const RobotModel arm(spec);
    RobotSpec bare = spec;
    bare.allowed_collisions.clear();
    const RobotModel without(bare);
    const CollisionChecker with_list(arm, World{}, {true, 0.045});
    const CollisionChecker no_list(without, World{}, {true, 0.045});
    CollisionWorkspace ws(with_list), wn(no_list);
    EXPECT_TRUE(with_list.isValid(ws, Eigen::VectorXd::Zero(arm.dof()))) << name;
    int valid = 0, valid_without = 0;
    for (int k = 0; k < 400; ++k) {
      const Eigen::VectorXd q = randomQ(rng, arm);
      valid += with_list.isValid(ws, q);
      valid_without += no_list.isValid(wn, q);
    }
    EXPECT_GT(valid, 400 / 2) << name;
    EXPECT_LT(valid_without, 400 / 10) << name;
  }
  // The UR5e through a MotionPlanner with self-collision: a full roadmap that plans.
  const RobotModel ur(ur5e());
  MotionPlannerOptions opt;
  opt.collision = {true, 0.005};
  opt.roadmap.nodes = 150;
  opt.roadmap.resolution = 0.05;
  Eigen::VectorXd goal(6);
  goal << 1.2, -1.0, 1.0, -0.5, 0.8, 0.3;
  MotionPlanner planner(ur, nullptr, World{}, Eigen::VectorXd::Zero(6), goal, opt);
  EXPECT_GE(planner.numNodes(), 140);
  EXPECT_TRUE(planner.plan().found());
}

// The share of configurations in self-collision is a count of invalid samples by the checker:
// the same seeded samples drawn here, judged by isValid in an empty world. Printed per preset
// at the bare geometry, 2 cm and the default roadmap's motion padding (docs/scenario.md); at
// most 40 % at each.
TEST(AllowedPairs, SelfCollisionShareCountsInvalidSamples) {
  for (const auto& [name, spec] : presets()) {
    const RobotModel arm(spec);
    const double roadmap_pad = motionPadding(CollisionChecker(arm, World{}, {true, 0.0}), 0.02);
    std::printf("%s in self-collision:", name.c_str());
    for (const double pad : {0.0, 0.02, roadmap_pad}) {
      AllowedPairsOptions o;
      o.padding = pad;
      o.samples = 500;
      o.seed = 9;
      const double share = selfCollisionShare(arm, o);
      const CollisionChecker checker(arm, World{}, {true, pad});
      CollisionWorkspace ws(checker);
      std::mt19937_64 rng(o.seed);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      Eigen::VectorXd q(arm.dof());
      int invalid = 0;
      for (int k = 0; k < o.samples; ++k) {
        for (int j = 0; j < arm.dof(); ++j)
          q[j] = arm.lowerLimits()[j] + (arm.upperLimits()[j] - arm.lowerLimits()[j]) * unit(rng);
        invalid += checker.isValid(ws, q) ? 0 : 1;
      }
      EXPECT_DOUBLE_EQ(share, static_cast<double>(invalid) / o.samples) << name << " " << pad;
      // Usable: at most 40 % of the joint space is lost to self-contact at the roadmap padding.
      EXPECT_LE(share, 0.40) << name << " " << pad;
      std::printf(" %.1f %% at %.3f m", 100.0 * share, pad);
    }
    std::printf("\n");
  }
}

TEST(AllowedPairs, ExactlyTheAllowedPairsAreSkipped) {
  // Oracle: a configuration is in self-collision iff some touching non-adjacent pair is not
  // allowed, over random configurations of every preset and random allowed lists.
  std::mt19937_64 rng(9);
  int decided_by_list = 0;
  for (const auto& [name, spec] : presets()) {
    for (int trial = 0; trial < 4; ++trial) {
      RobotSpec s = spec;
      s.allowed_collisions.clear();
      const int n = static_cast<int>(s.joints.size());
      for (int a = 0; a < n; ++a)
        for (int b = a + 2; b < n; ++b)
          if (rng() % 2 == 0) s.allowed_collisions.emplace_back(a, b);
      const RobotModel arm(s);
      const CollisionChecker checker(arm, World{}, {true, 0.03});
      CollisionWorkspace ws(checker);
      std::vector<std::pair<int, int>> touching;
      for (int k = 0; k < 100; ++k) {
        const Eigen::VectorXd q = randomQ(rng, arm);
        checker.selfContacts(ws, q, touching);
        const bool expected = std::any_of(touching.begin(), touching.end(), [&](const auto& p) {
          return !arm.collisionAllowed(p.first, p.second);
        });
        ASSERT_EQ(checker.inCollision(ws, q), expected) << name << " trial " << trial;
        decided_by_list += !touching.empty() && !expected;
      }
    }
  }
  EXPECT_GT(decided_by_list, 50);  // the lists made a difference often
}

TEST(AllowedPairs, ModelAndScenarioKeyValidateThem) {
  RobotSpec s = puma560();
  s.allowed_collisions = {{0, 6}};
  EXPECT_THROW(RobotModel{s}, Error);
  s.allowed_collisions = {{2, 2}};
  EXPECT_THROW(RobotModel{s}, Error);
  const std::string head =
      "robot: {preset: puma560}\nsimulation: {energy: false}\nstart: {q: [0, 0, 0, 0, 0, 0]}\n"
      "goal: {q: [0.5, 0, 0, 0, 0, 0]}\ncollision:\n  self_collision: true\n  allowed_pairs: ";
  const Scenario ok = parseScenario(head + "[[joint1, 3], [6, joint2]]\n", "mem");
  const std::vector<std::pair<int, int>> want{{1, 3}, {3, 5}, {0, 2}, {1, 5}};
  EXPECT_EQ(ok.robot.allowed_collisions, want);
  for (const char* bad : {"[[1, 1]]", "[[1, 9]]", "[[elbow, 2]]", "[[1, 2, 3]]", "[1, 2]"}) {
    try {
      (void)parseScenario(head + bad + "\n", "mem");
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("collision.allowed_pairs"), std::string::npos)
          << e.what();
    }
  }
}
