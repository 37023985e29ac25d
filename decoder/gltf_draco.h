// KHR_draco_mesh_compression: decoding one compressed glTF primitive with
// libdraco (spec: KhronosGroup/glTF extensions/2.0/Khronos/
// KHR_draco_mesh_compression/README.md; Draco bitstream 2.2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ae {

// One decoded attribute, per point (= glTF vertex) in the decoder's point
// order: `components` raw values per point, as stored (integers as integers,
// quantized floats already dequantized by Draco). glTF's `normalized` mapping
// is the accessor's business (the spec makes the accessor authoritative).
struct DracoAttribute {
  int components = 0;
  bool is_integer = false;
  std::vector<double> values;  // point_count * components
};

struct DracoPrimitive {
  size_t point_count = 0;
  std::vector<uint32_t> indices;  // 3 per face, into points
  // By the Draco unique id the glTF extension's `attributes` map names.
  std::map<int, DracoAttribute> attributes;
};

// Decodes a Draco mesh from `size` bytes at `data` and extracts the attributes
// with the given unique ids. Throws ae::Error(kInput) whose message is `where`
// + ": " + the problem, e.g. "a.gltf: meshes[0].primitives[0].extensions.
// KHR_draco_mesh_compression: attributes.NORMAL: Draco attribute id 7 not in
// the compressed mesh (it has 3 attributes)" (`names` gives the glTF name of
// each id, for messages).
DracoPrimitive DecodeDracoPrimitive(const unsigned char* data, size_t size,
                                    const std::map<int, std::string>& names,
                                    const std::string& where);

}  // namespace ae
