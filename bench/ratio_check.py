#!/usr/bin/env python3
"""Checks that `arm_plan bench`'s planner ratios are free of order effects and repeatable.

On the given scenarios (default: scenarios/cmp1-cmp5) it runs, one after the other:
  - `arm_plan bench` three times (all three planners interleaved), the first run discarded;
  - `arm_plan bench --planner P` for each planner in its own process, alternated over K rounds.
Per scenario and phase it compares the D* Lite / A* and MPD* Lite / A* plan-time ratios of the
two interleaved runs with each other, and with the ratio of the one-planner-per-process times.
A process's time is its median over its samples; a planner's time is the 10th percentile of its
processes' times. Work on a shared host only ever gains time from the host's other load
(successive identical processes here differ by up to 3x, pinned to a CPU or not, with or without
address-space randomisation), so a low order statistic over many processes estimates the time
without that load (the reasoning of Chen and Revels, "Robust benchmarking in noisy
environments", 2016, for the minimum; the 10th percentile is not decided by one lucky process).
Within one interleaved process the three planners are timed side by side, so the load cancels
in each sample's ratio.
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


def quantile(values, q):
    """Linear interpolation between order statistics (as the harness's quartiles)."""
    v = sorted(values)
    x = q * (len(v) - 1)
    i = int(x)
    return v[i] if i + 1 >= len(v) else v[i] * (1 - (x - i)) + v[i + 1] * (x - i)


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
    ap.add_argument("--rounds", type=int, default=31, help="one-planner runs per planner")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = a.files or sorted(glob.glob(os.path.join(root, "scenarios", "cmp*.yaml")))
    os.makedirs(a.out, exist_ok=True)
    # A first run, discarded, brings the machine from whatever ran before to this work.
    bench(a.arm_plan, os.path.join(a.out, "warm-up"), files, a.repetitions, [])
    runs = [bench(a.arm_plan, os.path.join(a.out, f"interleaved{k}"), files, a.repetitions, [])
            for k in (1, 2)]
    # One planner per process, the processes alternated over several rounds; per phase, the
    # 10th percentile over the rounds of each process's median (see the module comment).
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
            low = quantile([r[key][p]["plan_seconds"]["median"] for r in rounds[p]], 0.1)
            alone[p][key] = {p: {"plan_seconds": {"median": low}}}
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
    print(f"`bench/ratio_check.py` ran `arm_plan bench` three times with the three "
          f"planners interleaved (the first run discarded: it brings the machine from what "
          f"ran before to this work), then each planner in its own process, the processes "
          f"alternated over {a.rounds} rounds ({a.repetitions} samples per interleaved run, "
          f"{a.alone_repetitions} per one-planner run), on {len(files)} scenarios. "
          f"Plan-time ratios to A*: for the interleaved runs, the median of the per-sample "
          f"ratios; for the processes, the ratio of the planners' 10th percentiles over their "
          f"processes (a process's time: its median over its samples). Identical processes on "
          f"this shared host differ by up to 3x in time, from the host's other load, which "
          f"only ever adds time: a low percentile of many processes estimates the time without "
          f"it, while in an interleaved run the load cancels in each sample's ratio.\n")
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
