// A neural avatar's descriptor: which template glTF it decodes onto, which
// ONNX decoder, and what the decoder's tensors mean (the paper's setting,
// sections 3-4: a latent code per frame decoded to a mesh and a texture by
// a network, as in Lombardi et al.'s Deep Appearance Models).
//
// The descriptor (decoder/README.md, "Neural avatars"), paths relative to it:
//   {"schema": "avatar-eval/neural-avatar", "version": 1,
//    "template": "head.glb",        // topology, UVs, materials, camera, lights,
//                                   // anchors, vertex sets (sidecars beside it)
//    "decoder": "head.onnx",
//    "batch": 8,                    // frames per forward, >= 1 (default 8)
//    "lipContact": false,           // run the template's lip contact step
//                                   // after decoding (default false)
//    "neutral": [0, ...],           // the neutral code, default all zero
//    "inputs": {
//      "coefficients": {"name": "code", "count": 256, "names": [...]},
//      "viewDirection": {"name": "view"}},          // optional, (N, 3)
//    "outputs": {
//      "vertices": {"name": "verts", "kind": "positions" | "offsets",
//                   "unit": "m" | "cm" | "mm", "matrix": [16 numbers],
//                   "indices": "moving.npy"},      // optional
//      "normals": {"name": "nrm"},                  // optional
//      "textures": [{"name": "tex", "texture": "albedo.png" | 0,
//                    "layout": "NCHW" | "NHWC", "range": [0, 1],
//                    "colorSpace": "linear" | "srgb",
//                    "kind": "values" | "delta",
//                    "rect": [x0, y0, width, height]}]}}
//
// Tensors (N = frames in the batch, D = coefficient count, V = the
// template's vertex count in its merged order, decoder/avatar.h):
// - coefficients: (N, D) float32;
// - viewDirection: (N, 3) float32, the unit vector from the centre of the
//   template's bounding box to the camera, in the decoder's frame;
// - vertices: (N, V, 3) or (N, 3 V) float32 in `unit` in the decoder's
//   frame; with `indices` (an int64 .npy of K distinct template vertex
//   indices) (N, K, 3) or (N, 3 K) for those vertices only, the others
//   keeping the template's positions (a decoder of the face's moving part);
//   world = matrix * (unit * p) with `matrix` column-major (the glTF
//   node.matrix convention), identity by default; "offsets" are added to the
//   template's neutral positions after the same mapping (linear part only);
// - normals: like vertices (normalised after the inverse-transpose of the
//   matrix); without them normals are area-weighted from the positions;
// - each texture: (N, 3, H, W) or (N, H, W, 3), H x W = the rect's size
//   (default the whole template texture), values mapped from `range` to
//   [0, 1], clamped, then decoded from sRGB when colorSpace is "srgb". It
//   replaces the RGB of that rectangle of the template texture. With kind
//   "delta" the values are linear-RGB differences added to the template's
//   texels, then clamped to [0, 1] (range and colorSpace do not apply).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/neural/onnx_info.h"

namespace ae {

struct NeuralTextureOutput {
  std::string name;          // ONNX output
  std::string texture_name;  // as given ("" when given by index)
  int texture = -1;          // index into Avatar::textures (resolved at load)
  bool nchw = true;
  float range_lo = 0.0f, range_hi = 1.0f;
  bool srgb = false;
  bool delta = false;  // kind "delta": added to the template texel
  bool has_rect = false;
  int x0 = 0, y0 = 0, width = 0, height = 0;  // resolved at load
};

struct NeuralModel {
  std::string descriptor_path;
  std::string template_path;
  std::string decoder_path;
  int batch = 8;
  bool lip_contact = false;
  std::vector<float> neutral;  // empty = zeros

  std::string coefficients_input;
  int coefficient_count = 0;
  std::vector<std::string> coefficient_names;  // empty = code_<i>
  std::string view_input;                      // "" = none

  std::string vertices_output;
  bool offsets = false;
  double unit = 1.0;  // metres per decoder unit
  glm::dmat4 matrix{1.0};
  bool matrix_is_identity = true;
  std::string indices_path;             // "" = every vertex
  std::vector<int64_t> vertex_indices;  // read from indices_path
  std::string normals_output;           // "" = area-weighted normals
  std::vector<NeuralTextureOutput> textures;

  OnnxModelInfo onnx;  // what the decoder file declares
};

// Reads and checks a descriptor (fields, types, ranges) and the ONNX file's
// declarations against it: every named input and output exists, the
// coefficient input is (N, D) with D = count where the file fixes it, no
// other input is left unfed. Shapes the file leaves symbolic are checked when
// the network first runs (decoder/neural/neural_network.h). Throws
// ae::Error: kIo for a missing file, kInput naming the file, the field and
// the value (e.g. "head.neural.json: outputs.vertices.name = \"v\": the
// decoder head.onnx has no output \"v\" (outputs: verts, tex)").
NeuralModel ReadNeuralModel(const std::string& descriptor_path);

// True for a path ending in .json (any case): --avatar names a descriptor.
bool IsNeuralAvatarPath(const std::string& path);

}  // namespace ae
