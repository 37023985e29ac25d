#!/usr/bin/env bash
# Batch scoring with Makefile.eval (issue 6 bar), on a reduced demo manifest:
#   (a) one `make` produces per-model and comparison tables;
#   (b) a run killed mid-way (SIGKILL to the whole make process group) leaves
#       no incomplete results.json, and re-running it finishes with the same
#       bytes as the uninterrupted run;
#   (c) a further run with nothing changed does no scoring or rendering
#       (nothing is rewritten; `make -n` lists no score either).
#
# Usage: batch_test.sh CLI MAKEFILE_EVAL DEMO_MANIFEST TMP_DIR
# (registered in tests/pipeline/CMakeLists.txt; label slow).
set -u
# shellcheck source=batch_common.sh
source "$(dirname "$0")/batch_common.sh"

if [ $# -ne 4 ]; then
  echo "usage: $0 CLI MAKEFILE_EVAL DEMO_MANIFEST TMP_DIR" >&2
  exit 2
fi
CLI=$1
MAKEFILE_EVAL=$2
DEMO_MANIFEST=$3
TMP=$4

fail() {
  echo "batch_test: FAIL: $*" >&2
  exit 1
}
say() { echo "batch_test: $*"; }

# Inputs: the binary and the generated assets (targets avatar-eval, avatars,
# demo_sequences, landmark_model; all part of ALL).
[ -x "$CLI" ] || fail "$CLI: not built (build the avatar-eval target)"
[ -f "$MAKEFILE_EVAL" ] || fail "$MAKEFILE_EVAL: missing"
[ -f "$DEMO_MANIFEST" ] || fail "$DEMO_MANIFEST: missing (build the demo_sequences target)"
DEMO=$(cd "$(dirname "$DEMO_MANIFEST")" && pwd)
ASSETS=$(dirname "$DEMO")
SEQS="amara_descriptive kenji_conversation"
MODELS="copy delay_80ms smooth_s4"
for s in $SEQS; do
  [ -f "$DEMO/gt/$s.npy" ] || fail "$DEMO/gt/$s.npy: missing (build demo_sequences)"
  for m in $MODELS; do
    [ -f "$DEMO/predictions/$m/$s.npy" ] || fail "$DEMO/predictions/$m/$s.npy: missing"
  done
done
for a in amara kenji; do
  [ -d "$ASSETS/avatars/$a" ] || fail "$ASSETS/avatars/$a: missing (build the avatars target)"
done
[ -f "$ASSETS/landmarks/kazemi100.dat" ] ||
  fail "$ASSETS/landmarks/kazemi100.dat: missing (build the landmark_model target)"
command -v make > /dev/null || fail "make: not found"
command -v cmp > /dev/null || fail "cmp: not found"

# A make started by ctest under make must not join the outer jobserver.
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES

rm -rf "$TMP"
mkdir -p "$TMP" || fail "$TMP: cannot create"
cd "$TMP" || fail "$TMP: cannot enter"

# 2 sequences x 3 models, pointing at the demo's files by absolute path.
write_reduced_manifest "$DEMO" manifest.json

# A short window (2 shards of 20 frames per sequence, so shards and merges
# are exercised), the image detector, few bootstrap resamples.
MAKE_ARGS=(-f "$MAKEFILE_EVAL" "CLI=$CLI" "MANIFEST=$TMP/manifest.json" FRAMES=600:640
  DETECTOR=image SHARD=20 THREADS=1 "EXTRA=--bootstrap 100")
N_SHARDS=$((2 * 2 * 3))  # sequences x shards x models

PGID=
cleanup() {
  if [ -n "$PGID" ]; then kill -KILL -- "-$PGID" 2> /dev/null; fi
}
trap cleanup EXIT

have_python=0
command -v python3 > /dev/null && have_python=1

# Every results.json under $1 is complete: it parses as JSON (when python3
# exists) and the CLI reads it with its per-frame arrays.
check_results_complete() {
  local n=0 f
  while IFS= read -r f; do
    n=$((n + 1))
    if [ $have_python = 1 ]; then
      python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$f" 2> /dev/null ||
        fail "$f: not valid JSON (an incomplete results.json)"
    fi
    "$CLI" table --by pooled "$f" > /dev/null 2> "$TMP/table_err.txt" ||
      fail "$f: unreadable: $(cat "$TMP/table_err.txt")"
  done < <(find "$1" -name results.json -not -path '*/.*')
  echo $n
}

# Modification times of every output file under $1 (results, arrays, tables,
# stamps, the GT cache, the plan).
snapshot() {
  find "$1" -type f -printf '%P %T@\n' | LC_ALL=C sort
}

# ---------------------------------------------------------------- (a)
t0=$SECONDS
say "(a) uninterrupted run into A (make -j2)"
make "${MAKE_ARGS[@]}" EVAL=A -j2 > a.log 2>&1 || {
  tail -n 30 a.log >&2
  fail "(a) make into A failed (log: $TMP/a.log)"
}
for f in A/comparison.md A/comparison.csv A/comparison.tex; do
  [ -s "$f" ] || fail "(a) $f: missing or empty"
done
for m in $MODELS; do
  for f in "A/models/$m/table.md" "A/models/$m/results.json"; do
    [ -s "$f" ] || fail "(a) $f: missing or empty"
  done
  grep -q "^| $m |" A/comparison.md || fail "(a) A/comparison.md has no row for $m"
  grep -q "^$m," A/comparison.csv || fail "(a) A/comparison.csv has no row for $m"
  grep -qF "${m//_/\\_}" A/comparison.tex || fail "(a) A/comparison.tex does not name $m"
done
n=$(find A/shards -name results.json | wc -l)
[ "$n" -eq $N_SHARDS ] || fail "(a) $n shard results under A/shards, expected $N_SHARDS"
# Progress in a log: the batch's lines (the first, one a minute, the last),
# no line per shard.
grep -q "^batch: $N_SHARDS/$N_SHARDS shards (100%), .* frames/s), done$" a.log ||
  fail "(a) a.log has no final batch progress line"
! grep -q "] scored " a.log || fail "(a) a.log has a line per shard"
progress_lines=$(grep -c "^batch: " a.log)
# copy is the GT itself: mouth MSE 0 and lip-closure F1 1; a delay is not.
csv_value() {  # model column
  awk -F, -v model="$1" -v col="$2" '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; next }
    $1 == model && c { print $c; found = 1 }
    END { if (!c) exit 2; if (!found) exit 3 }' A/comparison.csv
}
mouth=$(csv_value copy mouth.mse_px2) || fail "(a) no mouth.mse_px2 for copy in A/comparison.csv"
f1=$(csv_value copy lip_closure.f1) || fail "(a) no lip_closure.f1 for copy in A/comparison.csv"
awk -v v="$mouth" 'BEGIN { exit !(v + 0 == 0) }' || fail "(a) copy mouth.mse_px2 = $mouth, expected 0"
awk -v v="$f1" 'BEGIN { exit !(v + 0 == 1) }' || fail "(a) copy lip_closure.f1 = $f1, expected 1"
delay=$(csv_value delay_80ms mouth.mse_px2) || fail "(a) no mouth.mse_px2 for delay_80ms"
awk -v v="$delay" 'BEGIN { exit !(v + 0 > 0) }' ||
  fail "(a) delay_80ms mouth.mse_px2 = $delay, expected > 0"
say "(a) ok in $((SECONDS - t0)) s: comparison.md/.csv/.tex and models/{${MODELS// /,}}/table.md," \
  "results.json; $N_SHARDS shard results, $progress_lines batch progress lines; copy mouth MSE $mouth, F1 $f1; delay_80ms mouth MSE $delay"

# ---------------------------------------------------------------- (b)
t0=$SECONDS
say "(b) run into B, killed (SIGKILL to its process group) after 2 shard results"
command -v setsid > /dev/null || fail "setsid: not found"
setsid make "${MAKE_ARGS[@]}" EVAL=B -j2 > b1.log 2>&1 &
PID=$!
# The group setsid made (make is its leader); wait until it exists and
# never signal our own group.
own_pgid=$(ps -o pgid= -p $$ | tr -d ' ')
for _ in $(seq 50); do
  PGID=$(ps -o pgid= -p "$PID" 2> /dev/null | tr -d ' ')
  [ -n "$PGID" ] && [ "$PGID" != "$own_pgid" ] && break
  PGID=
  sleep 0.1
done
[ -n "$PGID" ] || fail "(b) setsid did not start a new process group"
deadline=$((SECONDS + 900))
while :; do
  n=$(find B/shards -name results.json 2> /dev/null | wc -l)
  [ "$n" -ge 2 ] && break
  kill -0 "$PID" 2> /dev/null || {
    tail -n 30 b1.log >&2
    fail "(b) make into B ended before 2 shard results existed"
  }
  [ $SECONDS -lt $deadline ] || fail "(b) no 2 shard results in B after 900 s"
  sleep 0.2
done
kill -KILL -- "-$PGID" 2> /dev/null
wait "$PID" 2> /dev/null
for _ in $(seq 50); do  # the killed scores go too (same process group)
  ps -e -o pgid= | tr -d ' ' | grep -qx "$PGID" || break
  sleep 0.1
done
ps -e -o pgid= | tr -d ' ' | grep -qx "$PGID" && fail "(b) processes of the killed run survived"
PGID=
scored_before=$(find B/shards -name results.json | wc -l)
[ ! -e B/comparison.md ] || fail "(b) the run finished before it was killed: nothing to test"
n_done=$(check_results_complete B) || exit 1
partial=$(find B -name '.partial-*' | wc -l)
json_check=$([ $have_python = 1 ] && echo "parses as JSON and " || echo "")
say "(b) killed with $n_done results.json present, each ${json_check}readable by the CLI," \
  "$scored_before shards scored before the kill; $partial staging folders left behind"
[ $have_python = 1 ] || say "(b) python3 not found: JSON parse check skipped"
# Shards complete at the kill must not be redone.
snapshot B/shards > b_killed.txt
make "${MAKE_ARGS[@]}" EVAL=B -j2 > b2.log 2>&1 || {
  tail -n 30 b2.log >&2
  fail "(b) re-run into B failed (log: $TMP/b2.log)"
}
while IFS=' ' read -r path mtime; do
  case $path in */.*) continue ;; */results.json) ;; *) continue ;; esac
  now=$(find "B/shards/$path" -printf '%T@')
  [ "$now" = "$mtime" ] || fail "(b) B/shards/$path was complete before the kill but was rewritten"
