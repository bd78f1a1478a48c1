#!/usr/bin/env bash
# Runs every Google Benchmark family of bench/ once on its smallest case with a short minimum
# time, so that the benchmark programs keep building and running (CI). Fails if one errors.
#   scripts/bench_smoke.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
run() {
  local bin=$1 filter=$2
  echo "-- $bin"
  "$build/bench/$bin" --benchmark_min_time=0.01 --benchmark_filter="$filter" \
    --benchmark_out="$build/bench/$bin.smoke.json" --benchmark_out_format=json >/dev/null
  if grep -q '"error_occurred": true' "$build/bench/$bin.smoke.json"; then
    echo "$bin: a benchmark reported an error"; exit 1
  fi
  [ "$(grep -c '"run_name"' "$build/bench/$bin.smoke.json")" -gt 0 ] || { echo "$bin: nothing ran"; exit 1; }
}
run bench_dynamics '.'
run bench_sim 'BM_Edge/3$|BM_EdgeNominal/3$|BM_EdgeNominalSpeedup/3$|BM_StepDynamicsBudget/3$|BM_EdgeBatch/3/1/|BM_EdgeBatchScaling/3/'
run bench_roadmap 'BM_ConfigCheck|BM_BuildRoadmap/dof:3/nodes:1000/energy:0/threads:1/'
run bench_search 'BM_FirstSearch/0/|BM_FirstSearchRatio/0/|BM_FirstSearchRatioQueries/0/|BM_Readoff/2/|BM_Replan/3/'
run bench_planner 'BM_PlannerObstacleOnPath/0/|BM_ScanUpdate/0/|BM_BudgetedRepair/200/'
