#!/usr/bin/env bash
# The trajectory stage's results: every shipped scenario's executed energy and motion time,
# smooth against the rest-to-rest plan on the same route, and the roadmap-density sweep of the
# PUMA 560 cell (seeds 11, 23, 37; 300 to 10 000 nodes; `evaluation: fast`). One run gives
# both modes: summary.json reports the executed (smooth) energy and the rest-to-rest energy of
# the same route. Prints a Markdown section (bench/regenerate.sh appends it to
# docs/benchmarks.md).
#   bench/trajectory_sweep.sh [BUILD_DIR]      (default: build)
set -euo pipefail
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
row() {  # summary.json, label columns...
  python3 - "$@" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
e, r = s["energy"], s["rest_to_rest_energy"]
if not r:  # no motor model (the comparison setups price length only)
    sys.exit(0)
t, tr = s["motion_time"], s["rest_to_rest_motion_time"]
saving = 100.0 * (1.0 - e / r) if r else float("nan")
print("| " + " | ".join(sys.argv[2:]) +
      f" | {r:.2f} | {e:.2f} | {saving:.1f} | {tr:.2f} | {t:.2f} |")
PY
}
cat <<'MD'
## Smooth trajectories

`bench/trajectory_sweep.sh`: `arm_plan run` of every shipped scenario with the default
`trajectory: {mode: smooth}`. *Rest-to-rest* is the executed route (replans included) with the
arm stopping at every node, simulated with RK4; *smooth* is what the trajectory stage executes
on the same route (shortcuts, blends, RK4-verified). Energies in J, motion times in s.

| scenario | rest-to-rest [J] | smooth [J] | saving [%] | rest-to-rest time [s] | smooth time [s] |
|---|---|---|---|---|---|
MD
savings=()
for f in "$root"/scenarios/*.yaml; do
  name=$(basename "$f" .yaml)
  "$root/$build/arm_plan" run "$f" --out "$work/$name" --quiet || true
  [ -f "$work/$name/summary.json" ] || continue
  line=$(row "$work/$name/summary.json" "$name")
  [ -n "$line" ] || continue
  echo "$line"
  savings+=("$(echo "$line" | awk -F'|' '{print $5}')")
done
printf '%s\n' "${savings[@]}" | sort -g | awk '{a[NR]=$1} END {
  m = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
  printf "\nMedian saving over the %d scenarios with a motor model: %.1f %%. (The thesis'\''s\ncomparison setups `cmp1`-`cmp5` price length only and have no energies.)\n", NR, m }'
cat <<'MD'

### Roadmap density (PUMA 560 cell)

`scenarios/puma560_cell.yaml` with `evaluation: fast`, only `roadmap.nodes` and `seed`
changed. The rest-to-rest plan stops at every node, so a denser roadmap (shorter edges, more
nodes on the path) can cost more; the smooth column is the same route after the trajectory
stage.

| seed | nodes | rest-to-rest [J] | smooth [J] | saving [%] | rest-to-rest time [s] | smooth time [s] |
|---|---|---|---|---|---|---|
MD
for seed in 11 23 37; do
  for n in 300 1000 3000 10000; do
    f="$work/cell_${seed}_$n.yaml"
    sed "s/roadmap: {nodes: [0-9]*, k: 10, seed: [0-9]*,/roadmap: {nodes: $n, k: 10, seed: $seed,/; s/^simulation: {/simulation: {evaluation: fast, /" \
      "$root/scenarios/puma560_cell.yaml" >"$f"
    "$root/$build/arm_plan" run "$f" --out "$work/cell_${seed}_$n" --quiet || true
    [ -f "$work/cell_${seed}_$n/summary.json" ] &&
      row "$work/cell_${seed}_$n/summary.json" "$seed" "$n" | tee -a "$work/density.md"
  done
done
python3 - "$work/density.md" <<'PY'
import sys
rows = [[c.strip() for c in l.strip().strip("|").split("|")] for l in open(sys.argv[1])]
print()
for seed in sorted({r[0] for r in rows}, key=int):
    mine = [r for r in rows if r[0] == seed]
    smaller = [float(r[3]) for r in mine if int(r[1]) < 10000]
    dense = [float(r[3]) for r in mine if int(r[1]) == 10000]
    if smaller and dense:
        gap = 100.0 * (dense[0] / min(smaller) - 1.0)
        print(f"- seed {seed}: smooth at 10 000 nodes {dense[0]:.2f} J, {gap:+.1f} % against the "
              f"best smaller roadmap ({min(smaller):.2f} J).")
PY
