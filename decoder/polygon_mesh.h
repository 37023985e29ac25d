// A polygon mesh as a template file (OBJ, PLY) stores it: vertices in file
// order (vertex i of the file is vertices[3i..3i+2]) and faces as vertex
// index lists, before any triangulation. Readers: decoder/obj_reader.h,
// decoder/ply_reader.h.
#pragma once

#include <cstdint>
#include <vector>

namespace ae {

struct PolygonMesh {
  std::vector<double> positions;  // 3 per vertex, file units and frame, file order
  // Face f uses face_vertices[face_start[f] .. face_start[f + 1]), in the
  // file's winding; face_start has faces + 1 entries (starts at 0).
  std::vector<uint32_t> face_start{0};
  std::vector<uint32_t> face_vertices;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t face_count() const { return face_start.size() - 1; }
};

}  // namespace ae
