#!/usr/bin/env bash
# Regenerates docs/benchmarks.md, its plots and JSON in docs/bench/, and the README's headline
# table from one full benchmark run: the Google Benchmark programs (medians of 3 repetitions),
# the order-effect check, the PUMA 560 cold runs, the smooth-trajectory sweep and `arm_plan bench` on the comparison setups,
# the event scenarios and the PUMA and UR5e cells, with graphs up to 10^6 nodes. Run it on an
# otherwise idle machine.
#   bench/regenerate.sh [BUILD_DIR]        (a Release build with ARMPLAN_BUILD_BENCHMARKS=ON)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work="$build/bench-report"
rm -rf "$work"
mkdir -p "$work"
gb=()
for b in dynamics sim roadmap search planner trajectory; do
  echo "bench_$b" >&2
  reps=3
  # Single builds of whole roadmaps with energies and single trajectory-stage runs, seconds each.
  [ "$b" = roadmap ] || [ "$b" = trajectory ] && reps=1
  # The trajectory stage on routes of 5, 20 and 50 waypoints (seconds each for 50).
  filter=.
  [ "$b" = trajectory ] && filter='waypoints:(5|20|50)/'
  "$build/bench/bench_$b" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
    --benchmark_filter="$filter" \
    --benchmark_out="$work/bench_$b.json" --benchmark_out_format=json >/dev/null
  gb+=(--google-benchmark "$work/bench_$b.json")
done
echo "ratio check" >&2
python3 bench/ratio_check.py "$build/arm_plan" "$work/ratio" >"$work/ratio_check.md" || true
echo "cold runs" >&2
bash bench/cold_run.sh "$build" >"$work/cold_run.md"
echo "trajectory sweep" >&2
bash bench/trajectory_sweep.sh "$build" >"$work/trajectory_sweep.md"
echo "viewer pages" >&2
# Every shipped scenario's view.html in headless Chromium; the README's screenshot is the UR5e
# cell's page just after its replan.
viewer_names=()
for f in scenarios/*.yaml; do viewer_names+=(--name "$(basename "$f" .yaml)"); done
python3 tests/viewer/check_viewer.py --cli "$build/arm_plan" --scenarios scenarios \
  --work "$work/viewer" "${viewer_names[@]}" --markdown "$work/viewer.md" \
  --screenshot-to docs/viewer.png --screenshot-of ur5e_cell --at 2.2 >&2
echo "python bindings" >&2
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install -q .
"$work/venv/bin/python" python/bench/bench_overhead.py >"$work/python.md"
echo "results table" >&2
python3 bench/results_table.py "$build/arm_plan" "$work/results" >"$work/results.md"
echo "arm_plan bench" >&2
"$build/arm_plan" bench scenarios/cmp1_91_nodes.yaml scenarios/cmp2_91_nodes.yaml \
  scenarios/cmp3_91_nodes.yaml scenarios/cmp4_182_nodes.yaml scenarios/cmp5_273_nodes.yaml \
  scenarios/case6_larger_obstacle.yaml scenarios/case7_new_obstacle.yaml \
  scenarios/case8_hot_zones.yaml scenarios/puma560_cell.yaml scenarios/ur5e_cell.yaml \
  --image-dir bench/ "${gb[@]}" --append "$work/ratio_check.md" --append "$work/cold_run.md" \
  --append "$work/trajectory_sweep.md" --append "$work/viewer.md" --append "$work/python.md" \
  --out "$work/report" >/dev/null
sed 's|Do not edit by hand; run the command again.|Do not edit by hand: `bench/regenerate.sh` (which runs this command and the programs it reads) regenerates it.|' \
  "$work/report/report.md" >docs/benchmarks.md
mkdir -p docs/bench
cp "$work"/report/*.svg "$work/report/bench.json" docs/bench/
# The README's headline: Table 4.3 of the report, between the bench:headline markers.
python3 - docs/benchmarks.md README.md "$work/results.md" <<'PY'
import re
import sys

report, readme, results = (open(p).read() for p in sys.argv[1:4])
table = re.search(r"\*\*Table 4\.3\. Processing time\*\*\n\n(.*?)\n\n", report, re.S).group(1)
date = re.search(r" on (\d{4}-\d{2}-\d{2})T", report).group(1)
head = ("<!-- bench:headline -->\nFirst plan on the thesis's comparison setups, measured by "
        f"`arm_plan bench` on {date} (machine and method in "
        f"[docs/benchmarks.md](docs/benchmarks.md)):\n\n{table}\n<!-- /bench:headline -->")
readme = re.sub(r"<!-- bench:headline -->.*?<!-- /bench:headline -->", lambda m: head, readme,
                flags=re.S)
table = f"<!-- results:table -->\n{results.strip()}\n<!-- /results:table -->"
readme = re.sub(r"<!-- results:table -->.*?<!-- /results:table -->", lambda m: table, readme,
                flags=re.S)
open(sys.argv[2], "w").write(readme)
PY
echo "docs/benchmarks.md, docs/bench/, docs/viewer.png and README.md regenerated" >&2
