#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz/) with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in a build folder of their own, then runs each
# harness for SECONDS (default 10) and prints one line per reader: executions,
# seconds, crashes (crash/leak/timeout/OOM artifacts), corpus size.
#
#   scripts/fuzz.sh [SECONDS] [READER...]    e.g. scripts/fuzz.sh 60 npy gltf
#
# READER is a harness name without its module and "_fuzz" (npy, gltf, ...;
# default: all). Environment: FUZZ_BUILD (build folder, default build-fuzz),
# JOBS (build parallelism, default 2), FUZZ_TIMEOUT (seconds per input,
# default 10), FUZZ_RSS_MB (memory limit, default 2048), FUZZ_RUNS (stop a
# harness after this many executions, before SECONDS if it gets there first;
# default: no limit), FUZZ_JOBS (harnesses run side by side, default 2).
#
# Each reader's corpus grows in FUZZ_BUILD/fuzz-corpus/READER across runs,
# seeded from tests/fuzz/corpus/READER (never written to). Findings go to
# FUZZ_BUILD/fuzz-artifacts/READER/ (reproduce one with
# `FUZZ_BUILD/tests/fuzz/<harness> <file>`), every run is appended to
# FUZZ_BUILD/fuzz-history.tsv. Exits 1 when a harness found something.
#
# The readers' input limits (decoder/input_limits.h) are lowered to 256 MiB
# and 16 M pixels here, below the memory limit, so an input that stays within
# them cannot exhaust memory; an allocation beyond them is a missing check.
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${1:-10}
shift || true
BUILD=${FUZZ_BUILD:-build-fuzz}
TIMEOUT=${FUZZ_TIMEOUT:-10}
RSS_MB=${FUZZ_RSS_MB:-2048}

scripts/install-deps.sh
CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DAE_FUZZ=ON -DAE_BUILD_TESTS=OFF \
  -DAE_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" \
  >/dev/null
cmake --build "$BUILD" -j"${JOBS:-2}" --target fuzzers

mapfile -t harnesses < <(cd "$BUILD/tests/fuzz" && ls -- *_fuzz | sort)
export AE_MAX_INPUT_BYTES=$((256 << 20)) AE_MAX_IMAGE_PIXELS=$((16 << 20))
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# One harness: writes its table row to $rows/READER.row, and READER.found
# when it found something. libFuzzer runs one thread, so FUZZ_JOBS
# (default 2) harnesses run side by side.
rows=$(mktemp -d)
trap 'rm -rf "$rows"' EXIT
run_one() {
  local h=$1 reader corpus artifacts before log start rc end secs execs crashes files kib
  reader=${h%_fuzz}
  reader=${reader#*_}
  corpus=$BUILD/fuzz-corpus/$reader
  artifacts=$BUILD/fuzz-artifacts/$reader
  mkdir -p "$corpus" "$artifacts"
  before=$(find "$artifacts" -type f | wc -l)
  log=$BUILD/fuzz-logs/$reader.log
  mkdir -p "$(dirname "$log")"
  start=$(date +%s.%N)
  set +e
  "$BUILD/tests/fuzz/$h" "$corpus" "tests/fuzz/corpus/$reader" -max_total_time="$SECS" \
    -timeout="$TIMEOUT" -rss_limit_mb="$RSS_MB" -malloc_limit_mb="$RSS_MB" \
    -print_final_stats=1 -artifact_prefix="$artifacts/" ${FUZZ_RUNS:+-runs="$FUZZ_RUNS"} \
    >"$log" 2>&1
  rc=$?
  set -e
  end=$(date +%s.%N)
  secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  crashes=$(($(find "$artifacts" -type f | wc -l) - before))
  if [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes=1; fi  # died without an artifact
  files=$(find "$corpus" -type f | wc -l)
  kib=$(du -sk "$corpus" | cut -f1)
  printf '%-16s %12s %8s %8s %8s %9s\n' "$reader" "${execs:-?}" "$secs" "$crashes" \
    "$files" "${kib}K" >"$rows/$reader.row"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$reader" "${execs:-0}" "$secs" \
    "$crashes" "$files" >>"$BUILD/fuzz-history.tsv"
  if [ "$crashes" -gt 0 ]; then
    touch "$rows/$reader.found"
    echo "fuzz: $reader: see $log and $artifacts/" >&2
  fi
}
selected=()
for h in "${harnesses[@]}"; do
  reader=${h%_fuzz}
  reader=${reader#*_}
  if [ $# -gt 0 ] && [[ " $* " != *" $reader "* ]]; then continue; fi
  selected+=("$reader:$h")
done
running=0
for s in "${selected[@]}"; do
  run_one "${s#*:}" &
  running=$((running + 1))
  if [ "$running" -ge "${FUZZ_JOBS:-2}" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
found=0
printf '%-16s %12s %8s %8s %8s %9s\n' reader executions seconds crashes corpus bytes
for s in "${selected[@]}"; do
  reader=${s%%:*}
  if [ -f "$rows/$reader.row" ]; then
    cat "$rows/$reader.row"
  else
    printf '%-16s (no result: the run of its harness failed)\n' "$reader"
    found=1
  fi
  if [ -e "$rows/$reader.found" ]; then found=1; fi
done
exit "$found"
