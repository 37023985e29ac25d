#include "decoder/obj_reader.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <tiny_obj_loader.h>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
PolygonMesh ReadObjMesh(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No triangulation (we fan polygons ourselves, in a documented order) and
  // no material library: `mtllib` files are irrelevant to a grey template, so
  // a stream without a MaterialReader keeps a missing .mtl from mattering.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr,
                                   /*triangulate=*/false);
  if (!ok) throw InputError(path + ": OBJ parse error: " + OneLine(err));
  PolygonMesh m;
  m.positions.assign(attrib.vertices.begin(), attrib.vertices.end());
  const size_t v_count = m.vertex_count();
  size_t face = 0;
  for (const tinyobj::shape_t& s : shapes) {
    size_t k = 0;
    for (size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f, ++face) {
      const size_t n = s.mesh.num_face_vertices[f];
      for (size_t j = 0; j < n; ++j, ++k) {
        const int v = s.mesh.indices[k].vertex_index;
        if (v < 0 || static_cast<size_t>(v) >= v_count)
          throw InputError(path + ": face " + std::to_string(face) + " (shape '" + s.name +
                           "'): vertex index " + std::to_string(v + 1) + " outside [1, " +
                           std::to_string(v_count) + "]");
        m.face_vertices.push_back(static_cast<uint32_t>(v));
      }
      m.face_start.push_back(static_cast<uint32_t>(m.face_vertices.size()));
    }
  }
  return m;
}

}  // namespace ae
