#!/usr/bin/env python3
"""The Python call overhead of armplan: `MotionPlanner.plan` with a budget on a small roadmap
(the default scenario's 152 nodes, the plan already found, so each call is the search's
check that nothing changed and the path read-off), and a batch `Robot.tool_pose` over 10^4
PUMA 560 configurations, each against the same C++ call timed inside C++ (`_time_plan`,
`_time_tool_pose`), interleaved over rounds in one process. Prints a Markdown section.

usage: bench_overhead.py [--rounds R]
"""
import argparse
import pathlib
import statistics
import time

import numpy as np

import armplan

ROOT = pathlib.Path(__file__).resolve().parents[2]


def per_call(f, calls):
    t0 = time.perf_counter()
    for _ in range(calls):
        f()
    return (time.perf_counter() - t0) / calls


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()

    planner = armplan.Scenario.load(str(ROOT / "scenarios" / "default.yaml")).motion_planner()
    assert planner.plan().found
    robot = armplan.Robot.preset("puma560")
    Q = np.random.default_rng(1).uniform(robot.lower, robot.upper, (10_000, robot.dof))
    plan_py, plan_cpp, fk_py, fk_cpp = [], [], [], []
    for _ in range(args.rounds):
        plan_py.append(per_call(lambda: planner.plan(max_expansions=1000), 20_000))
        plan_cpp.append(planner._time_plan(20_000, 1000))
        fk_py.append(per_call(lambda: robot.tool_pose(Q), 20))
        fk_cpp.append(robot._time_tool_pose(Q, 20))
    med = statistics.median
    overhead = med([p - c for p, c in zip(plan_py, plan_cpp)])
    ratio = med([p / c for p, c in zip(fk_py, fk_cpp)])
    print("## Python bindings\n")
    print("`python/bench/bench_overhead.py`: each Python call against the same call timed inside "
          f"C++, interleaved over {args.rounds} rounds in one process; medians.\n")
    print("| call | Python | C++ | Python − C++ | Python / C++ | target |")
    print("|---|---|---|---|---|---|")
    print(f"| `plan(max_expansions=1000)`, default scenario (152 nodes) | {1e6 * med(plan_py):.2f} µs "
          f"| {1e6 * med(plan_cpp):.2f} µs | {1e6 * overhead:.2f} µs | "
          f"{med([p / c for p, c in zip(plan_py, plan_cpp)]):.2f} | ≤ 10 µs overhead |")
    print(f"| `tool_pose` of 10^4 PUMA 560 configurations | {1e3 * med(fk_py):.3f} ms "
          f"| {1e3 * med(fk_cpp):.3f} ms | {1e6 * med([p - c for p, c in zip(fk_py, fk_cpp)]):.1f} µs "
          f"| {ratio:.3f} | ≤ 1.2× |")


if __name__ == "__main__":
    main()
