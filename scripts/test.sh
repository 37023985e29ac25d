#!/usr/bin/env bash
# Installs what is missing, builds everything, checks formatting and runs the
# whole test suite: the fast subset first, then the slow one, then a short
# fuzz pass (scripts/fuzz.sh: every reader's libFuzzer harness for
# FUZZ_SECONDS each, default 3, under 2 minutes in all, after its own clang
# build in build-fuzz).
#
#   scripts/test.sh              the above (what CI runs)
#   scripts/test.sh --sanitize   an AddressSanitizer + UndefinedBehaviorSanitizer
#                                build (BUILD, default build-asan) and its fast
#                                suite; any report fails the test that made it
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  BUILD=${BUILD:-build-asan}
  SRC=$PWD
  scripts/install-deps.sh
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DAE_SANITIZE=address,undefined \
    -DAE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-2}"
  cd "$BUILD"
  # Leaks are reported at exit; the suppressions name third-party libraries'
  # own one-time allocations only. The Python module's tests need the ASan
  # runtime preloaded into python3 and are left to the normal build.
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0
  export LSAN_OPTIONS=suppressions=$SRC/tests/sanitizers/lsan.supp:print_suppressions=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest -L fast --output-on-failure -j"${JOBS:-2}" -E "python_module"
  exit 0
fi
if [ $# -gt 0 ]; then
  echo "usage: scripts/test.sh [--sanitize]" >&2
  exit 2
fi
BUILD=${BUILD:-build}
ROOT=$PWD
scripts/install-deps.sh
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${JOBS:-2}"
scripts/check-format.sh
cd "$BUILD"
ctest -L fast --output-on-failure -j"${JOBS:-2}"
ctest -LE fast --output-on-failure -j"${JOBS:-2}"
cd "$ROOT"
scripts/fuzz.sh "${FUZZ_SECONDS:-3}"
