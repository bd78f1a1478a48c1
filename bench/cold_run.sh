#!/usr/bin/env bash
# Cold `arm_plan run` of the PUMA 560 cell with more roadmap nodes, per energy evaluation mode:
# wall time of the whole run (roadmap build, energies, planning, execution, outputs) and the
# path cost, so the modes can be compared on the same machine in one go. Prints a Markdown
# section (bench/regenerate.sh appends it to docs/benchmarks.md).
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
## Cold runs of the PUMA 560 cell

`bench/cold_run.sh`: `arm_plan run` of `scenarios/puma560_cell.yaml` with more roadmap nodes,
from nothing (roadmap, energies, planning, execution, outputs), on all cores, once per energy
evaluation mode. Eager runs above 2000 nodes are left out (minutes). *RK4 edges*: edges whose
energy is an RK4 simulation.

| nodes | evaluation | directed edges | wall [s] | path cost | RK4 edges |
|---|---|---|---|---|---|
MD
for n in "${nodes[@]}"; do
  for mode in eager fast lazy; do
    [ "$mode" = eager ] && [ "$n" -gt 2000 ] && continue
    f="$work/cell_${n}_$mode.yaml"
    sed "s/roadmap: {nodes: [0-9]*,/roadmap: {nodes: $n,/; s/^simulation: {/simulation: {evaluation: $mode, /" \
      "$root/scenarios/puma560_cell.yaml" >"$f"
    start=$(date +%s.%N)
    "$root/$build/arm_plan" run "$f" --out "$work/out_${n}_$mode" --quiet
    end=$(date +%s.%N)
    python3 - "$work/out_${n}_$mode/summary.json" "$n" "$mode" "$start" "$end" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
wall = float(sys.argv[5]) - float(sys.argv[4])
print(f"| {sys.argv[2]} | {sys.argv[3]} | {s['edges']} | {wall:.2f} | {s['cost']:.6f} | {s['simulated_edges']} |")
PY
  done
done
