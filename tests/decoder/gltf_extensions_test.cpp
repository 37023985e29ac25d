// glTF extensions as real tools write them: KHR_texture_transform,
// EXT_meshopt_compression (data encoded with libmeshoptimizer's encoders and
// filters), skinned meshes, and the extension policy (errors and warnings).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <meshoptimizer.h>

#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/gltf_meshopt.h"
#include "decoder/texture_transform.h"
#include "tests/decoder/gltf_builder.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using test::GltfBuilder;
using test::QuadIndices;
using test::QuadPositions;

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

std::string Dir() {
  static const std::string d = test::FreshTmpDir("gltf_extensions");
  return d;
}

std::string LoadError(const std::string& path) {
  try {
    LoadAvatar(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

TEST(TextureTransform, SpecExample) {
  // KHR_texture_transform README: offset (0, 1), rotation pi/2, scale 0.5
  // "utilizes only the lower left quadrant of the source image".
  TextureTransform t;
  t.offset = {0.0, 1.0};
  t.rotation = 1.57079632679;
  t.scale = {0.5, 0.5};
  const glm::dvec2 corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const glm::dvec2 want[4] = {{0, 1}, {0, 0.5}, {0.5, 0.5}, {0.5, 1}};
  for (int i = 0; i < 4; ++i) {
    const glm::dvec2 got = t.Apply(corners[i]);
    EXPECT_NEAR(got.x, want[i].x, 1e-10) << i;
    EXPECT_NEAR(got.y, want[i].y, 1e-10) << i;
  }
  TextureTransform s;
  s.offset = {0.25, 0.5};
  s.scale = {2.0, 4.0};
  EXPECT_EQ(s.Apply({0.5, 0.25}), glm::dvec2(1.25, 1.5));  // exact: no rotation
  EXPECT_TRUE(TextureTransform().IsIdentity());
  EXPECT_FALSE(s.IsIdentity());
}

TEST(TextureTransform, AppliedToTheBaseColourUvSet) {
  GltfBuilder b;
  const std::vector<float> uv0 = {0, 0, 1, 0, 1, 1, 0, 1};
  const std::vector<float> uv1 = {0.5f, 0.5f, 1, 0.5f, 1, 1, 0.5f, 1};
  tinygltf::Primitive p = GltfBuilder::Primitive(
      b.AddVec3(QuadPositions()), b.AddIndices(QuadIndices()), -1, b.AddVec2(uv0), 0);
  p.attributes["TEXCOORD_1"] = b.AddVec2(uv1);
  b.AddNode(b.AddMesh({p}));
  tinygltf::Material m;
  m.pbrMetallicRoughness.baseColorTexture.index = -1;  // no image: UVs still transformed
  b.model().materials.push_back(m);
  ASSERT_TRUE(b.Write(Dir() + "/tt.gltf", false));
  // The builder has no textures; add the textureInfo by hand in the JSON.
  std::ifstream in(Dir() + "/tt.gltf");
  nlohmann::json j = nlohmann::json::parse(in);
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
      {"index", 0},
      {"texCoord", 0},
      {"extensions",
       {{"KHR_texture_transform", {{"offset", {0.25, 0.5}}, {"scale", {2, 4}}, {"texCoord", 1}}}}}};
  j["textures"] = {{{"sampler", 0}}};
  j["samplers"] = {nlohmann::json::object()};
  j["extensionsUsed"] = {"KHR_texture_transform"};
  std::ofstream(Dir() + "/tt.gltf") << j.dump();
  std::vector<std::string> warnings;
  LoadOptions lo;
  lo.warnings = &warnings;
  const Avatar a = LoadAvatar(Dir() + "/tt.gltf", lo);
  ASSERT_EQ(a.uvs.size(), 4u);
  // texCoord 1 from the extension, then uv * (2, 4) + (0.25, 0.5).
  EXPECT_EQ(a.uvs[0], glm::vec2(1.25f, 2.5f));
  EXPECT_EQ(a.uvs[2], glm::vec2(2.25f, 4.5f));
  EXPECT_TRUE(warnings.empty());
}

// One quad whose POSITION, indices and a filtered NORMAL view are meshopt
// compressed with libmeshoptimizer's encoders; the raw buffer is the fallback.
TEST(Meshopt, DecodesViewsAndFilters) {
  const std::vector<float>& pos = QuadPositions();
  // Octahedral-filtered normals: 4 x int8 per vertex (meshopt_encodeFilterOct
  // takes 4 floats per vector).
  std::vector<float> n4 = {0, 0, 1, 0, 0, 0, 1, 0, 0.6f, 0, 0.8f, 0, 0, -0.6f, 0.8f, 0};
  std::vector<int8_t> oct(16);
  meshopt_encodeFilterOct(oct.data(), 4, 4, 8, n4.data());
  std::vector<unsigned char> enc_pos(meshopt_encodeVertexBufferBound(4, 12));
  enc_pos.resize(meshopt_encodeVertexBuffer(enc_pos.data(), enc_pos.size(), pos.data(), 4, 12));
  std::vector<unsigned char> enc_nrm(meshopt_encodeVertexBufferBound(4, 4));
  enc_nrm.resize(meshopt_encodeVertexBuffer(enc_nrm.data(), enc_nrm.size(), oct.data(), 4, 4));
  std::vector<uint32_t> idx32(QuadIndices().begin(), QuadIndices().end());
  std::vector<unsigned char> enc_idx(meshopt_encodeIndexBufferBound(6, 4));
  enc_idx.resize(meshopt_encodeIndexBuffer(enc_idx.data(), enc_idx.size(), idx32.data(), 6));

  // Library level: every filter the decoder names.
  MeshoptView v{"ATTRIBUTES", "OCTAHEDRAL", 4, 4};
  const std::vector<unsigned char> dec = DecodeMeshoptView(v, enc_nrm.data(), enc_nrm.size(), "t");
  const auto* d = reinterpret_cast<const int8_t*>(dec.data());
  EXPECT_EQ(d[2], 127);  // (0, 0, 1) -> z = 127
  EXPECT_NEAR(d[8] / 127.0, 0.6, 0.02);
  std::vector<float> e3 = {1.5f, -0.25f, 1000.0f, 3.0f};
  std::vector<uint32_t> exp(4);
  meshopt_encodeFilterExp(exp.data(), 1, 16, 24, e3.data());
  std::vector<unsigned char> enc_exp(meshopt_encodeVertexBufferBound(1, 16));
  enc_exp.resize(meshopt_encodeVertexBuffer(enc_exp.data(), enc_exp.size(), exp.data(), 1, 16));
  const std::vector<unsigned char> de =
      DecodeMeshoptView({"ATTRIBUTES", "EXPONENTIAL", 1, 16}, enc_exp.data(), enc_exp.size(), "t");
  const auto* f = reinterpret_cast<const float*>(de.data());
  EXPECT_EQ(f[0], 1.5f);  // exactly representable with a 24-bit mantissa
  EXPECT_EQ(f[1], -0.25f);
  EXPECT_EQ(f[2], 1000.0f);
  std::vector<float> q = {0, 0, 0, 1, 0.7071068f, 0, 0, 0.7071068f};
  std::vector<int16_t> qe(8);
  meshopt_encodeFilterQuat(qe.data(), 2, 8, 12, q.data());
  std::vector<unsigned char> enc_q(meshopt_encodeVertexBufferBound(2, 8));
  enc_q.resize(meshopt_encodeVertexBuffer(enc_q.data(), enc_q.size(), qe.data(), 2, 8));
  const std::vector<unsigned char> dq =
      DecodeMeshoptView({"ATTRIBUTES", "QUATERNION", 2, 8}, enc_q.data(), enc_q.size(), "t");
  const auto* qs = reinterpret_cast<const int16_t*>(dq.data());
  EXPECT_EQ(qs[3], 32767);  // identity quaternion w = 1
  EXPECT_CONTAINS(
      [&] {
        try {
          DecodeMeshoptView({"ATTRIBUTES", "OCTAHEDRAL", 4, 12}, enc_nrm.data(), enc_nrm.size(),
                            "f.gltf: bufferViews[1].extensions.EXT_meshopt_compression");
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      "f.gltf: bufferViews[1].extensions.EXT_meshopt_compression: filter 'OCTAHEDRAL' with "
      "byteStride 12: must be 4 or 8");

  // Through the loader: compressed data in buffer 0, fallback buffer 1 without uri.
  GltfBuilder b;
  b.model().buffers.emplace_back();
  const int vp = b.AddView(enc_pos.data(), enc_pos.size());
  const int vn = b.AddView(enc_nrm.data(), enc_nrm.size());
  const int vi = b.AddView(enc_idx.data(), enc_idx.size());
  b.AddNode(b.AddMesh({GltfBuilder::Primitive(
      b.AddAccessor(vp, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4),
      b.AddAccessor(vi, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 6),
      b.AddAccessor(vn, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_TYPE_VEC3, 4, true))}));
  ASSERT_TRUE(b.Write(Dir() + "/mo.gltf", false));
  std::ifstream in(Dir() + "/mo.gltf");
  nlohmann::json j = nlohmann::json::parse(in);
  const size_t sizes[3] = {48, 16, 24};
  const char* modes[3] = {"ATTRIBUTES", "ATTRIBUTES", "TRIANGLES"};
  const size_t strides[3] = {12, 4, 4};
  const size_t counts[3] = {4, 4, 6};
  j["buffers"][1] = {{"byteLength", 88},
                     {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}};
  for (int k = 0; k < 3; ++k) {
    nlohmann::json& bv = j["bufferViews"][k];
    nlohmann::json ext = {{"buffer", 0},
                          {"byteOffset", bv.value("byteOffset", 0)},
                          {"byteLength", bv["byteLength"]},
                          {"byteStride", strides[k]},
                          {"count", counts[k]},
                          {"mode", modes[k]}};
    if (k == 1) ext["filter"] = "OCTAHEDRAL";
    bv = {{"buffer", 1},
          {"byteOffset", k == 0   ? 0
                         : k == 1 ? 48
                                  : 64},
          {"byteLength", sizes[k]},
          {"extensions", {{"EXT_meshopt_compression", ext}}}};
    if (k < 2) bv["byteStride"] = strides[k];
  }
  j["extensionsUsed"] = {"EXT_meshopt_compression"};
  j["extensionsRequired"] = {"EXT_meshopt_compression"};
  std::ofstream(Dir() + "/mo.gltf") << j.dump();
  const Avatar a = LoadAvatar(Dir() + "/mo.gltf");
  ASSERT_EQ(a.positions.size(), 4u);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(a.positions[i], glm::vec3(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]));
  EXPECT_EQ(a.indices, idx32);
  EXPECT_EQ(a.normals[0], glm::vec3(0, 0, 1));
  EXPECT_NEAR(a.normals[2].x, 0.6f, 0.02f);
}

TEST(Skin, RestPoseIsTheJointsTimesInverseBind) {
  // Positions stored in a "quantized" frame (x 100); the inverse bind matrix
  // scales by 0.01 and the joint node translates by (0, 0, 2). The skinned
  // node's own transform (x 1000) must be ignored (glTF 2.0 section 3.7.3).
  GltfBuilder b;
  std::vector<float> p = QuadPositions();
  for (float& v : p) v *= 100.0f;
  tinygltf::Primitive prim = GltfBuilder::Primitive(b.AddVec3(p), b.AddIndices(QuadIndices()));
  const std::vector<uint8_t> joints = {0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<float> weights = {0.5f, 0.5f, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  prim.attributes["JOINTS_0"] =
      b.Add(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4);
  prim.attributes["WEIGHTS_0"] = b.Add(weights, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
  const int mesh_node = b.AddNode(b.AddMesh({prim}));
  b.model().nodes[mesh_node].scale = {1000, 1000, 1000};
  const int j0 = b.AddNode(-1);
  b.model().nodes[j0].translation = {0, 0, 2};
  const int j1 = b.AddNode(-1, j0);
  b.model().nodes[j0].name = "joint0";  // tinygltf writes an empty node as null
  b.model().nodes[j1].name = "joint1";
  std::vector<float> ibm(32, 0.0f);
  for (int m = 0; m < 2; ++m) {
    for (int k = 0; k < 3; ++k) ibm[m * 16 + k * 5] = 0.01f;
    ibm[m * 16 + 15] = 1.0f;
  }
  tinygltf::Skin skin;
  skin.joints = {j0, j1};
  skin.inverseBindMatrices = b.Add(ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4);
  b.model().accessors.back().count = 2;
  b.model().skins.push_back(skin);
  b.model().nodes[mesh_node].skin = 0;
  ASSERT_TRUE(b.Write(Dir() + "/skin.gltf", false));
  const Avatar a = LoadAvatar(Dir() + "/skin.gltf");
  ASSERT_EQ(a.positions.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(a.positions[i].x, QuadPositions()[i * 3], 1e-6) << i;
    EXPECT_NEAR(a.positions[i].y, QuadPositions()[i * 3 + 1], 1e-6) << i;
    EXPECT_NEAR(a.positions[i].z, 2.0f, 1e-6) << i;
  }
  EXPECT_NEAR(a.normals[0].z, 1.0f, 1e-6);
}

TEST(ExtensionPolicy, ErrorsAndWarningsNameTheExtension) {
  GltfBuilder b;
  b.AddNode(
      b.AddMesh({GltfBuilder::Primitive(b.AddVec3(QuadPositions()), b.AddIndices(QuadIndices()))}));
  b.model().extensionsUsed = {"KHR_texture_basisu"};
  b.model().extensionsRequired = {"KHR_texture_basisu"};
  ASSERT_TRUE(b.Write(Dir() + "/basisu.gltf", false));
  EXPECT_CONTAINS(LoadError(Dir() + "/basisu.gltf"),
                  "basisu.gltf: extensionsRequired[0] 'KHR_texture_basisu': KTX2/Basis Universal "
                  "textures cannot be decoded; convert them to PNG or JPEG");

  b.model().extensionsRequired.clear();
  b.model().extensionsUsed = {"KHR_materials_sheen", "EXT_something_new"};
  ASSERT_TRUE(b.Write(Dir() + "/used.gltf", false));
  std::vector<std::string> warnings;
  LoadOptions lo;
  lo.warnings = &warnings;
  LoadAvatar(Dir() + "/used.gltf", lo);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_CONTAINS(warnings[0], "used.gltf: extensionsUsed[0] 'KHR_materials_sheen': not rendered");
  EXPECT_CONTAINS(warnings[1],
                  "used.gltf: extensionsUsed[1] 'EXT_something_new': unknown extension, ignored");

  b.model().extensionsUsed = {"EXT_mesh_gpu_instancing"};
  ASSERT_TRUE(b.Write(Dir() + "/inst.gltf", false));
  EXPECT_CONTAINS(LoadError(Dir() + "/inst.gltf"),
                  "inst.gltf: extensionsUsed[0] 'EXT_mesh_gpu_instancing': not supported");
}

TEST(Anchors, DroppedWhenTheMeshChangedUnderThem) {
  GltfBuilder b;
  b.AddNode(
      b.AddMesh({GltfBuilder::Primitive(b.AddVec3(QuadPositions()), b.AddIndices(QuadIndices()))}));
  // Triangle 1 is (0, 2, 3): barycentric (0, 1, 0) is vertex 2 = (1, 1, 0).
  auto landmark = [](std::vector<double> position) {
    return nlohmann::json{{"name", "a"},   {"region", "jaw"},          {"node", 0},
                          {"triangle", 1}, {"barycentric", {0, 1, 0}}, {"position", position}};
  };
  b.model().extras = test::ToValue({{"avatar_eval", {{"landmarks", {landmark({1, 1, 0})}}}}});
  ASSERT_TRUE(b.Write(Dir() + "/anchor_ok.gltf", false));
  std::vector<std::string> warnings;
  LoadOptions lo;
  lo.warnings = &warnings;
  EXPECT_EQ(LoadAvatar(Dir() + "/anchor_ok.gltf", lo).landmarks.size(), 1u);
  EXPECT_TRUE(warnings.empty());
  b.model().extras = test::ToValue({{"avatar_eval", {{"landmarks", {landmark({0, 1, 0})}}}}});
  ASSERT_TRUE(b.Write(Dir() + "/anchor_moved.gltf", false));
  EXPECT_EQ(LoadAvatar(Dir() + "/anchor_moved.gltf", lo).landmarks.size(), 0u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0],
                  "anchor_moved.gltf: extras.avatar_eval.landmarks[0].position: the anchor lies "
                  "1000.000000 mm from it");
}

}  // namespace
}  // namespace ae
