#!/usr/bin/env python3
"""Checks that `arm_plan bench`'s planner ratios are free of order effects and repeatable.

On the given scenarios (default: scenarios/cmp1-cmp5) it runs, one after the other:
  - `arm_plan bench` twice (all three planners interleaved);
  - `arm_plan bench --planner P` for each planner in its own process, alternated over K rounds.
Per scenario and phase it compares the D* Lite / A* and MPD* Lite / A* plan-time ratios of the
two interleaved runs with each other, and with the ratio of the one-planner-per-process medians.
Prints a Markdown section and exits 1 if any ratio differs by more than the tolerance.

usage: bench/ratio_check.py ARM_PLAN OUT_DIR [--tolerance 0.15] [--repetitions N]
                            [--alone-repetitions N] [--rounds K] [FILE...]
"""
import argparse
import glob
import json
import os
import subprocess
import sys


def bench(arm_plan, out, files, reps, extra):
    cmd = [arm_plan, "bench", *files, "--scaling", "0", "--repetitions", str(reps),
           "--out", out, "--force", *extra]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "bench.json")) as f:
        return json.load(f)


def phases(doc):
    for s in doc["scenarios"]:
        for ph in s["phases"]:
            yield (s["name"], ph["name"]), {p["planner"]: p for p in ph["planners"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("arm_plan")
    ap.add_argument("out")
    ap.add_argument("files", nargs="*")
    ap.add_argument("--tolerance", type=float, default=0.15)
    ap.add_argument("--repetitions", type=int, default=41, help="samples of an interleaved run")
    ap.add_argument("--alone-repetitions", type=int, default=7,
                    help="samples of a one-planner run")
    ap.add_argument("--rounds", type=int, default=21, help="one-planner runs per planner")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = a.files or sorted(glob.glob(os.path.join(root, "scenarios", "cmp*.yaml")))
    os.makedirs(a.out, exist_ok=True)
    runs = [bench(a.arm_plan, os.path.join(a.out, f"interleaved{k}"), files, a.repetitions, [])
            for k in (1, 2)]
    # One planner per process, the processes alternated over several rounds (the machine's
    # drift between processes is larger than the effect measured); per phase, the median over
    # the rounds of each process's median.
    planners = ["astar", "dstar", "mpdstar"]
    rounds = {p: [] for p in planners}
    for k in range(a.rounds):
        for p in planners[k % 3:] + planners[:k % 3]:
            rounds[p].append(dict(phases(bench(a.arm_plan, os.path.join(a.out, f"alone_{p}_{k}"),
                                               files, a.alone_repetitions, ["--planner", p]))))
    alone = {}
    for p in planners:
        alone[p] = {}
        for key in rounds[p][0]:
            times = sorted(r[key][p]["plan_seconds"]["median"] for r in rounds[p])
            alone[p][key] = {p: {"plan_seconds": {"median": times[len(times) // 2]}}}
    r1, r2 = dict(phases(runs[0])), dict(phases(runs[1]))
    worst = 0.0
    rows = []
    for key, ph in r1.items():
        for p in ("dstar", "mpdstar"):
            i1 = ph[p]["vs_astar"]["median"]
            i2 = r2[key][p]["vs_astar"]["median"]
            sep = (alone[p][key][p]["plan_seconds"]["median"] /
                   alone["astar"][key]["astar"]["plan_seconds"]["median"])
            d_rep = abs(i2 / i1 - 1.0)
            d_sep = abs(sep / i1 - 1.0)
            worst = max(worst, d_rep, d_sep)
            rows.append((key[0], key[1], p, i1, i2, sep, d_rep, d_sep))
    name = {"dstar": "D* Lite / A*", "mpdstar": "MPD* Lite / A*"}
    print("## Order effects and repeatability\n")
    print(f"`bench/ratio_check.py` ran `arm_plan bench` twice with the three planners "
          f"interleaved, then each planner in its own process, the processes alternated over "
          f"{a.rounds} rounds ({a.repetitions} samples per interleaved run, "
          f"{a.alone_repetitions} per one-planner run), on {len(files)} scenarios. "
          f"Plan-time ratios to A*: per-sample medians for the interleaved runs; for the "
          f"processes, the ratio of the medians over the rounds:\n")
    print("| scenario | phase | ratio | interleaved run 1 | run 2 | one planner per process "
          "| run 2 vs 1 | processes vs run 1 |")
    print("|---|---|---|---|---|---|---|---|")
    for s, ph, p, i1, i2, sep, d_rep, d_sep in rows:
        print(f"| {s} | {ph} | {name[p]} | {i1:.3f} | {i2:.3f} | {sep:.3f} | "
              f"{100 * d_rep:.1f} % | {100 * d_sep:.1f} % |")
    ok = worst <= a.tolerance
    print(f"\nLargest difference: {100 * worst:.1f} % "
          f"({'within' if ok else 'outside'} the {100 * a.tolerance:.0f} % tolerance).\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
