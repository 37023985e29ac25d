// The avatar: everything the decoder loads from one glTF 2.0 identity.
//
// Coordinate frame: glTF world space (right-handed, +Y up, metres), with every
// node transform already applied, so the renderer never sees the scene graph.
// All meshes and primitives of the file are merged into one triangle list;
// `triangle_object` keeps which glTF node/mesh a triangle came from.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/lip_contact.h"

namespace ae {

// A float image in linear RGB, row-major, top row first (glTF UV (0,0) is the
// top-left texel). `channels` is 3 or 4 (alpha kept when the source has it).
struct Texture {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<float> data;  // width * height * channels, linear (sRGB decoded)
  std::string name;         // glTF image name or uri, for error messages
};

struct Material {
  glm::vec4 base_color_factor{1.0f};  // linear RGBA multiplier (glTF)
  int base_color_texture = -1;        // index into Avatar::textures, or -1
  float roughness = 0.5f;             // glTF metallicRoughness, [0,1]
  float metallic = 0.0f;
  std::string name;
};

// One morph target, sparse: only the vertices it moves. Deltas are in world
// space (node transform's linear part applied; normals by inverse-transpose).
struct MorphTarget {
  std::vector<uint32_t> vertices;     // indices into Avatar::positions, ascending
  std::vector<glm::vec3> d_position;  // metres, same length as `vertices`
  std::vector<glm::vec3> d_normal;    // empty when the target has no NORMAL
};

// Perspective camera from a glTF camera node. The camera looks down its local
// -Z with +Y up (glTF convention); `camera_to_world` is the node's world matrix.
struct Camera {
  glm::mat4 camera_to_world{1.0f};
  float yfov = 0.6f;  // vertical field of view, radians
  float znear = 0.01f;
  float zfar = 100.0f;  // 0 = infinite
  int width = 960;      // image size the avatar's camera is framed for
  int height = 640;
};

// KHR_lights_punctual light in world space.
struct Light {
  enum class Type { kDirectional, kPoint, kSpot };
  Type type = Type::kDirectional;
  glm::vec3 color{1.0f};
  float intensity = 1.0f;         // lux (directional) or candela (point/spot)
  glm::vec3 position{0.0f};       // world, point/spot
  glm::vec3 direction{0, 0, -1};  // world, direction the light travels
  float range = 0.0f;             // 0 = infinite
  float inner_cone = 0.0f;        // radians, spot
  float outer_cone = 0.785398f;   // radians, spot
};

// A landmark anchored on the mesh: it moves with the surface.
struct LandmarkAnchor {
  uint32_t triangle = 0;           // index into the merged triangle list
  glm::vec3 barycentric{1, 0, 0};  // weights of the triangle's 3 vertices
  std::string region;              // "jaw", "eyebrows", "eyes", "nose", "mouth"
  std::string name;                // e.g. "mouth_inner_upper_3"
};

// One layer of the texture basis: a linear-RGB delta added, times the
// coefficient's weight, to a texture over a rectangle of it (see
// decoder/README.md for the file format).
struct TextureBasisLayer {
  int coefficient = -1;                       // index into Avatar::coefficient_names
  int texture = -1;                           // index into Avatar::textures
  int x0 = 0, y0 = 0, width = 0, height = 0;  // texel rectangle in the texture
  std::vector<float> delta;                   // width * height * 3, linear RGB
};

// What an avatar's coefficients are: morph-target weights (glTF avatars),
// vertex positions (template meshes, decoder/template_mesh.h) or a neural
// decoder's latent code (decoder/neural/neural_avatar.h).
enum class CoefficientKind { kWeights, kPositions, kNeural };

struct NeuralModel;  // decoder/neural/neural_model.h

struct Avatar {
  std::string source;  // file path it was loaded from

  // Merged, world-space mesh at all-zero coefficients.
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;           // unit length
  std::vector<glm::vec2> uvs;               // TEXCOORD_0, (0,0) for primitives without
  std::vector<uint32_t> indices;            // 3 per triangle
  std::vector<uint32_t> triangle_material;  // per triangle, into `materials`
  std::vector<uint32_t> triangle_object;    // per triangle, glTF node index

  std::vector<Material> materials;
  std::vector<Texture> textures;

  // Coefficients, in order: one per morph target name (union over meshes of
  // mesh.extras.targetNames; a name shared by several meshes drives them all).
  std::vector<std::string> coefficient_names;
  // targets[c] holds every vertex coefficient c moves (all meshes merged).
  std::vector<MorphTarget> targets;

  std::vector<TextureBasisLayer> texture_basis;

  std::optional<Camera> camera;
  std::vector<Light> lights;
  std::vector<LandmarkAnchor> landmarks;
  // Lip pairs and their contact step (extras.avatar_eval.lipContact); absent
  // for avatars that declare none, which decode exactly as morph targets sum.
  std::optional<LipContact> lip_contact;

  // kPositions: coefficient 3 i + k is coordinate k (x, y, z) of vertex i in
  // the template file's units and frame; the decoder maps it to the world
  // frame as positions = template_to_world * p (unit scale times the
  // rotation taking the template's front to +Z and up to +Y), skipped when
  // template_to_world_is_identity. `targets` and `texture_basis` are empty.
  CoefficientKind coefficient_kind = CoefficientKind::kWeights;
  glm::mat3 template_to_world{1.0f};
  bool template_to_world_is_identity = true;
  // kPositions: the template's own positions (3 V, file units and frame).
  std::vector<float> template_coefficients;

  // kNeural: the descriptor and the ONNX file's declarations; the Decoder
  // runs the network. Shared, read-only: copies of the Avatar share it.
  std::shared_ptr<const NeuralModel> neural;

  // The coefficients of the neutral face: all zero for weights, the
  // template's positions for kPositions, the descriptor's neutral code (or
  // zeros) for kNeural (coefficient_count() values).
  std::vector<float> NeutralCoefficients() const;

  int coefficient_count() const { return static_cast<int>(coefficient_names.size()); }
  int triangle_count() const { return static_cast<int>(indices.size() / 3); }
  int vertex_count() const { return static_cast<int>(positions.size()); }
  // Index of a coefficient by name, or -1.
  int coefficient_index(const std::string& name) const;
};

}  // namespace ae
