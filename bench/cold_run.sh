#!/usr/bin/env bash
# Cold `arm_plan run` of the PUMA 560 cell with more roadmap nodes, per energy evaluation mode,
# and of the generic 7-DoF cell at 10^5 nodes with the default evaluation: wall time of the whole
# run (roadmap build, energies, planning, execution, outputs), peak resident memory and the path
# cost, so the modes can be compared on the same machine in one go. Prints a Markdown section
# (bench/regenerate.sh appends it to docs/benchmarks.md).
#   bench/cold_run.sh [BUILD_DIR] [NODES...]      (default: build, 1000 10000)
# Eager runs above 2000 nodes are skipped (minutes); their time grows with the edge count.
set -euo pipefail
build=${1:-build}
shift || true
nodes=("$@")
[ ${#nodes[@]} -eq 0 ] && nodes=(1000 10000)
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat <<'MD'
## Cold runs

`bench/cold_run.sh`: `arm_plan run` of `scenarios/puma560_cell.yaml` with more roadmap nodes,
from nothing (roadmap, energies, planning, execution, outputs), on all cores, once per energy
evaluation mode (`lazy` is the default), and of `scenarios/generic7dof_cell.yaml` with 10^5
nodes and the default evaluation. Eager runs above 2000 nodes are left out (minutes). *Peak
RSS*: the process's peak resident memory. *RK4 edges*: edges whose energy is an RK4
simulation.

| scenario | nodes | evaluation | directed edges | wall [s] | peak RSS [MiB] | path cost | RK4 edges |
|---|---|---|---|---|---|---|---|
MD
# One cold run: scenario, nodes, evaluation mode.
run() {
  local scenario=$1 n=$2 mode=$3
  local f="$work/${scenario}_${n}_$mode.yaml" out="$work/out_${scenario}_${n}_$mode"
  sed "s/roadmap: {nodes: [0-9]*,/roadmap: {nodes: $n,/; s/^simulation: {/simulation: {evaluation: $mode, /" \
    "$root/scenarios/$scenario.yaml" >"$f"
  python3 - "$root/$build/arm_plan" "$f" "$out" "$scenario" "$n" "$mode" <<'PY'
import json, resource, subprocess, sys, time
exe, scenario_file, out, scenario, nodes, mode = sys.argv[1:7]
start = time.monotonic()
subprocess.run([exe, "run", scenario_file, "--out", out, "--quiet"], check=True)
wall = time.monotonic() - start
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
s = json.load(open(f"{out}/summary.json"))
print(f"| {scenario} | {nodes} | {mode} | {s['edges']} | {wall:.2f} | {rss:.0f} | "
      f"{s['cost']:.6f} | {s['simulated_edges']} |")
PY
}
for n in "${nodes[@]}"; do
  for mode in eager fast lazy; do
    [ "$mode" = eager ] && [ "$n" -gt 2000 ] && continue
    run puma560_cell "$n" "$mode"
  done
done
run generic7dof_cell 100000 lazy
