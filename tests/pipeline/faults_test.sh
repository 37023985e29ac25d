#!/usr/bin/env bash
# Faults (issue 16): outputs on a full file system and into a read-only
# folder, an input that disappears mid-batch, and SIGKILL at random points of
# `score`, `render` and a `make` batch. Every case ends with a one-line error
# naming the path, or its re-run gives the bytes of an uninterrupted run; no
# case leaves a results.json, table, cache entry or frame that a later run
# would trust and that is not whole.
#
# Needs root for the tmpfs mounts (full disk, read-only); without them those
# cases are skipped and said so.
# Usage: faults_test.sh CLI MAKEFILE_EVAL DEMO_MANIFEST TMP_DIR [KILLS]
# KILLS (default 100) is the number of random kill points, split between
# score (70%), render (10%) and the make batch (the rest, 20%).
set -u
# shellcheck source=batch_common.sh
source "$(dirname "$0")/batch_common.sh"
CLI=$1 MAKEFILE_EVAL=$2 DEMO_MANIFEST=$3 TMP=$4 KILLS=${5:-100}
fail() {
  echo "faults_test: FAIL: $*" >&2
  exit 1
}
say() { echo "faults_test: $*"; }
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
DEMO=$(cd "$(dirname "$DEMO_MANIFEST")" && pwd)
GT=$DEMO/gt/amara_descriptive.npy
PRED=$DEMO/predictions/delay_80ms/amara_descriptive.npy
MOUNTS=()
cleanup() {
  local m
  for m in "${MOUNTS[@]}"; do umount "$m" 2> /dev/null; done
}
trap cleanup EXIT
rm -rf "$TMP"
mkdir -p "$TMP" && cd "$TMP" || fail "$TMP: cannot create"

# A score of 12 frames, oracle (the faults are about files, not pixels; a run
# still loads, decodes, scores and writes, and loading is most of its time).
SCORE=(score --gt "$GT" --pred "$PRED" --frames 600:612 --detector oracle --bootstrap 100
  --threads 1)

# One-line error naming $2 (a path), non-zero exit; $1 = the stderr file.
expect_error() {
  local err=$1 path=$2 what=$3
  [ "$(wc -l < "$err")" -eq 1 ] || fail "$what: expected one line of error, got: $(cat "$err")"
  grep -q "avatar-eval: error: .*$path" "$err" || fail "$what: the error does not name $path: $(cat "$err")"
}

# No file under $1 but those listed in $2 (a snapshot taken before; empty
# folders, e.g. the cache's, do not count).
expect_unchanged() {
  find "$1" -type f | LC_ALL=C sort > "$TMP/after.txt"
  cmp -s "$2" "$TMP/after.txt" || fail "$3: left files behind: $(comm -13 "$2" "$TMP/after.txt" | head -5 | tr '\n' ' ')"
}

"$CLI" "${SCORE[@]}" --no-cache --out ref_score > /dev/null 2>&1 || fail "reference score failed"
"$CLI" render --coeffs "$PRED" --frames 600:604 --out ref_render > /dev/null 2>&1 ||
  fail "reference render failed"
ran_mounts=0

# ------------------------------------------------------------ full disk
if mkdir -p full && mount -t tmpfs -o size=2m tmpfs full 2> /dev/null; then
  MOUNTS+=("$TMP/full")
  ran_mounts=1
  # Fill it but for 8 KB: the first small writes succeed, a later one fails.
  head -c $((2 * 1024 * 1024 - 8 * 1024)) /dev/zero > full/filler 2> /dev/null
  find full -type f | LC_ALL=C sort > before.txt
  n=0
  for cmd in "score" "render" "cache" "check" "compare-images"; do
    case $cmd in
      score) args=("${SCORE[@]}" --no-cache --out full/r) ;;
      render) args=(render --coeffs "$PRED" --frames 600:610 --out full/frames) ;;
      cache) args=("${SCORE[@]}" --cache full/cache --out full/r2) ;;
      check) args=(check --baseline ref_score/results.json --results ref_score/results.json
        --junit full/j.xml --markdown full/s.md --json full/v.json) ;;
      compare-images) args=(compare-images --reference ref_render/frame_000600.png
        --test ref_render/frame_000603.png --diff full/diff.png) ;;
    esac
    rc=0
    "$CLI" "${args[@]}" > /dev/null 2> err.txt || rc=$?
    [ $rc -ne 0 ] || fail "full disk: $cmd succeeded on a full file system"
    expect_error err.txt "$TMP/full\|full/" "full disk: $cmd"
    grep -qi "no space\|write" err.txt || fail "full disk: $cmd: the error does not say why: $(cat err.txt)"
    expect_unchanged full before.txt "full disk: $cmd"
    n=$((n + 1))
  done
  say "full disk (tmpfs, 8 KB free): $n commands (score, render, score --cache, check reports, compare-images --diff) failed with one" \
    "line naming the path, nothing left behind"
