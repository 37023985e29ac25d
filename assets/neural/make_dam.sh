#!/usr/bin/env bash
# Makes the neural demo avatar's committed files (assets/neural/README.md):
# the training data, the VAE (decoder ONNX, codes, report), the anchors on
# the template and the landmark model for its renders, then installs them
# into assets/neural/amara_dam/.
#
#   assets/neural/make_dam.sh BUILD WORK
#
# BUILD is a configured and built tree (its avatar-eval and the template the
# build simplified from amara, BUILD/assets/neural/amara_dam/amara_dam.gltf);
# WORK a scratch folder (~2.5 GB). Needs Debian's python3-torch and
# python3-numpy. About 45 minutes on 2 cores: data 1 min, VAE 20 min,
# detector 20 min. Afterwards run `cmake --build BUILD --target
# update_asset_hashes` and commit assets/neural/amara_dam/ with
# assets/generated.sha256.
set -euo pipefail

build=$(realpath "$1")
work=$(mkdir -p "$2" && realpath "$2")
src=$(cd "$(dirname "$0")" && pwd)
dst="$src/amara_dam"
cli="$build/pipeline/avatar-eval"
tpl="$build/assets/neural/amara_dam"

/usr/bin/python3 "$src/make_dam_data.py" "$cli" "$build/assets" "$work/data"
TORCH_THREADS=2 /usr/bin/python3 "$src/train_dam.py" "$work/data" "$work/vae" --epochs 24

# The avatar as the build installs it, staged with the new decoder.
stage="$work/amara_dam"
mkdir -p "$stage"
cp "$tpl/amara_dam.gltf" "$tpl/amara_dam.bin" "$tpl/amara_albedo.png" "$stage/"
cp "$work/vae/decoder.onnx" "$stage/amara_dam.onnx"
cp "$work/data/moving.npy" "$stage/amara_dam.moving.npy"
/usr/bin/python3 - "$work/vae/zero_k_codes.npy" "$stage/amara_dam.json" <<'EOF'
import json, sys
import numpy as np
neutral = np.load(sys.argv[1])[0]
d = {"schema": "avatar-eval/neural-avatar", "version": 1,
     "template": "amara_dam.gltf", "decoder": "amara_dam.onnx", "batch": 1,
     "neutral": [float(x) for x in neutral],
     "inputs": {"coefficients": {"name": "code", "count": 256}},
     "outputs": {"vertices": {"name": "offsets", "kind": "offsets", "unit": "m",
                              "indices": "amara_dam.moving.npy"},
                 "textures": [{"name": "texture", "texture": 0, "layout": "NCHW",
                               "kind": "delta", "rect": [192, 99, 640, 800]}]}}
with open(sys.argv[2], "w") as f:
    json.dump(d, f, indent=1)
    f.write("\n")
EOF
"$cli" anchor --avatar "$stage/amara_dam.gltf" --out "$stage/amara_dam.anchors.json" \
    --overlay "$work/anchors_overlay.png"
cp "$work/vae/detector_codes.npy" "$stage/amara_dam.detector_codes.npy"
(cd "$stage" && "$cli" train-landmarks --avatars amara_dam.json --threads 2 \
    --expressions amara_dam.detector_codes.npy --frames-per-avatar 2000 --trees 40 \
    --out amara_dam.kazemi.dat)

mkdir -p "$dst"
for f in amara_dam.json amara_dam.onnx amara_dam.moving.npy amara_dam.anchors.json \
    amara_dam.detector_codes.npy amara_dam.kazemi.dat amara_dam.kazemi.dat.mouth.dat \
    amara_dam.kazemi.dat.shape.npy amara_dam.kazemi.dat.json; do
  cp "$stage/$f" "$dst/$f"
done
cp "$work/vae/window_codes.npy" "$dst/amara_dam.window_codes.npy"
cp "$work/vae/held_codes.npy" "$dst/amara_dam.held_codes.npy"
cp "$work/vae/report.json" "$dst/amara_dam.report.json"
echo "installed into $dst"
