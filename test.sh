#!/usr/bin/env bash
# Builds maherp with its tests and runs the whole suite; installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")"

# The training component is part of the suite unless MAHERP_WITH_TRAINING=0.
MAHERP_WITH_TRAINING=${MAHERP_WITH_TRAINING:-1} scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

cmake --preset dev >/dev/null
cmake --build --preset dev -j "$jobs"
ctest --preset dev -j "$jobs"

# The installed package must stay usable from a separate project (find_package(maherp)).
if [[ -x scripts/test-install.sh ]]; then
  scripts/test-install.sh build/dev
fi
