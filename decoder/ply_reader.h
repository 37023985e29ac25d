// Stanford PLY meshes (http://paulbourke.net/dataformats/ply/): format ascii
// 1.0, binary_little_endian 1.0 and binary_big_endian 1.0. Hand-written:
// Debian has no PLY library that keeps vertex order (assimp's importer may
// split and reorder vertices), and the subset below is small.
#pragma once

#include <string>

#include "decoder/polygon_mesh.h"

namespace ae {

// Reads `path`: element `vertex` with properties x, y, z of any scalar type
// (char/uchar/short/ushort/int/uint/float/double or int8...float64), other
// vertex properties skipped; element `face` with a list property
// `vertex_indices` (or `vertex_index`) of any integer count and index types.
// Other elements are skipped (lists included). Vertex order is the file's.
// Throws ae::Error: kIo when the file cannot be opened, kInput for a bad
// header, a truncated body (naming the element, row and property), a
// non-finite coordinate or an index outside the vertices.
PolygonMesh ReadPlyMesh(const std::string& path);

}  // namespace ae
