#!/usr/bin/env bash
# Installs what is missing, builds everything, checks formatting and runs the
# whole test suite: the fast subset first, then the slow one.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
scripts/install-deps.sh
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${JOBS:-2}"
scripts/check-format.sh
cd "$BUILD"
ctest -L fast --output-on-failure -j"${JOBS:-2}"
ctest -LE fast --output-on-failure -j"${JOBS:-2}"
