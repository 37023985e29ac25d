#!/usr/bin/env bash
# The main job on the built-in default avatar and demo data: installs what is
# missing, builds, and renders the demo expression sweep to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
scripts/install-deps.sh
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${JOBS:-2}" --target avatar-eval avatars demo_sequences
"$BUILD"/pipeline/avatar-eval info | head -4
"$BUILD"/pipeline/avatar-eval render \
  --coeffs "$BUILD"/assets/demo/expression_sweep.npy --spp 4 --out out/demo
echo "demo: frames in out/demo/ (frame_000025.png: jawOpen, frame_000125.png: smile)"
