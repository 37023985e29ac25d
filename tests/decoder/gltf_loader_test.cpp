#include "decoder/gltf_loader.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "tests/decoder/gltf_builder.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using test::GltfBuilder;
using test::QuadIndices;
using test::QuadPositions;

std::string TmpDir() {
  const std::string dir = ae::test::TmpRoot() + "/gltf";
  std::filesystem::create_directories(ae::test::TmpRoot());
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

std::string Path(const std::string& name) { return TmpDir() + "/" + name; }

// Loads `path` expecting an ae::Error of `kind`; returns its message.
std::string LoadError(const std::string& path, Error::Kind kind = Error::Kind::kInput) {
  try {
    LoadAvatar(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

void Truncate(const std::string& path, long keep) { ASSERT_EQ(::truncate(path.c_str(), keep), 0); }

long FileSize(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
}

// Two meshes: mesh 0 has two primitives (a quad and a triangle) with targets
// jawOpen and smile; mesh 1 (a quad) has targets smile and blink.
GltfBuilder TwoMeshes() {
  GltfBuilder b;
  const int quad_pos = b.AddVec3(QuadPositions());
  const int quad_idx = b.AddIndices(QuadIndices());
  const int tri_pos = b.AddVec3({0, 0, 1, 1, 0, 1, 0, 1, 1});
  const int tri_idx = b.AddIndices({0, 1, 2});
  // Quad targets: jawOpen moves vertices 1 and 3; smile moves vertex 2.
  const int quad_jaw = b.AddVec3({0, 0, 0, 0, -0.5f, 0, 0, 0, 0, 0, -0.25f, 0});
  const int quad_smile = b.AddVec3({0, 0, 0, 0, 0, 0, 0.125f, 0, 0, 0, 0, 0});
  const int tri_jaw = b.AddVec3({0, 0, 0, 0, 0, 0, 0, 0, 0});
  const int tri_smile = b.AddVec3({0.5f, 0, 0, 0, 0, 0, 0, 0, 0});
  auto p0 = GltfBuilder::Primitive(quad_pos, quad_idx);
  p0.targets = {{{"POSITION", quad_jaw}}, {{"POSITION", quad_smile}}};
  auto p1 = GltfBuilder::Primitive(tri_pos, tri_idx);
  p1.targets = {{{"POSITION", tri_jaw}}, {{"POSITION", tri_smile}}};
  const int m0 = b.AddMesh({p0, p1}, "face", {"jawOpen", "smile"});

  const int q2_pos = b.AddVec3({2, 0, 0, 3, 0, 0, 3, 1, 0, 2, 1, 0});
  const int q2_smile = b.AddVec3({0, 0, 0, 0, 0.25f, 0, 0, 0, 0, 0, 0, 0});
  const int q2_blink = b.AddVec3({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1});
  auto p2 = GltfBuilder::Primitive(q2_pos, quad_idx);
  p2.targets = {{{"POSITION", q2_smile}}, {{"POSITION", q2_blink}}};
  const int m1 = b.AddMesh({p2}, "eyes", {"smile", "blink"});
  b.AddNode(m0);
  b.AddNode(m1);
  return b;
}

class LoaderFormats : public ::testing::TestWithParam<bool> {};

TEST_P(LoaderFormats, MergesMeshesPrimitivesAndTargetNames) {
  const bool glb = GetParam();
  const std::string path = Path(glb ? "two_meshes.glb" : "two_meshes.gltf");
  ASSERT_TRUE(TwoMeshes().Write(path, glb));
  const Avatar a = LoadAvatar(path);
  EXPECT_EQ(a.source, path);
  ASSERT_EQ(a.vertex_count(), 4 + 3 + 4);
  ASSERT_EQ(a.triangle_count(), 2 + 1 + 2);
  EXPECT_EQ(a.positions[4], glm::vec3(0, 0, 1));
  EXPECT_EQ(a.positions[9], glm::vec3(3, 1, 0));
  EXPECT_EQ(a.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 5, 6, 7, 8, 9, 7, 9, 10}));
  EXPECT_EQ(a.triangle_object, (std::vector<uint32_t>{0, 0, 0, 1, 1}));
  ASSERT_EQ(a.triangle_material.size(), 5u);
  ASSERT_EQ(a.materials.size(), 1u);  // the default material
  // No NORMAL: smooth normals of the z-facing triangles.
  for (const glm::vec3& n : a.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));

  ASSERT_EQ(a.coefficient_names, (std::vector<std::string>{"jawOpen", "smile", "blink"}));
  EXPECT_EQ(a.coefficient_index("blink"), 2);
  EXPECT_EQ(a.coefficient_index("nope"), -1);
  ASSERT_EQ(a.targets.size(), 3u);
  // jawOpen: quad vertices 1 and 3 only; the triangle's all-zero target is dropped.
  EXPECT_EQ(a.targets[0].vertices, (std::vector<uint32_t>{1, 3}));
  EXPECT_EQ(a.targets[0].d_position, (std::vector<glm::vec3>{{0, -0.5f, 0}, {0, -0.25f, 0}}));
  EXPECT_TRUE(a.targets[0].d_normal.empty());
  // smile drives both meshes, vertex indices ascending.
  EXPECT_EQ(a.targets[1].vertices, (std::vector<uint32_t>{2, 4, 8}));
  EXPECT_EQ(a.targets[1].d_position,
            (std::vector<glm::vec3>{{0.125f, 0, 0}, {0.5f, 0, 0}, {0, 0.25f, 0}}));
  EXPECT_EQ(a.targets[2].vertices, (std::vector<uint32_t>{10}));
  EXPECT_FALSE(a.camera.has_value());
  EXPECT_TRUE(a.lights.empty());
}

INSTANTIATE_TEST_SUITE_P(GltfAndGlb, LoaderFormats, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "glb" : "gltf"; });

