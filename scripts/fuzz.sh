#!/usr/bin/env bash
# Builds the libFuzzer harness of the scenario loader with clang (ASan + UBSan) and runs it for
# FUZZ_SECONDS (default 60) from a seed corpus of the shipped scenarios. Exit non-zero on a
# finding (the crashing input is left in build-fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh clang libclang-rt-dev
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DARMPLAN_BUILD_FUZZER=ON -DARMPLAN_BUILD_TESTS=OFF -DARMPLAN_BUILD_BENCHMARKS=OFF \
  -DARMPLAN_BUILD_APPS=OFF -DARMPLAN_SANITIZE=address,undefined >/dev/null
cmake --build build-fuzz -j2 --target fuzz_scenario
corpus=build-fuzz/corpus
mkdir -p "$corpus"
cp scenarios/*.yaml "$corpus/"
cd build-fuzz
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
  ./fuzz_scenario -max_total_time="${FUZZ_SECONDS:-60}" -timeout=10 -rss_limit_mb=4096 \
  -print_final_stats=1 corpus 2>&1 | tail -n 25
