// Test helper: encodes a triangle mesh with libdraco's encoder, for writing
// KHR_draco_mesh_compression files (no Debian tool writes them with morph
// targets). Lives in its own shared library, see tests/render/CMakeLists.txt.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ae::test {

struct DracoAttributeInput {
  int components = 3;         // 2 or 3
  std::vector<float> values;  // points * components
  int quantization_bits = 14;
};

// Sequential encoding (MESH_SEQUENTIAL_ENCODING): the decoder returns points
// and triangles in the given order, so uncompressed morph-target accessors
// still match (what Blender's exporter does for meshes with morph targets).
// `attributes` keys are glTF names (POSITION, NORMAL, TEXCOORD_0); `ids`
// receives each one's Draco unique id. Returns the bitstream; throws
// std::runtime_error when Draco fails.
std::string EncodeDracoMesh(const std::map<std::string, DracoAttributeInput>& attributes,
                            size_t points, const std::vector<uint32_t>& indices,
                            std::map<std::string, int>* ids);

}  // namespace ae::test