TEST(Loader, MissingTargetNamesGetMeshPrefixedNames) {
  GltfBuilder b;
  auto p = GltfBuilder::Primitive(b.AddVec3(QuadPositions()), b.AddIndices(QuadIndices()));
  const int d = b.AddVec3({0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  p.targets = {{{"POSITION", d}}, {{"POSITION", d}}};
  b.AddNode(b.AddMesh({p}, "head"));
  b.AddNode(b.AddMesh({p}));
  ASSERT_TRUE(b.Write(Path("unnamed.gltf"), false));
  const Avatar a = LoadAvatar(Path("unnamed.gltf"));
  EXPECT_EQ(a.coefficient_names, (std::vector<std::string>{"head/target_0", "head/target_1",
                                                           "mesh_1/target_0", "mesh_1/target_1"}));
}

TEST(Loader, EmbeddedDataUriBuffers) {
  GltfBuilder b = TwoMeshes();
  tinygltf::TinyGLTF writer;
  const std::string path = Path("embedded.gltf");
  ASSERT_TRUE(
      writer.WriteGltfSceneToFile(&b.model(), path, false, /*embedBuffers=*/true, true, false));
  EXPECT_EQ(FileSize(Path("embedded.bin")), -1);
  const Avatar a = LoadAvatar(path);
  EXPECT_EQ(a.vertex_count(), 11);
  EXPECT_EQ(a.targets[1].vertices, (std::vector<uint32_t>{2, 4, 8}));
}

TEST(Loader, NonIndexedTriangles) {
  GltfBuilder b;
  const int pos = b.AddVec3({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, -1, 0, 0});
  b.AddNode(b.AddMesh({GltfBuilder::Primitive(pos)}));
  ASSERT_TRUE(b.Write(Path("nonindexed.gltf"), false));
  const Avatar a = LoadAvatar(Path("nonindexed.gltf"));
  EXPECT_EQ(a.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(a.positions[5], glm::vec3(-1, 0, 0));
}

TEST(Loader, QuantizedAttributesAndInterleavedStride) {
  GltfBuilder b;
  b.model().extensionsUsed = {"KHR_mesh_quantization"};
  b.model().extensionsRequired = {"KHR_mesh_quantization"};
  // POSITION: normalized SHORT, padded to 8 bytes per vertex (byteStride 8).
  const std::vector<int16_t> pos = {0,     0,     0,      0, 32767, 0,     0, 0,
                                    32767, 32767, -32767, 0, 0,     16384, 0, 0};
  const int pos_view = b.AddView(pos.data(), pos.size() * 2, 8);
  const int pos_acc =
      b.AddAccessor(pos_view, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC3, 4, true);
  // NORMAL: normalized BYTE, 4 bytes per vertex.
  const std::vector<int8_t> nrm = {0, 0, 127, 0, 0, 127, 0, 0, 0, -127, 0, 0, 127, 0, 0, 0};
  const int nrm_acc = b.AddAccessor(b.AddView(nrm.data(), nrm.size(), 4),
                                    TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_TYPE_VEC3, 4, true);
  // TEXCOORD_0: normalized UNSIGNED_SHORT.
  const std::vector<uint16_t> uv = {0, 0, 65535, 0, 65535, 65535, 0, 65535};
  const int uv_acc = b.Add(uv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC2, true);
  // Target POSITION: non-normalized BYTE (an integer delta), padded to 4 bytes.
  const std::vector<int8_t> dpos = {0, 0, 0, 0, 2, -3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const int d_acc = b.AddAccessor(b.AddView(dpos.data(), dpos.size(), 4),
                                  TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_TYPE_VEC3, 4, false);
  // Indices as UNSIGNED_BYTE.
  const std::vector<uint8_t> idx = {0, 1, 2, 0, 2, 3};
  const int idx_acc = b.Add(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR);
  auto p = GltfBuilder::Primitive(pos_acc, idx_acc, nrm_acc, uv_acc);
  p.targets = {{{"POSITION", d_acc}}};
  b.AddNode(b.AddMesh({p}, "q", {"jawOpen"}));
  ASSERT_TRUE(b.Write(Path("quantized.glb"), true));
  const Avatar a = LoadAvatar(Path("quantized.glb"));
  ASSERT_EQ(a.vertex_count(), 4);
  EXPECT_EQ(a.positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(a.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(a.positions[2], glm::vec3(1, 1, -1));
  EXPECT_FLOAT_EQ(a.positions[3].y, static_cast<float>(16384 / 32767.0));
  EXPECT_EQ(a.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(a.normals[1], glm::vec3(0, 1, 0));
  EXPECT_EQ(a.normals[2], glm::vec3(0, -1, 0));
  EXPECT_EQ(a.normals[3], glm::vec3(1, 0, 0));
  EXPECT_EQ(a.uvs[2], glm::vec2(1, 1));
  EXPECT_EQ(a.uvs[3], glm::vec2(0, 1));
  ASSERT_EQ(a.targets[0].vertices, (std::vector<uint32_t>{1}));
  EXPECT_EQ(a.targets[0].d_position[0], glm::vec3(2, -3, 1));
}

TEST(Loader, NodeTransformsApplyToPositionsDeltasAndNormals) {
  GltfBuilder b;
  const int pos = b.AddVec3({1, 0, 0, 0, 1, 0, 0, 0, 1});
  const int nrm = b.AddVec3({1, 0, 0, 1, 0, 0, 0, 0, 1});
  const int dp = b.AddVec3({0, 0, 0, 1, 0, 0, 0, 0, 0});
  const int dn = b.AddVec3({0, 1, 0, 0, 0, 0, 0, 0, 0});
  auto p = GltfBuilder::Primitive(pos, -1, nrm);
  p.targets = {{{"POSITION", dp}, {"NORMAL", dn}}};
  const int mesh = b.AddMesh({p}, "m", {"smile"});
  const int parent = b.AddNode(-1);
  b.model().nodes[parent].translation = {1, 2, 3};
  const int child = b.AddNode(mesh, parent);
  // Rotation by +90 degrees about Z, then uniform scale 2 (column-major).
  b.model().nodes[child].matrix = {0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1};
  // A mirrored instance (scale x by -1) of the same mesh.
  const int mirror = b.AddNode(mesh);
  b.model().nodes[mirror].scale = {-1, 1, 1};
  ASSERT_TRUE(b.Write(Path("transforms.gltf"), false));
  const Avatar a = LoadAvatar(Path("transforms.gltf"));
  ASSERT_EQ(a.vertex_count(), 6);
  // world = T(1,2,3) * Rz(90) * 2: (x, y, z) -> (1 - 2y, 2 + 2x, 3 + 2z).
  EXPECT_EQ(a.positions[0], glm::vec3(1, 4, 3));
  EXPECT_EQ(a.positions[1], glm::vec3(-1, 2, 3));
  EXPECT_EQ(a.positions[2], glm::vec3(1, 2, 5));
  EXPECT_EQ(a.normals[0], glm::vec3(0, 1, 0));
  EXPECT_EQ(a.normals[2], glm::vec3(0, 0, 1));
  EXPECT_EQ(a.triangle_object, (std::vector<uint32_t>{1, 2}));
  const MorphTarget& t = a.targets[0];
  ASSERT_EQ(t.vertices, (std::vector<uint32_t>{0, 1, 3, 4}));
  // Delta (0,0,0) with normal delta (0,1,0) on vertex 0: normal part only.
  EXPECT_EQ(t.d_position[0], glm::vec3(0, 0, 0));
  // Inverse-transpose of 2*Rz(90) maps (0,1,0) to (-0.5,0,0); divided by
  // |N n0| = 0.5 so decoding renormalises like the untransformed normal.
  EXPECT_EQ(t.d_normal[0], glm::vec3(-1, 0, 0));
  EXPECT_EQ(t.d_position[1], glm::vec3(0, 2, 0));
  // Decoding renormalises to normalize(N (n0 + dn)) = normalize(-0.5, 0.5, 0).
  const Frame f = Decoder(a).Decode({1.0f});
  EXPECT_NEAR(f.normals[0].x, -std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(f.normals[0].y, std::sqrt(0.5f), 1e-6f);
  EXPECT_EQ(f.normals[0].z, 0.0f);
  // The mirrored instance: positions and deltas x-negated, winding reversed.
  EXPECT_EQ(a.positions[3], glm::vec3(-1, 0, 0));
  EXPECT_EQ(t.d_position[3], glm::vec3(-1, 0, 0));
  EXPECT_EQ(a.normals[3], glm::vec3(-1, 0, 0));
  EXPECT_EQ(std::vector<uint32_t>(a.indices.begin() + 3, a.indices.end()),
            (std::vector<uint32_t>{3, 5, 4}));
}

TEST(Loader, SparseAccessors) {
  GltfBuilder b;
  // Base POSITION with a sparse override of vertex 2's position.
  const int pos_view = b.AddView(QuadPositions().data(), QuadPositions().size() * 4);
  const int pos = b.AddAccessor(pos_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4);
  const std::vector<uint8_t> pos_idx = {2};
  const std::vector<float> pos_val = {5, 5, 5};
  auto& pa = b.model().accessors[pos];
  pa.sparse.isSparse = true;
  pa.sparse.count = 1;
  pa.sparse.indices.bufferView = b.AddView(pos_idx.data(), 1);
  pa.sparse.indices.byteOffset = 0;
  pa.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  pa.sparse.values.bufferView = b.AddView(pos_val.data(), 12);
  pa.sparse.values.byteOffset = 0;
  // A target with no bufferView: zeros plus two sparse deltas.
  const int d = b.AddAccessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4);
  const std::vector<uint16_t> d_idx = {1, 3};
  const std::vector<float> d_val = {0, 0, 0.5f, 0, 0, -0.5f};
  auto& da = b.model().accessors[d];
  da.sparse.isSparse = true;
  da.sparse.count = 2;
  da.sparse.indices.bufferView = b.AddView(d_idx.data(), 4);
  da.sparse.indices.byteOffset = 0;
  da.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  da.sparse.values.bufferView = b.AddView(d_val.data(), 24);
  da.sparse.values.byteOffset = 0;
  auto p = GltfBuilder::Primitive(pos, b.AddIndices(QuadIndices()));
  p.targets = {{{"POSITION", d}}};
  b.AddNode(b.AddMesh({p}, "s", {"puff"}));
  ASSERT_TRUE(b.Write(Path("sparse.gltf"), false));
  const Avatar a = LoadAvatar(Path("sparse.gltf"));
  EXPECT_EQ(a.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(a.positions[2], glm::vec3(5, 5, 5));
  EXPECT_EQ(a.targets[0].vertices, (std::vector<uint32_t>{1, 3}));
  EXPECT_EQ(a.targets[0].d_position, (std::vector<glm::vec3>{{0, 0, 0.5f}, {0, 0, -0.5f}}));
}

TEST(Loader, CameraAndLights) {
  GltfBuilder b;
  b.AddNode(
      b.AddMesh({GltfBuilder::Primitive(b.AddVec3(QuadPositions()), b.AddIndices(QuadIndices()))}));
  tinygltf::Camera ortho;
  ortho.type = "orthographic";
  ortho.orthographic.xmag = ortho.orthographic.ymag = 1;
  ortho.orthographic.zfar = 10;
  ortho.orthographic.znear = 0.1;
  tinygltf::Camera cam;
  cam.type = "perspective";
  cam.perspective.yfov = 0.5;
  cam.perspective.znear = 0.05;
  cam.perspective.zfar = 20;
  cam.perspective.aspectRatio = 1.5;
  b.model().cameras = {ortho, cam};
  const int ortho_node = b.AddNode(-1);
  b.model().nodes[ortho_node].camera = 0;  // skipped: not perspective
  const int cam_node = b.AddNode(-1);
  b.model().nodes[cam_node].camera = 1;
  b.model().nodes[cam_node].translation = {0, 0.25, 2};

  tinygltf::Light sun;
  sun.type = "directional";
  sun.color = {1, 0.5, 0.25};
  sun.intensity = 3;
  tinygltf::Light bulb;
  bulb.type = "point";
  bulb.intensity = 40;
  bulb.range = 7;
  tinygltf::Light spot;
  spot.type = "spot";
  spot.spot.innerConeAngle = 0.25;
  spot.spot.outerConeAngle = 0.5;
  b.model().lights = {sun, bulb, spot};
  for (int i = 0; i < 3; ++i) {
    const int n = b.AddNode(-1);
    b.model().nodes[n].extensions["KHR_lights_punctual"] = test::ToValue({{"light", i}});
  }
  // Sun: rotated +90 degrees about X, so it travels along +Y.
  b.model().nodes[3].rotation = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  b.model().nodes[4].translation = {1, 2, 3};
  b.model().nodes[5].translation = {0, 0, 5};
  ASSERT_TRUE(b.Write(Path("camera_lights.gltf"), false));
  const Avatar a = LoadAvatar(Path("camera_lights.gltf"));
  ASSERT_TRUE(a.camera.has_value());
  EXPECT_FLOAT_EQ(a.camera->yfov, 0.5f);
  EXPECT_FLOAT_EQ(a.camera->znear, 0.05f);
  EXPECT_FLOAT_EQ(a.camera->zfar, 20.0f);
  EXPECT_EQ(a.camera->camera_to_world[3], glm::vec4(0, 0.25f, 2, 1));
  ASSERT_EQ(a.lights.size(), 3u);
  EXPECT_EQ(a.lights[0].type, Light::Type::kDirectional);
  EXPECT_EQ(a.lights[0].color, glm::vec3(1, 0.5f, 0.25f));
  EXPECT_FLOAT_EQ(a.lights[0].intensity, 3.0f);
  EXPECT_NEAR(a.lights[0].direction.x, 0.0f, 1e-6f);
  EXPECT_NEAR(a.lights[0].direction.y, 1.0f, 1e-6f);
  EXPECT_NEAR(a.lights[0].direction.z, 0.0f, 1e-6f);
  EXPECT_EQ(a.lights[1].type, Light::Type::kPoint);
  EXPECT_EQ(a.lights[1].position, glm::vec3(1, 2, 3));
  EXPECT_FLOAT_EQ(a.lights[1].range, 7.0f);
  EXPECT_EQ(a.lights[2].type, Light::Type::kSpot);
  EXPECT_EQ(a.lights[2].position, glm::vec3(0, 0, 5));
  EXPECT_EQ(a.lights[2].direction, glm::vec3(0, 0, -1));
  EXPECT_FLOAT_EQ(a.lights[2].inner_cone, 0.25f);
  EXPECT_FLOAT_EQ(a.lights[2].outer_cone, 0.5f);
}

TEST(Loader, LandmarkExtrasMapToMergedTriangles) {
  GltfBuilder b = TwoMeshes();
  // A mirrored third node so the barycentric swap is exercised too.
  const int mirror = b.AddNode(1);
  b.model().nodes[mirror].scale = {1, 1, -1};
  b.model().extras = test::ToValue({{"avatar_eval",
                                     {{"version", 1},
                                      {"landmarks",
                                       {{{"name", "nose_tip"},
                                         {"region", "nose"},
                                         {"node", 0},
                                         {"primitive", 1},
                                         {"triangle", 0},
                                         {"barycentric", {0.25, 0.25, 0.5}}},
                                        {{"name", "eye_0"},
                                         {"region", "eyes"},
                                         {"node", 1},
                                         {"triangle", 1},
                                         {"barycentric", {1.0, 0.0, 0.0}}},
                                        {{"name", "eye_1"},
                                         {"region", "eyes"},
                                         {"node", 2},
                                         {"triangle", 1},
                                         {"barycentric", {0.5, 0.125, 0.375}}}}}}}});
  ASSERT_TRUE(b.Write(Path("landmarks.glb"), true));
  const Avatar a = LoadAvatar(Path("landmarks.glb"));
  ASSERT_EQ(a.landmarks.size(), 3u);
  EXPECT_EQ(a.landmarks[0].triangle, 2u);
  EXPECT_EQ(a.landmarks[0].barycentric, glm::vec3(0.25f, 0.25f, 0.5f));
  EXPECT_EQ(a.landmarks[0].region, "nose");
  EXPECT_EQ(a.landmarks[0].name, "nose_tip");
  EXPECT_EQ(a.landmarks[1].triangle, 4u);
  EXPECT_EQ(a.landmarks[2].triangle, 6u);
  // Winding reversed on the mirrored node: vertices 2 and 3 swapped, weights too.
  EXPECT_EQ(a.landmarks[2].barycentric, glm::vec3(0.5f, 0.375f, 0.125f));
  const glm::vec3 p = a.positions[a.indices[6 * 3]] * 0.5f +
                      a.positions[a.indices[6 * 3 + 1]] * 0.375f +
                      a.positions[a.indices[6 * 3 + 2]] * 0.125f;
  EXPECT_EQ(p, glm::vec3(2.125f, 0.5f, 0.0f));  // 0.5 v0 + 0.125 v2 + 0.375 v3 of the quad
}

TEST(Loader, BadLandmarkTriangleIsAnError) {
  GltfBuilder b = TwoMeshes();
  b.model().extras = test::ToValue(
      {{"avatar_eval",
        {{"landmarks", {{{"node", 1}, {"triangle", 2}, {"barycentric", {1, 0, 0}}}}}}}});
  ASSERT_TRUE(b.Write(Path("bad_landmark.gltf"), false));
  const std::string msg = LoadError(Path("bad_landmark.gltf"));
  EXPECT_CONTAINS(msg, "bad_landmark.gltf: extras.avatar_eval.landmarks[0].triangle 2");
}

// ---- bad files -------------------------------------------------------------

TEST(LoaderErrors, MissingFileIsIoError) {
  const std::string msg = LoadError(Path("no_such_head.gltf"), Error::Kind::kIo);
  EXPECT_CONTAINS(msg, "no_such_head.gltf");
}

TEST(LoaderErrors, TruncatedGltf) {
  const std::string path = Path("trunc.gltf");
  ASSERT_TRUE(TwoMeshes().Write(path, false));
  Truncate(path, FileSize(path) / 2);
  const std::string msg = LoadError(path);
  EXPECT_CONTAINS(msg, "trunc.gltf: invalid JSON");
}

TEST(LoaderErrors, TruncatedBin) {
  const std::string path = Path("truncbin.gltf");
  ASSERT_TRUE(TwoMeshes().Write(path, false));
  Truncate(Path("truncbin.bin"), 10);
  const std::string msg = LoadError(path);
  EXPECT_CONTAINS(msg, "truncbin.gltf: buffers[0].uri 'truncbin.bin': file has 10 bytes");
  EXPECT_CONTAINS(msg, "truncated");
}

TEST(LoaderErrors, MissingBufferFile) {
  const std::string path = Path("nobin.gltf");
  ASSERT_TRUE(TwoMeshes().Write(path, false));
  ASSERT_EQ(std::remove(Path("nobin.bin").c_str()), 0);
  const std::string msg = LoadError(path, Error::Kind::kIo);
  EXPECT_CONTAINS(msg, "nobin.gltf: buffers[0].uri 'nobin.bin': buffer file not found");
}

TEST(LoaderErrors, TruncatedGlb) {
  const std::string path = Path("trunc.glb");
  ASSERT_TRUE(TwoMeshes().Write(path, true));
  const long size = FileSize(path);
  Truncate(path, size - 16);
  EXPECT_CONTAINS(LoadError(path), "trunc.glb: GLB header length " + std::to_string(size));
  Truncate(path, 11);
  EXPECT_CONTAINS(LoadError(path), "trunc.glb: GLB header: file has 11 bytes");
}

TEST(LoaderErrors, NotAGlb) {
  const std::string path = Path("text.glb");
  std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"}}";
  EXPECT_CONTAINS(LoadError(path), "text.glb: GLB magic");
}

GltfBuilder OneQuad(int pos_type = TINYGLTF_TYPE_VEC3,
                    int pos_component = TINYGLTF_COMPONENT_TYPE_FLOAT) {
  GltfBuilder b;
  const int pos = b.Add(QuadPositions(), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
  b.model().accessors[pos].type = pos_type;
  b.model().accessors[pos].componentType = pos_component;
  if (pos_type == TINYGLTF_TYPE_VEC2) b.model().accessors[pos].count = 6;
  b.AddNode(b.AddMesh({GltfBuilder::Primitive(pos, b.AddIndices(QuadIndices()))}));
  return b;
}

TEST(LoaderErrors, PositionAsVec2) {
  ASSERT_TRUE(OneQuad(TINYGLTF_TYPE_VEC2).Write(Path("vec2.gltf"), false));
  EXPECT_CONTAINS(LoadError(Path("vec2.gltf")),
                  "vec2.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): type "
                  "VEC2, expected VEC3");
}

TEST(LoaderErrors, PositionAsUnsignedInt) {
  ASSERT_TRUE(OneQuad(TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                  .Write(Path("uint.gltf"), false));
  EXPECT_CONTAINS(
      LoadError(Path("uint.gltf")),
      "uint.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): componentType 5125 "
      "(UNSIGNED_INT), expected FLOAT");
}

TEST(LoaderErrors, UnnormalizedByteNormal) {
  GltfBuilder b = OneQuad();
  const std::vector<int8_t> n(16, 0);
  const int acc = b.AddAccessor(b.AddView(n.data(), 16, 4), TINYGLTF_COMPONENT_TYPE_BYTE,
                                TINYGLTF_TYPE_VEC3, 4);
  b.model().meshes[0].primitives[0].attributes["NORMAL"] = acc;
  ASSERT_TRUE(b.Write(Path("bytenormal.gltf"), false));
  EXPECT_CONTAINS(
      LoadError(Path("bytenormal.gltf")),
      "meshes[0].primitives[0].attributes.NORMAL (accessors[2]): componentType 5120 (BYTE) must be "
      "normalized");
}

TEST(LoaderErrors, IndexOutOfRange) {
  GltfBuilder b;
  const int pos = b.AddVec3(QuadPositions());
  b.AddNode(b.AddMesh({GltfBuilder::Primitive(pos, b.AddIndices({0, 1, 9}))}));
  ASSERT_TRUE(b.Write(Path("badindex.gltf"), false));
  EXPECT_CONTAINS(
      LoadError(Path("badindex.gltf")),
      "badindex.gltf: meshes[0].primitives[0].indices (accessors[1]): index 2 = 9 out of range (4 "
      "vertices)");
}

TEST(LoaderErrors, AccessorOutOfBufferBounds) {
  GltfBuilder b = OneQuad();
  b.model().accessors[0].count = 5;
  ASSERT_TRUE(b.Write(Path("bounds.gltf"), false));
  const std::string msg = LoadError(Path("bounds.gltf"));
  EXPECT_CONTAINS(
      msg, "bounds.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): count 5");
  EXPECT_CONTAINS(msg, "out of buffer bounds");
}

TEST(LoaderErrors, NonTriangleMode) {
  GltfBuilder b = OneQuad();
  b.model().meshes[0].primitives[0].mode = TINYGLTF_MODE_LINE;
  ASSERT_TRUE(b.Write(Path("lines.gltf"), false));
  EXPECT_CONTAINS(LoadError(Path("lines.gltf")),
                  "lines.gltf: meshes[0].primitives[0].mode 1 (LINES)");
}

TEST(LoaderErrors, TargetVertexCountMismatch) {
  GltfBuilder b = OneQuad();
  const int d = b.AddVec3({0, 0, 1, 0, 0, 1, 0, 0, 1});
  b.model().meshes[0].primitives[0].targets = {{{"POSITION", d}}};
  ASSERT_TRUE(b.Write(Path("targetcount.gltf"), false));
  EXPECT_CONTAINS(
      LoadError(Path("targetcount.gltf")),
      "targetcount.gltf: meshes[0].primitives[0].targets[0].POSITION (accessors[2]): count 3, "
      "expected 4");
}

TEST(LoaderErrors, TargetNamesOfTheWrongLength) {
  GltfBuilder b = OneQuad();
  const int d = b.AddVec3({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  b.model().meshes[0].primitives[0].targets = {{{"POSITION", d}}, {{"POSITION", d}}};
  b.model().meshes[0].extras = test::ToValue({{"targetNames", {"jawOpen"}}});
  ASSERT_TRUE(b.Write(Path("targetnames.gltf"), false));
  EXPECT_CONTAINS(
      LoadError(Path("targetnames.gltf")),
      "targetnames.gltf: meshes[0].extras.targetNames: 1 names, but the mesh has 2 morph targets");
}

TEST(LoaderErrors, UnsupportedRequiredExtension) {
  for (const std::string ext : {"EXT_mesh_gpu_instancing", "KHR_materials_clearcoat"}) {
    GltfBuilder b = OneQuad();
    b.model().extensionsUsed = {ext};
    b.model().extensionsRequired = {ext};
    ASSERT_TRUE(b.Write(Path("ext.glb"), true));
    EXPECT_CONTAINS(LoadError(Path("ext.glb")),
                    "ext.glb: extensionsRequired[0] '" + ext + "': extension not supported");
  }
}

TEST(LoaderErrors, TinygltfErrorsBecomeOneLine) {
  // Valid JSON, but `nodes` holds a non-object: tinygltf rejects it.
  const std::string path = Path("tinyerr.gltf");
  std::ofstream(path) << R"({"asset": {"version": "2.0"}, "nodes": [3]})";
  EXPECT_CONTAINS(LoadError(path), "tinyerr.gltf: glTF parse error: ");
}

}  // namespace
}  // namespace ae
