// An avatar from a template mesh (OBJ or PLY) for vertex-based models
// (FaceFormer, CodeTalker, ... on VOCASET/FLAME or BIWI topology): its
// coefficients are the vertex positions themselves, 3 per vertex
// (Avatar::coefficient_kind == kPositions; decoder/decoder.h).
//
// Optional descriptor NAME.avatar.json beside the template (or
// TemplateOptions::descriptor), every field optional:
//   {"schema": "avatar-eval/template", "version": 1,
//    "unit": "m" | "cm" | "mm",            // template units, default "m"
//    "up": [0, 1, 0], "front": [0, 0, 1],  // template frame, defaults shown
//    "camera": {"position": [x, y, z], "target": [x, y, z], "yfov_deg": 21.3,
//               "znear": 0.05, "zfar": 10},
//    "albedo": [0.5, 0.5, 0.5]}            // linear RGB in [0, 1]
// `camera` is in the template's units and frame; instead of position/target
// it may give "matrix" (16 numbers, column-major camera-to-world, glTF
// node.matrix convention) and instead of yfov_deg "yfov" (radians, as a glTF
// camera), so a glTF avatar's camera can be reproduced exactly.
//
// World frame (decoder/avatar.h): template positions times the unit scale,
// rotated so that `front` is +Z and `up` is +Y (identity by default, so
// positions are the file's values when unit is "m").
#pragma once

#include <string>

#include "decoder/avatar.h"
#include "decoder/polygon_mesh.h"

namespace ae {

struct TemplateOptions {
  // Descriptor JSON; empty = NAME.avatar.json beside the template when it
  // exists, else the defaults above.
  std::string descriptor;
};

// True for a path ending in .obj or .ply (case-insensitive).
bool IsTemplateMeshPath(const std::string& path);

// Reads the template (decoder/obj_reader.h, decoder/ply_reader.h) and builds
// the avatar:
// - positions in file order (vertex i of a sequence is the file's vertex i);
// - triangles: each face fanned from its first corner, (0, k, k + 1) for
//   k = 1 .. n - 2, faces in file order;
// - normals: AreaWeightedNormals (decoder/vertex_normals.h);
// - one material "default": linear albedo 0.5 grey (or the descriptor's),
//   roughness 0.6, metallic 0; no textures, UVs (0, 0);
// - the built-ins' two directional lights (key and fill) in the world frame;
// - a camera: the descriptor's, else framed from the world bounding box B
//   (height h, depth d; top, front = max y, max z): looking along -Z at
//   (centre x of B, top - 0.42 h, front - 0.29 d) from 0.297 h / tan(yfov/2)
//   in front of it, yfov 0.3712 rad, znear/zfar 0.09 / 18 times that
//   distance (the built-ins' framing of their bounding boxes), 960x640;
// - coefficient_names "v<i>.x", "v<i>.y", "v<i>.z" (3 V coefficients) and
//   NeutralCoefficients() = the file's positions.
// Throws ae::Error: kIo for a missing file, kInput for a malformed template
// or descriptor, a template without vertices or faces, or a degenerate
// bounding box (one line naming the file, the field and the value).
Avatar LoadTemplateAvatar(const std::string& path, const TemplateOptions& options = {});

// LoadTemplateAvatar on a mesh already read; `source` names it in messages
// and is where NAME.avatar.json is looked for.
Avatar TemplateAvatarFromMesh(const PolygonMesh& mesh, const std::string& source,
                              const TemplateOptions& options = {});

}  // namespace ae
