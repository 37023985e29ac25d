#!/usr/bin/env bash
# The project's own CI gate: score the demo (a 0.5 s window of every sequence,
# image detector) with Makefile.eval and check every model against the
# committed baseline (tests/data/baseline). Usage: SOURCE_DIR BUILD_DIR OUT_DIR
set -euo pipefail
src=$1 build=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
cd "$src"
make --no-print-directory -f Makefile.eval BUILD="$build" MANIFEST="$build/assets/demo/manifest.json" \
  EVAL="$out" DETECTOR=image FRAMES=600:650 -j2 tables >"$out/make.log" 2>&1 ||
  { tail -20 "$out/make.log"; exit 1; }
make --no-print-directory -f Makefile.eval BUILD="$build" MANIFEST="$build/assets/demo/manifest.json" \
  EVAL="$out" DETECTOR=image FRAMES=600:650 BASELINE=tests/data/baseline \
  TOLERANCES=tests/data/baseline/tolerances.json check
