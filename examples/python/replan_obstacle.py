#!/usr/bin/env python3
"""Replanning from Python: the UR5e cell's arm follows its smooth trajectory; a third of the
way along, a 6 cm ball appears on the rest of its route. The planner re-checks exactly what
the ball can reach, replans from the arm's moving state, and the arm switches to the new
motion without stopping (or brakes to rest when no motion joins safely).

usage: replan_obstacle.py [--scenario FILE]
"""
import argparse
import pathlib
import sys

import numpy as np

import armplan

HERE = pathlib.Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(HERE.parents[1] / "scenarios" / "ur5e_cell.yaml"))
    args = ap.parse_args()

    scenario = armplan.Scenario.load(args.scenario)
    planner = scenario.motion_planner()
    plan = planner.plan()
    motion = planner.smooth_trajectory(plan.path)
    print(f"plan: {plan.path.tolist()}, smooth {motion.energy:.2f} J in {motion.duration:.2f} s")

    # The ball: on the route's tip path, two thirds of the way along (where the arm is going).
    t_sense = motion.duration / 3
    q_ahead, _, _ = motion.sample(np.array([2 * motion.duration / 3]))
    robot = scenario.robot
    centre = robot.tool_pose(q_ahead[0])[:3, 3]
    update = planner.add_obstacle("ball", armplan.Shape.sphere(0.06, armplan.pose(centre)))
    print(f"ball at {np.round(centre, 3).tolist()}: {update['edges_checked']} edges re-checked, "
          f"{len(update['edges_blocked'])} blocked, in {1e3 * update['seconds']:.1f} ms")

    nxt, replan = planner.replan_from(motion, t_sense)
    print(f"replanned at t = {t_sense:.2f} s: {nxt.status.name}, path {replan.path.tolist()}")
    if nxt.status == armplan.TrajectoryStatus.Unsafe:
        sys.exit("no safe motion")
    # The new motion starts where the arm is, moving as it moves.
    q0, qd0, _ = motion.sample(np.array([t_sense]))
    q1, qd1, _ = nxt.sample(np.array([0.0]))
    assert np.allclose(q0, q1, atol=1e-9) and np.allclose(qd0, qd1, atol=1e-9)
    # And it keeps the tool clear of the ball (the planner checked every link; this is the tip).
    qs, _, _ = nxt.sample(np.linspace(0.0, nxt.duration, 200))
    clearance = np.min(np.linalg.norm(robot.tool_pose(qs)[:, :3, 3] - centre, axis=1))
    print(f"new motion: {nxt.energy:.2f} J in {nxt.duration:.2f} s; the tool passes the ball's "
          f"centre at {100 * clearance:.1f} cm or more")


if __name__ == "__main__":
    main()
