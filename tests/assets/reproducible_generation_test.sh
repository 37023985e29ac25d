#!/usr/bin/env bash
# Two fresh generations of everything the build generates (avatars, demo data,
# expression sweep), run at the same time in separate processes with different
# working folders and environments (HOME, locale, time zone, TMPDIR, malloc
# perturbation of fresh and freed memory, environment size), must be
# byte-identical to each other and to the committed hashes in
# assets/generated.sha256 (checked with the build's own verify script).
# The landmark model is copied, not generated: its committed files are hashed.
# Usage: SOURCE_DIR BUILD_DIR OUT_DIR
set -euo pipefail
src=$1 build=$2 out=$3
hashes=$src/assets/generated.sha256
rm -rf "$out"
mkdir -p "$out/a" "$out/b/deep/er" "$out/home-a" "$out/home-b" "$out/tmp-b"

# Everything into DEST/assets, the way the build lays it out.
cat >"$out/generate.sh" <<'GEN'
set -euo pipefail
dest=$1 build=$2 src=$3
"$build/assets/ae_make_avatars" --out "$dest/assets" >"$dest/avatars.log"
"$build/assets/demo/ae_make_demo" --out "$dest/assets/demo" >"$dest/demo.log"
"$build/assets/demo/ae_make_expression_sweep" "$dest/assets/demo/expression_sweep.npy" >"$dest/sweep.log"
# The neural demo avatar's template and the neural demo (assets/CMakeLists.txt).
mkdir -p "$dest/assets/neural/amara_dam"
gltfpack -i "$dest/assets/avatars/amara/amara.gltf" -o "$dest/assets/neural/amara_dam/amara_dam.gltf" \
  -si 0.12 -noq -km >"$dest/gltfpack.log" 2>&1
cp "$dest/assets/avatars/amara/amara_albedo.png" "$dest/assets/neural/amara_dam/"
"$build/assets/demo/ae_make_neural_demo" --codes "$src/assets/neural/amara_dam/amara_dam.window_codes.npy" \
  --avatar ../neural/amara_dam/amara_dam.json --out "$dest/assets/neural_demo" >"$dest/neural.log"
GEN

(cd "$out/a" && env -i PATH=/usr/bin:/bin HOME="$out/home-a" LANG=C LC_ALL=C TZ=UTC \
  bash "$out/generate.sh" "$out/a" "$build" "$src") &
pa=$!
(cd "$out/b/deep/er" && umask 077 && env -i PATH=/usr/bin:/bin HOME="$out/home-b" \
  LANG=de_DE.UTF-8 LC_ALL=de_DE.UTF-8 TZ=Pacific/Auckland TMPDIR="$out/tmp-b" \
  MALLOC_PERTURB_=165 PADDING="$(head -c 3000 /dev/zero | tr '\0' x)" OMP_NUM_THREADS=1 \
  bash "$out/generate.sh" "$out/b" "$build" "$src") &
pb=$!
status=0
wait $pa || { echo "generation A failed"; status=1; }
wait $pb || { echo "generation B failed"; status=1; }
[ $status -eq 0 ] || exit 1

# Byte-identical to each other...
if ! diff -r "$out/a/assets" "$out/b/assets" >"$out/diff.txt"; then
  echo "the two generations differ:"; head -20 "$out/diff.txt"; exit 1
fi
# ...and to the committed hashes, group by group, with the build's check.
for group in avatars demo neural_demo; do
  files=$(awk -v g="$group/" '!/^#/ && index($2, g) == 1 {print $2}' "$hashes" | paste -sd'|')
  for side in a b; do
    cmake -DROOT="$out/$side/assets" -DHASHES="$hashes" -DGROUP="$group" -DFILES="$files" \
      -P "$src/assets/verify_generated.cmake"
  done
done
# The neural group: the generated template, plus the committed files the
# build installs beside it (copied here as the build copies them).
files=$(awk '!/^#/ && index($2, "neural/") == 1 {print $2}' "$hashes" | paste -sd'|')
for side in a b; do
  for f in ${files//|/ }; do
    [ -e "$src/assets/$f" ] && cp "$src/assets/$f" "$out/$side/assets/$f"
  done
  cmake -DROOT="$out/$side/assets" -DHASHES="$hashes" -DGROUP=neural -DFILES="$files" \
    -P "$src/assets/verify_generated.cmake"
done
(cd "$src/assets" && awk '!/^#/ && index($2, "landmarks/") == 1' "$hashes" | sha256sum -c --quiet -)
n=$(grep -vc '^#' "$hashes")
echo "two generations byte-identical, $n files match $hashes"