done < b_killed.txt
n_redone=$(($(find B/shards -name results.json | wc -l) - $(grep -c '/results.json ' b_killed.txt)))
# Same bytes: every results.json, array and table of A's models, shards and
# comparison, and no file in B that A lacks.
compared=$(compare_outputs A B) || exit 1
[ "$compared" -gt $((3 * 16)) ] || fail "(b) only $compared files compared"
say "(b) ok in $((SECONDS - t0)) s: re-run scored $n_redone missing shards (not the $n_done done" \
  "ones); $compared files (results.json, .npy, table.md, comparison.*) identical to A"

# ---------------------------------------------------------------- (c)
t0=$SECONDS
say "(c) a third run into B with nothing changed"
snapshot B > c_before.txt
sleep 1.1  # a rewrite would show as a later mtime even on coarse clocks
make "${MAKE_ARGS[@]}" EVAL=B -j2 > c.log 2>&1 || {
  tail -n 30 c.log >&2
  fail "(c) make into B failed (log: $TMP/c.log)"
}
if grep -F -e "$CLI score" -e "$CLI merge" -e "$CLI table" -e "$CLI plan" c.log > c_cmds.txt; then
  head -n 5 c_cmds.txt >&2
  fail "(c) the third run ran commands ($(wc -l < c_cmds.txt) lines; log: $TMP/c.log)"
fi
grep -q "^| copy |" c.log || fail "(c) the third run did not print the comparison table"
snapshot B > c_after.txt
if ! cmp -s c_before.txt c_after.txt; then
  diff c_before.txt c_after.txt | head -n 10 >&2
  fail "(c) files under B changed in the third run"
fi
make -n "${MAKE_ARGS[@]}" EVAL=B -j2 > c_dry.log 2>&1 || fail "(c) make -n failed (log: $TMP/c_dry.log)"
if grep -q -e " score " -e " merge " c_dry.log; then
  head -n 5 c_dry.log >&2
  fail "(c) make -n lists work to redo (log: $TMP/c_dry.log)"
fi
snapshot B > c_after_dry.txt
cmp -s c_before.txt c_after_dry.txt || fail "(c) make -n changed files under B"
say "(c) ok in $((SECONDS - t0)) s: no score/merge/table/plan command, $(wc -l < c_before.txt)" \
  "files under B untouched; make -n lists no score or merge"
say "PASS"