else
  say "full disk: skipped (cannot mount a tmpfs here: not root?)"
fi

# ------------------------------------------------------------ read-only
if mkdir -p ro && mount -t tmpfs -o ro,size=1m tmpfs ro 2> /dev/null; then
  MOUNTS+=("$TMP/ro")
  ran_mounts=1
  for args in "${SCORE[*]} --no-cache --out ro/r" "render --coeffs $PRED --frames 600:602 --out ro/f" \
    "check --baseline ref_score/results.json --results ref_score/results.json --junit ro/j.xml"; do
    rc=0
    # shellcheck disable=SC2086
    "$CLI" $args > /dev/null 2> err.txt || rc=$?
    [ $rc -ne 0 ] || fail "read-only: '$args' succeeded"
    expect_error err.txt "ro/" "read-only: ${args%% *}"
    [ -z "$(ls -A ro)" ] || fail "read-only: files appeared"
  done
  say "read-only folder: score, render, check failed with one line naming the path"
else
  say "read-only folder: skipped (cannot mount here)"
fi

# ------------------------------------------------------------ SIGKILL
# Kills `$CLI ARGS... --out DIR` after a random delay in [0, MAX_MS] ms, then
# re-runs it to completion; the folder must equal REF byte for byte.
kill_and_rerun() {
  local ref=$1 max_ms=$2 dir=$3
  shift 3
  local delay=$((RANDOM % max_ms))
  rm -rf "$dir"
  "$CLI" "$@" --out "$dir" > /dev/null 2>&1 &
  local pid=$!
  sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
  kill -KILL "$pid" 2> /dev/null
  wait "$pid" 2> /dev/null
  # Killed: a folder whose results.json exists is whole (results.json is
  # moved into place last); anything else is in a hidden staging folder.
  if [ -e "$dir/results.json" ]; then
    local f
    for f in $(cd "$ref" && find . -type f); do
      cmp -s "$ref/$f" "$dir/$f" || fail "killed after $delay ms: $dir has results.json but $f differs"
    done
  fi
  "$CLI" "$@" --out "$dir" > /dev/null 2>&1 || fail "re-run after a kill at $delay ms failed"
  diff -r "$ref" "$dir" > /dev/null || fail "re-run after a kill at $delay ms differs from $ref"
  echo "$delay"
}
n_score=$((KILLS * 7 / 10)) n_render=$((KILLS / 10))
n_make=$((KILLS - n_score - n_render))
# A run's length, to spread the kills over it.
t0=$(date +%s%N)
"$CLI" "${SCORE[@]}" --cache cache --out timing > /dev/null 2>&1
score_ms=$((($(date +%s%N) - t0) / 1000000 + 50))
killed_at=()
phase=$SECONDS
for ((i = 0; i < n_score; ++i)); do
  # The GT cache is shared by all runs: a kill mid-entry must not poison it.
  killed_at+=("$(kill_and_rerun ref_score "$score_ms" k_score "${SCORE[@]}" --cache cache)") || exit 1
done
say "score: $n_score kills at random points in [0, $score_ms) ms, every re-run identical" \
  "to the uninterrupted one (GT cache shared by all of them), $((SECONDS - phase)) s"
t0=$(date +%s%N)
"$CLI" render --coeffs "$PRED" --frames 600:604 --out timing_r > /dev/null 2>&1
render_ms=$((($(date +%s%N) - t0) / 1000000 + 50))
phase=$SECONDS
for ((i = 0; i < n_render; ++i)); do
  kill_and_rerun ref_render "$render_ms" k_render render --coeffs "$PRED" --frames 600:604 > /dev/null ||
    exit 1
done
say "render: $n_render kills in [0, $render_ms) ms, every re-run identical, $((SECONDS - phase)) s"

# The cache holds whole entries only: each one verifies.
"$CLI" "${SCORE[@]}" --cache cache --out k_final > /dev/null 2> err.txt || fail "final score failed"
grep -q "GT cache entry" err.txt && fail "the GT cache had a bad entry after the kills: $(cat err.txt)"

# A make batch killed again and again (the reduced demo manifest, oracle):
# after each kill every results.json present is whole; the last run
# finishes and equals an uninterrupted batch.
write_reduced_manifest "$DEMO" manifest.json
MAKE_ARGS=(-f "$MAKEFILE_EVAL" "CLI=$CLI" "MANIFEST=$TMP/manifest.json" FRAMES=600:620
  DETECTOR=oracle SHARD=10 THREADS=1 "EXTRA=--bootstrap 100")
