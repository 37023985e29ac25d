"""Turns a gltfpack output into a third-party-like avatar: no avatar_eval
extras anywhere, materials renamed (no "lips"/"skin"), morph target names
with _L/_R suffixes (eyeBlinkLeft -> eyeBlink_L). Usage: IN.gltf OUT.gltf
(OUT beside IN: the buffer uri is kept)."""
import json
import sys


def strip(node):
    if isinstance(node, dict):
        extras = node.get("extras")
        if isinstance(extras, dict):
            extras.pop("avatar_eval", None)
            if not extras:
                del node["extras"]
        for value in node.values():
            strip(value)
    elif isinstance(node, list):
        for value in node:
            strip(value)


def suffixed(name):
    for side, suffix in (("Left", "_L"), ("Right", "_R")):
        if name.endswith(side):
            return name[: -len(side)] + suffix
    return name


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        gltf = json.load(f)
    strip(gltf)
    for i, material in enumerate(gltf.get("materials", [])):
        material["name"] = "material_%d" % i
    for mesh in gltf.get("meshes", []):
        names = mesh.get("extras", {}).get("targetNames")
        if names:
            mesh["extras"]["targetNames"] = [suffixed(n) for n in names]
    text = json.dumps(gltf)
    assert "avatar_eval" not in text
    with open(dst, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
