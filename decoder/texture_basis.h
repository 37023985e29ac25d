// The texture basis file: per-coefficient texture deltas as EXR layers.
// Format: decoder/README.md ("Texture basis").
#pragma once

#include <string>
#include <vector>

#include "decoder/avatar.h"

namespace ae {

// Reads the basis EXR at `path` for `avatar` (coefficient names already
// loaded) and returns its layers, each with `texture = texture_index` and
// `coefficient` = the index of the part's name in avatar.coefficient_names.
// When avatar.textures[texture_index] is loaded (width > 0), the file's display
// window must have its size; otherwise only the file's own display window
// bounds the layers. Throws ae::Error: kIo when the file cannot be opened,
// kInput naming the file and the part for an unknown coefficient, a missing
// R/G/B channel, a data window outside the texture, or a non-finite delta.
std::vector<TextureBasisLayer> ReadTextureBasis(const std::string& path, const Avatar& avatar,
                                                int texture_index);

// Writes `layers` as a multi-part scanline EXR, atomically (temporary file in
// the same folder, then rename): one part per layer, in order, named
// coefficient_names[layer.coefficient], channels R, G, B as HALF (so deltas
// are stored at half precision), data window = the layer's rectangle, display
// window = (0, 0) .. (texture_width - 1, texture_height - 1). `layer.texture`
// is not stored (the glTF's extras.avatar_eval.textureBasis.texture says which
// texture the file changes). Throws ae::Error(kUsage) for an empty layer list,
// a coefficient index outside coefficient_names or used by two layers (EXR
// part names are unique), a rectangle outside the texture or a delta of the
// wrong size; kIo when the file cannot be written.
//
// Example (asset generator):
//   TextureBasisLayer l;
//   l.coefficient = 3; l.x0 = 100; l.y0 = 200; l.width = 64; l.height = 32;
//   l.delta.assign(64 * 32 * 3, 0.1f);
//   WriteTextureBasis("basis.exr", 1024, 1024, arkit_names, {l});
void WriteTextureBasis(const std::string& path, int texture_width, int texture_height,
                       const std::vector<std::string>& coefficient_names,
                       const std::vector<TextureBasisLayer>& layers);

}  // namespace ae
