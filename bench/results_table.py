#!/usr/bin/env python3
"""The README's "Results at a glance" table: `arm_plan run` on the shipped scenarios with a
motor model, each row from its summary.json. bench/regenerate.sh splices it into README.md.
    bench/results_table.py ARM_PLAN WORK_DIR"""
import json
import os
import shutil
import statistics
import subprocess
import sys

arm_plan, work = sys.argv[1], sys.argv[2]
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
names = ["default", "case2_large_obstacle", "case3_pick_and_place", "case4_two_zones",
         "case5_tight_workspace", "case6_larger_obstacle", "case7_new_obstacle",
         "case8_hot_zones", "puma560_cell", "generic7dof_cell", "ur5e_cell"]
rows, savings = [], []
for name in names:
    out = os.path.join(work, name)
    # A folder left by an earlier run would make arm_plan refuse and leave its old summary.
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([arm_plan, "run", os.path.join(root, "scenarios", name + ".yaml"), "--out", out,
                    "--quiet"], check=False)
    s = json.load(open(os.path.join(out, "summary.json")))
    text = open(os.path.join(root, "scenarios", name + ".yaml")).read()
    label = f"`{name}`" + (" (URDF)" if "urdf:" in text else "")
    saving = s["trajectory_saving_percent"]
    savings.append(saving)
    rows.append(f"| {label} | {s['dof']} | {s['nodes']} | {s['shortest_path_energy']:.1f} | "
                f"{s['initial_path_energy']:.1f} | {s['energy_saving_percent']:.1f} % | "
                f"{len(s['replans'])} | {s['rest_to_rest_energy']:.1f} in "
                f"{s['rest_to_rest_motion_time']:.1f} s | {s['energy']:.1f} in "
                f"{s['motion_time']:.1f} s | {saving:.1f} % |")
print("| scenario | DoF | nodes | shortest path [J] | energy-optimal path [J] | saving | replans | "
      "rest-to-rest [J] | smooth [J] | trajectory saving |")
print("|---|---|---|---|---|---|---|---|---|---|")
print("\n".join(rows))
print(f"\nThe median trajectory saving over these scenarios is {statistics.median(savings):.1f} %.")
