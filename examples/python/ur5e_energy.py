#!/usr/bin/env python3
"""Plans the UR5e cell (scenarios/ur5e_cell.yaml), smooths the route into one trajectory, and
plots where the motors' electrical energy goes: the route's rest-to-rest edges against the
smooth motion, and the smooth motion's joint angles.

usage: ur5e_energy.py [--scenario FILE] [--out PNG] [--force]
"""
import argparse
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import armplan  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(HERE.parents[1] / "scenarios" / "ur5e_cell.yaml"))
    ap.add_argument("--out", default="ur5e_energy.png")
    ap.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    args = ap.parse_args()
    if os.path.exists(args.out) and not args.force:
        sys.exit(f"{args.out} exists (use --force to overwrite)")

    planner = armplan.Scenario.load(args.scenario).motion_planner()
    plan = planner.plan()
    if not plan.found:
        sys.exit(f"no path: {plan.status}")
    edges = planner.path_edges(plan.path)
    smooth = planner.smooth_trajectory(plan.path)
    print(f"route: {len(plan.path)} nodes {plan.path.tolist()}, cost {plan.cost:.3f}")
    print(f"rest to rest: {smooth.rest_to_rest_energy:.2f} J in {smooth.rest_to_rest_duration:.2f} s;"
          f" smooth ({smooth.status.name}): {smooth.energy:.2f} J in {smooth.duration:.2f} s,"
          f" {100 * (1 - smooth.energy / smooth.rest_to_rest_energy):.1f} % less")

    t = np.linspace(0.0, smooth.duration, 400)
    q, qd, _ = smooth.sample(t)
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4))
    ends = np.concatenate([[0.0], np.cumsum(edges["duration"])])
    a.step(ends, np.concatenate([[0.0], np.cumsum(edges["energy"])]), where="post",
           label="rest to rest, edge by edge")
    a.plot([0, smooth.duration], [0, smooth.energy], "o--", label="smooth (start, end)")
    a.set(xlabel="time [s]", ylabel="cumulative energy [J]", title="energy along the route")
    a.legend()
    b.bar([f"j{j + 1}" for j in range(planner.dof)], smooth.joint_energy)
    b.set(ylabel="energy [J]", title="smooth motion, per joint")
    for j in range(planner.dof):
        c.plot(t, q[:, j], label=f"joint {j + 1}")
    c.set(xlabel="time [s]", ylabel="q [rad]", title="smooth motion")
    c.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
