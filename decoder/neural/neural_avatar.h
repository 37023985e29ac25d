// Loading a neural avatar: a descriptor (decoder/neural/neural_model.h) that
// puts an ONNX decoder on a template glTF.
#pragma once

#include <string>

#include "decoder/avatar.h"
#include "decoder/gltf_loader.h"

namespace ae {

// Reads the descriptor and its ONNX file's declarations, loads the template
// with `options` and returns the avatar: the template's mesh, materials,
// textures, camera, lights and anchors (the neutral mesh is the template's),
// coefficient_kind kNeural, coefficient_names from the descriptor (else
// "code_0" ...), no morph targets or texture basis, and lip contact only when
// the descriptor asks for it. Each texture output is resolved to one of the
// template's textures (by name: the glTF image name or uri, or its file
// name; or by index) and its rectangle checked to fit. The network itself is
// imported by the Decoder (decoder/neural/neural_network.h).
// Throws ae::Error as ReadNeuralModel and LoadAvatar do.
Avatar LoadNeuralAvatar(const std::string& descriptor_path, const LoadOptions& options = {});

}  // namespace ae
