// Wavefront OBJ meshes through tinyobjloader (Debian libtinyobjloader-dev),
// which keeps the file's `v` order: faces index attrib.vertices directly, so
// vertex i of the mesh is the i-th `v` line (texture coordinates and normals,
// `vt`/`vn`, are read by tinyobjloader and ignored here).
#pragma once

#include <string>

#include "decoder/polygon_mesh.h"

namespace ae {

// Reads `path`: `v` positions (double) and `f` faces of any size (kept as
// polygons; relative indices resolved). Lines, points and materials are
// ignored. Throws ae::Error: kIo when the file cannot be opened, kInput for a
// parse error or a face index outside the vertices (one line naming the
// file, the face and the index).
PolygonMesh ReadObjMesh(const std::string& path);

}  // namespace ae
