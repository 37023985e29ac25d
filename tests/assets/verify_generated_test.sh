#!/usr/bin/env bash
# assets/verify_generated.cmake, the build's check of generated files against
# committed hashes: passes on matching files; a changed, missing, unlisted or
# no longer generated file fails with one line naming it (and both hashes for
# a change); UPDATE rewrites only its group. Usage: SOURCE_DIR OUT_DIR
set -euo pipefail
src=$1 out=$2
script=$src/assets/verify_generated.cmake
rm -rf "$out" && mkdir -p "$out/root/demo/gt" "$out/root/avatars"
cd "$out"
printf 'abc' >root/demo/gt/a.npy
printf 'def' >root/demo/b.wav
printf 'xyz' >root/avatars/x.gltf
sha() { sha256sum "$1" | cut -d' ' -f1; }
{
  echo "# test hashes"
  echo "$(sha root/avatars/x.gltf)  avatars/x.gltf"
  echo "$(sha root/demo/b.wav)  demo/b.wav"
  echo "$(sha root/demo/gt/a.npy)  demo/gt/a.npy"
} >hashes.txt
check() {  # GROUP FILES -> output in log, status returned
  cmake -DROOT="$out/root" -DHASHES="$out/hashes.txt" -DGROUP="$1" -DFILES="$2" \
    -DSTAMP="$out/stamp" -P "$script" >log 2>&1
}
fail() { echo "FAIL: $*"; cat log; exit 1; }

check demo "demo/gt/a.npy|demo/b.wav" || fail "matching files must pass"
[ -f stamp ] || fail "no stamp after a pass"
rm stamp

good=$(sha root/demo/gt/a.npy)
printf 'abd' >root/demo/gt/a.npy
bad=$(sha root/demo/gt/a.npy)
check demo "demo/gt/a.npy|demo/b.wav" && fail "a changed file must fail"
[ ! -f stamp ] || fail "stamp written although the check failed"
want="avatar-eval: $out/root/demo/gt/a.npy: sha256 $bad, expected $good ($out/hashes.txt)"
grep -qxF "$want" log || fail "want the line: $want"
[ "$(grep -c '^avatar-eval: .*/a.npy' log)" = 1 ] || fail "one line for the file"
grep -q 'b.wav' log && fail "the matching file is not reported"

check demo "demo/gt/a.npy|demo/b.wav|demo/new.npy" && fail "a missing file must fail"
grep -qF "$out/root/demo/new.npy: not generated" log || fail "missing file not named"

printf 'n' >root/demo/new.npy
check demo "demo/gt/a.npy|demo/b.wav|demo/new.npy" && fail "an unlisted file must fail"
grep -qF "demo/new.npy: sha256 $(sha root/demo/new.npy), not listed" log || fail "unlisted"

printf 'abc' >root/demo/gt/a.npy
check demo "demo/gt/a.npy" && fail "a listed file no longer generated must fail"
grep -qF "demo/b.wav: listed in $out/hashes.txt but no longer generated" log || fail "stale"

# UPDATE rewrites the demo group only, sorted, keeping the comment.
printf 'abd' >root/demo/gt/a.npy
cmake -DROOT="$out/root" -DHASHES="$out/hashes.txt" -DGROUP=demo \
  -DFILES="demo/gt/a.npy|demo/new.npy" -DUPDATE=ON -P "$script" >log 2>&1 || fail "update"
expected=$(printf '%s\n' "# test hashes" "$(sha root/avatars/x.gltf)  avatars/x.gltf" \
  "$(sha root/demo/gt/a.npy)  demo/gt/a.npy" "$(sha root/demo/new.npy)  demo/new.npy")
[ "$(cat hashes.txt)" = "$expected" ] || { echo "got:"; cat hashes.txt; fail "update content"; }
check demo "demo/gt/a.npy|demo/new.npy" || fail "passes after the update"
check avatars "avatars/x.gltf" || fail "other group kept"
echo "verify_generated: all cases behave"
