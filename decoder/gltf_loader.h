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
  // For a template mesh (.obj, .ply): its descriptor JSON (--avatar-descriptor);
  // empty = NAME.avatar.json beside it (decoder/template_mesh.h).
  std::string avatar_descriptor;
};

// Loads any glTF 2.0 file with morph targets (see decoder/README.md for what is
// supported). Throws ae::Error (kIo for a missing/unreadable file, kInput for a
// malformed or unsupported one) whose message names the file and the field,
// e.g. "head.gltf: meshes[0].primitives[1].attributes.POSITION (accessors[4]): type VEC2,
// expected VEC3". Loading is single-threaded and deterministic.
// A path ending in .obj or .ply (any case) is a template mesh and loads with
// LoadTemplateAvatar (decoder/template_mesh.h), one ending in .json is a
// neural avatar's descriptor and loads with LoadNeuralAvatar
// (decoder/neural/neural_avatar.h); any other extension than .gltf, .glb,
// .obj, .ply and .json is a kInput error naming it.
Avatar LoadAvatar(const std::string& path, const LoadOptions& options = {});

}  // namespace ae
