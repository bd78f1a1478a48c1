#!/usr/bin/env bash
# Installs armplan's build dependencies from Debian packages if any is missing (needs root).
set -euo pipefail
PKGS=(cmake ninja-build g++ libeigen3-dev libfcl-dev libccd-dev libompl-dev
      libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libyaml-cpp-dev
      libtbb-dev liburdfdom-dev libassimp-dev libnlopt-cxx-dev liboctomap-dev libjs-three libgtest-dev libgmock-dev libbenchmark-dev
      python3 python3-jsonschema python3-venv python3-dev chromium)
missing=()
for p in "${PKGS[@]}" "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
