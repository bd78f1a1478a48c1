#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the scenario loader, the roadmap file loader, the URDF
# importer and the command-line parser with clang (ASan + UBSan) and runs each for FUZZ_SECONDS (default 60):
# the scenario loader from a seed corpus of the shipped scenarios, the roadmap loader from a
# roadmap it saves itself, the URDF importer from the shipped URDF, the command line from the documented command lines (arguments
# separated by NUL bytes), from the seed FUZZ_SEED (default 1, so CI runs repeat; 0 picks one).
# Exit non-zero on a finding (the crashing input is left in
# build-fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh clang libclang-rt-dev
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DARMPLAN_BUILD_FUZZER=ON -DARMPLAN_BUILD_TESTS=OFF -DARMPLAN_BUILD_BENCHMARKS=OFF \
  -DARMPLAN_BUILD_APPS=OFF -DARMPLAN_BUILD_EXAMPLES=OFF -DARMPLAN_SANITIZE=address,undefined \
  >/dev/null
cmake --build build-fuzz -j2 --target fuzz_scenario fuzz_roadmap fuzz_cli fuzz_urdf
cd build-fuzz
mkdir -p corpus corpus_roadmap corpus_cli corpus_urdf
cp ../scenarios/*.yaml corpus/
cp ../scenarios/robots/*.urdf corpus_urdf/
k=0
for line in "run s.yaml --out o --planner dstar --threads 2 --seed 7 --roadmap r.bin --roadmap-json --force --budget 2.5 --quiet" \
            "check s.yaml --roadmap r.bin --seed 3" "compare s.yaml --out o --force" "--help" "run --help" \
            "bench a.yaml b.yaml --quick --repetitions 3 --scaling 1000 --planner astar --out o" \
            "bench --scaling 100 --google-benchmark g.json --append x.md --image-dir bench/" \
            "run s.yaml --out ../x/../../y" "run s.yaml --budget 1e6 --threads 0"; do
  printf '%s' "$line" | tr ' ' '\0' >"corpus_cli/seed$((k++))"
done
ARMPLAN_FUZZ_SEED=corpus_roadmap/seed.roadmap ./fuzz_roadmap
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1
for target in scenario roadmap urdf cli; do
  dir=corpus
  [ "$target" != scenario ] && dir=corpus_$target
  echo "-- fuzz_$target"
  ./fuzz_$target -max_total_time="${FUZZ_SECONDS:-60}" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 "$dir" 2>&1 | tail -n 12
done
