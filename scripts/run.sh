#!/usr/bin/env bash
# Builds armplan and runs arm_plan (default scenario, or the given arguments).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >&2
exec "${BUILD_DIR:-build}/arm_plan" "$@"
