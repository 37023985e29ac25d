// Loading an avatar from a glTF 2.0 file (.gltf + .bin + images, or .glb).
#pragma once

#include <string>
#include <vector>

#include "decoder/avatar.h"

namespace ae {

struct LoadOptions {
  // Read the texture basis referenced from the glTF extras (EXR layers).
  bool load_texture_basis = true;
  // Read images; when false, materials keep their factors and textures are empty.
  bool load_images = true;
  // Where warnings go (one line each, "<gltf path>: <field>: <problem>"):
  // extensions that are only used and change what is drawn, dropped landmark
  // anchors. Null: each is printed to stderr as "warning: <line>".
  std::vector<std::string>* warnings = nullptr;
};

// Loads any glTF 2.0 file with morph targets (see decoder/README.md for what is
// supported). Throws ae::Error (kIo for a missing/unreadable file, kInput for a
// malformed or unsupported one) whose message names the file and the field,
// e.g. "head.gltf: meshes[0].primitives[1].attributes.POSITION (accessors[4]): type VEC2,
// expected VEC3". Loading is single-threaded and deterministic.
Avatar LoadAvatar(const std::string& path, const LoadOptions& options = {});

}  // namespace ae
