#!/usr/bin/env bash
# The main job on the built-in avatars and demo data: installs what is
# missing, builds, scores every demo prediction (12 degraded models x 6
# sequences) against the GT with the paper's protocol through Makefile.eval,
# and prints the comparison table (all sequences, by task, by subject).
#
# FRAMES=A:B picks the window of every sequence (default 600:900, 3 s each:
# about 6 min on 2 cores); FRAMES= scores the whole 30 s sequences (~75 min).
# DETECTOR=oracle scores with the exact projected landmarks (no rendering).
# Make runs up to JOBS avatars' `score --items` processes at once, each with
# one frame worker per core (THREADS=0).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
FRAMES=${FRAMES-600:900}
DETECTOR=${DETECTOR:-image}
scripts/install-deps.sh
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${JOBS:-2}" --target avatar-eval avatars demo_sequences landmark_model
make -s --no-print-directory -f Makefile.eval BUILD="$BUILD" \
  MANIFEST="$BUILD/assets/demo/manifest.json" EVAL=out/demo-eval \
  DETECTOR="$DETECTOR" FRAMES="$FRAMES" THREADS=0 -j"${JOBS:-2}" all
echo "demo: tables in out/demo-eval/ (comparison.md/.csv/.tex, models/<model>/table.md)"