make "${MAKE_ARGS[@]}" EVAL=A -j2 > a.log 2>&1 || fail "uninterrupted batch failed"
t0=$(date +%s%N)
make "${MAKE_ARGS[@]}" EVAL=T -j2 > /dev/null 2>&1
make_ms=$((($(date +%s%N) - t0) / 1000000))
kills=0
phase=$SECONDS
while [ $kills -lt "$n_make" ]; do
  delay=$((RANDOM % make_ms))
  setsid make "${MAKE_ARGS[@]}" EVAL=B -j2 > b.log 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
  pgid=$(ps -o pgid= -p "$pid" 2> /dev/null | tr -d ' ')
  [ -n "$pgid" ] && kill -KILL -- "-$pgid" 2> /dev/null
  wait "$pid" 2> /dev/null
  kills=$((kills + 1))
  # One `table` over every results.json present: a file that is not whole
  # fails it, named (one process, not one per file: a start costs ~0.5 s).
  mapfile -t present < <(find B -name results.json -not -path '*/.*' 2> /dev/null)
  if [ ${#present[@]} -gt 0 ]; then
    "$CLI" table --by pooled "${present[@]}" > /dev/null 2> err.txt ||
      fail "make killed at $delay ms: a results.json is not whole: $(cat err.txt)"
  fi
  for t in B/comparison.md B/comparison.csv B/models/*/table.md; do
    [ -e "$t" ] || continue
    [ -s "$t" ] || fail "make killed at $delay ms: $t is empty"
  done
done
make "${MAKE_ARGS[@]}" EVAL=B -j2 > b.log 2>&1 || fail "batch re-run after $kills kills failed"
compared=$(compare_outputs A B) || exit 1
say "make batch: $kills kills at random points in [0, $make_ms) ms of a ${make_ms}-ms batch" \
  "(each followed by a whole-results check), then a re-run: $compared files identical to" \
  "the uninterrupted batch, $((SECONDS - phase)) s"

# ------------------------------------------------------------ input gone
# A prediction deleted while the batch runs: make stops naming it; put back,
# the re-run equals the uninterrupted batch.
rm -rf C
victim=$DEMO/predictions/smooth_s4/kenji_conversation.npy
cp "$victim" victim.npy
python3 - "$TMP/manifest.json" "$TMP/victim.npy" << 'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for model in m["models"]:
    if model["name"] == "smooth_s4":
        model["predictions"] = sys.argv[2].rsplit("/", 1)[0] + "/smooth_s4_copy"
json.dump(m, open(sys.argv[1].replace("manifest.json", "manifest_c.json"), "w"))
PY
mkdir -p smooth_s4_copy && cp "$DEMO"/predictions/smooth_s4/*.npy smooth_s4_copy/
C_ARGS=(-f "$MAKEFILE_EVAL" "CLI=$CLI" "MANIFEST=$TMP/manifest_c.json" FRAMES=600:620
  DETECTOR=oracle SHARD=10 THREADS=1 "EXTRA=--bootstrap 100")
make "${C_ARGS[@]}" EVAL=C -j1 > c.log 2>&1 &
pid=$!
while [ ! -e C/shards/copy ] && kill -0 $pid 2> /dev/null; do sleep 0.05; done
rm -f smooth_s4_copy/kenji_conversation.npy
rc=0
wait $pid || rc=$?
if [ $rc -ne 0 ]; then
  grep -q "smooth_s4_copy/kenji_conversation.npy" c.log ||
    fail "input gone: make failed without naming the file: $(tail -3 c.log)"
  how="make stopped naming smooth_s4_copy/kenji_conversation.npy"
else
  how="the file was read before it went (the run finished)"
fi
while IFS= read -r f; do
  "$CLI" table --by pooled "$f" > /dev/null 2>&1 || fail "input gone: $f is not whole"
done < <(find C -name results.json -not -path '*/.*')
cp victim.npy smooth_s4_copy/kenji_conversation.npy
make "${C_ARGS[@]}" EVAL=C -j2 > c2.log 2>&1 || fail "input gone: the re-run failed: $(tail -3 c2.log)"
for f in $(cd A && find models -name results.json); do
  # The prediction's path differs (a copy); the scores may not.
  "$CLI" check --baseline "A/$f" --results "C/$f" > /dev/null 2>&1 ||
    fail "input gone: C/$f scores differ from A/$f"
done
say "input gone mid-batch: $how; put back, the re-run's scores equal the uninterrupted batch"

[ $ran_mounts = 1 ] || say "(the tmpfs cases could not run)"
say "ok"
