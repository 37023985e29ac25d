// EXT_meshopt_compression: decoding one compressed glTF bufferView with
// libmeshoptimizer (spec: KhronosGroup/glTF extensions/2.0/Vendor/
// EXT_meshopt_compression/README.md, "Decoding" and "Filters").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ae {

// The bufferView's `extensions.EXT_meshopt_compression` object, already read
// from JSON. The compressed bytes live in `buffer` at `byte_offset`,
// `byte_length` long; decoding yields count * byte_stride bytes, which replace
// the bufferView's contents.
struct MeshoptView {
  std::string mode;             // "ATTRIBUTES", "TRIANGLES" or "INDICES"
  std::string filter = "NONE";  // "NONE", "OCTAHEDRAL", "QUATERNION" or "EXPONENTIAL"
  size_t count = 0;             // elements (vertices or indices)
  size_t byte_stride = 0;       // bytes per element after decoding
};

// Checks the spec's constraints on `view` (ATTRIBUTES: stride a multiple of 4
// up to 256; TRIANGLES: count a multiple of 3, stride 2 or 4; INDICES: stride 2
// or 4; filters only with ATTRIBUTES, OCTAHEDRAL stride 4 or 8, QUATERNION 8,
// EXPONENTIAL a multiple of 4), decodes `size` bytes at `data` and applies the
// filter. Returns count * byte_stride bytes. Throws ae::Error(kInput) whose
// message is `where` + ": " + the field, value and broken rule, e.g.
// "a.gltf: bufferViews[3].extensions.EXT_meshopt_compression: filter 'OCTAHEDRAL' with
// byteStride 12: must be 4 or 8".
std::vector<unsigned char> DecodeMeshoptView(const MeshoptView& view, const unsigned char* data,
                                             size_t size, const std::string& where);

}  // namespace ae
