#pragma once
// The scenario tests' oracle: a shipped scenario's file, the true world of a run's world
// version, and checkRun, which re-checks a run's motion densely against it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/scenario.hpp"

namespace armplan::test {

inline std::string path(const std::string& name) {
  return std::string(ARMPLAN_SCENARIO_DIR) + "/" + name + ".yaml";
}

/// The real world while the arm moved in world version `version`: the known world plus every
/// sensing event that had not fired yet (the obstacle was there, the arm did not know it).
inline World truth(const Scenario& s, const RunResult& r, int version) {
  World w = r.worlds[static_cast<size_t>(version)];
  const size_t fired = static_cast<size_t>(version);  // events applied so far
  std::vector<std::string> done(r.fired.begin(),
                                r.fired.begin() + static_cast<std::ptrdiff_t>(fired));
  for (const Event& e : s.events) {
    if (std::find(done.begin(), done.end(), e.name) != done.end()) continue;
    if (e.trigger.kind != EventTrigger::Kind::Distance) continue;
    if (e.effect.kind == EventEffect::Kind::AddHazard ||
        e.effect.kind == EventEffect::Kind::RemoveObstacle)
      continue;
    applyEffect(w, e.effect);
  }
  return w;
}

inline void checkRun(const Scenario& s, const Setup& setup, const RunResult& r) {
  ASSERT_TRUE(r.reachedGoal()) << s.name;
  ASSERT_EQ(r.executed_path.front(), setup.start);
  ASSERT_EQ(r.executed_path.back(), setup.goal);
  const Roadmap& rm = r.roadmap;
  const RobotModel& model = *setup.model;
  if (s.energy) {
    EXPECT_TRUE(std::isfinite(r.energy) && r.energy > 0.0) << r.energy;
    for (int j = 0; j < rm.dof; ++j)
      EXPECT_TRUE(std::isfinite(r.joint_energy[j]) && r.joint_energy[j] >= 0.0);
  }
  for (size_t k = 0; k < r.executed.size(); ++k) {
    const ExecutedEdge& ex = r.executed[k];
    if (ex.edge < 0) {  // smooth mode: the motion that joined a new route while moving
      EXPECT_EQ(r.mode, TrajectoryMode::Smooth);
      continue;
    }
    const auto e = static_cast<size_t>(ex.edge);
    if (s.energy) {
      EXPECT_TRUE(std::isfinite(rm.energy[e]) && rm.energy[e] > 0.0) << "edge " << ex.edge;
    }
    // The straight edge is the motion in rest-to-rest mode; a smooth motion leaves it (the legs'
    // check below samples what was executed).
    if (r.mode != TrajectoryMode::RestToRest) continue;
    const World w = truth(s, r, ex.world_version);
    const CollisionChecker checker(model, w, s.collision);
    CollisionWorkspace ws(checker);
    const MotionCheck m = checker.checkMotion(ws, rm.configs.col(ex.from), rm.configs.col(ex.to),
                                              setup.prm.resolution / 10.0);
    EXPECT_TRUE(m.valid) << s.name << ": executed edge " << k << " (" << ex.from << " -> " << ex.to
                         << ") collides when re-checked densely";
    for (const HazardZone& z : w.hazards) {
      if (!z.forbidden) continue;
      World zw;
      zw.obstacles.push_back({z.name, z.shape});
      const CollisionChecker zone(model, zw);
      CollisionWorkspace zws(zone);
      EXPECT_TRUE(zone.checkMotion(zws, rm.configs.col(ex.from), rm.configs.col(ex.to),
                                   setup.prm.resolution)
                      .valid)
          << s.name << ": executed edge " << k << " crosses forbidden zone " << z.name;
    }
  }
  // Smooth mode: the motion as executed (every leg up to where the next took over), sampled
  // every 2 ms, is free of the true world's obstacles and forbidden zones, bare arm.
  for (const ExecutedLeg& leg : r.legs) {
    const World w = truth(s, r, leg.world_version);
    const CollisionChecker checker(model, w, s.collision);
    CollisionWorkspace ws(checker);
    World zones;
    for (const HazardZone& z : w.hazards)
      if (z.forbidden) zones.obstacles.push_back({z.name, z.shape});
    const CollisionChecker zone(model, zones);
    CollisionWorkspace zws(zone);
    const SmoothTrajectory& tr = leg.motion.trajectory;
    Eigen::VectorXd q(rm.dof), qd(rm.dof), qdd(rm.dof);
    for (double t = 0.0; t <= leg.followed; t += 2e-3) {
      tr.sample(t, q, qd, qdd);
      ASSERT_TRUE(checker.isValid(ws, q))
          << s.name << ": leg at " << leg.start_time << " s, t = " << t;
      ASSERT_TRUE(zones.obstacles.empty() || zone.isValid(zws, q))
          << s.name << ": leg at " << leg.start_time << " s enters a forbidden zone, t = " << t;
    }
  }
  if (!s.events.empty()) {
    EXPECT_FALSE(r.replans.empty()) << s.name << ": no event fired";
    EXPECT_EQ(r.fired.size(), s.events.size());
  }
}

}  // namespace armplan::test
