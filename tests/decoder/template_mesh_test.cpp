// Template-mesh avatars (OBJ through tinyobjloader, PLY by our reader): vertex
// order kept exactly for files NumPy and a Blender-style writer produced,
// polygons fanned, the descriptor, the positions decode and one-line errors.
#include "decoder/template_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "decoder/coefficient_file.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "decoder/obj_reader.h"
#include "decoder/ply_reader.h"
#include "tests/decoder/python_files.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

std::string ErrorOf(const std::function<void()>& f, Error::Kind* kind = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

// The NumPy-written meshes (tests/decoder/write_template_meshes.py), once
// per process.
std::string NumpyMeshes() {
  if (!test::HavePythonNumpy()) return "";
  const std::string dir = test::FreshTmpDir("numpy_meshes_" + std::to_string(::getpid()));
  const std::string cmd = "/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                          "/tests/decoder/write_template_meshes.py " + dir;
  return std::system(cmd.c_str()) == 0 ? dir : "";
}

std::vector<std::vector<uint32_t>> FacesOf(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<uint32_t>> faces;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    faces.emplace_back();
    uint32_t v;
    while (ls >> v) faces.back().push_back(v);
  }
  return faces;
}

TEST(TemplateMesh, NumpyWrittenObjAndPlyKeepTheFileVertexOrderExactly) {
  const std::string dir = NumpyMeshes();
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const NpyArray want = ReadNpy(dir + "/positions.npy");
  const auto faces = FacesOf(dir + "/faces.txt");
  ASSERT_EQ(want.shape, (std::vector<size_t>{7, 3}));
  ASSERT_EQ(faces.size(), 3u);
  std::vector<uint32_t> fanned;
  for (const auto& f : faces)
    for (size_t k = 1; k + 1 < f.size(); ++k) fanned.insert(fanned.end(), {f[0], f[k], f[k + 1]});
  for (const char* name : {"numpy.obj", "ascii.ply", "binary_le.ply", "binary_be.ply"}) {
    SCOPED_TRACE(name);
    const Avatar a = LoadAvatar(dir + "/" + name);
    EXPECT_EQ(a.coefficient_kind, CoefficientKind::kPositions);
    ASSERT_EQ(a.vertex_count(), 7);
    EXPECT_EQ(a.coefficient_count(), 21);
    EXPECT_EQ(a.coefficient_names[4], "v1.y");
    for (int v = 0; v < 7; ++v)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(a.positions[v][k], want.data[3 * v + k]) << "vertex " << v;
        EXPECT_EQ(a.NeutralCoefficients()[3 * v + k], want.data[3 * v + k]);
      }
    EXPECT_EQ(a.indices, fanned);
    EXPECT_EQ(a.triangle_count(), 1 + 2 + 3);
  }
}

// As Blender's OBJ exporter writes: comments, mtllib/usemtl (the .mtl file
// absent), o/g/s lines, vt and vn, `f v/vt/vn` and `f v//vn` corners, quads,
// a negative (relative) index, a line element.
TEST(TemplateMesh, BlenderStyleObjKeepsVOrderAndFansQuads) {
  const std::string dir = test::FreshTmpDir("blender_obj");
  WriteText(dir + "/head.obj",
            "# Blender 4.1 OBJ File\n"
            "# www.blender.org\n"
            "mtllib head.mtl\n"
            "o Head\n"
            "v 0.5 0 0\n"
            "v 1 0.25 0\n"
            "v 1 1 0.125\n"
            "v 0 1 0\n"
            "v 2 0 0\n"
            "vn 0 0 1\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "s 0\n"
            "g face\n"
            "usemtl Skin\n"
            "f 4/4/1 1/1/1 2/2/1 3/3/1\n"
            "f 2//1 5//1 -3//1\n"
            "l 1 2\n");
  const Avatar a = LoadAvatar(dir + "/head.obj");
  ASSERT_EQ(a.vertex_count(), 5);
  EXPECT_EQ(a.positions[0], glm::vec3(0.5f, 0, 0));
  EXPECT_EQ(a.positions[2], glm::vec3(1, 1, 0.125f));
  EXPECT_EQ(a.positions[4], glm::vec3(2, 0, 0));
  EXPECT_EQ(a.indices, (std::vector<uint32_t>{3, 0, 1, 3, 1, 2, 1, 4, 2}));
  ASSERT_EQ(a.materials.size(), 1u);
  EXPECT_EQ(a.materials[0].name, "default");
  EXPECT_EQ(a.materials[0].base_color_factor, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  EXPECT_EQ(a.materials[0].roughness, 0.6f);
  EXPECT_EQ(a.triangle_material, (std::vector<uint32_t>{0, 0, 0}));
  EXPECT_TRUE(a.textures.empty());
  EXPECT_EQ(a.lights.size(), 2u);
  ASSERT_TRUE(a.camera.has_value());
  EXPECT_EQ(a.camera->width, 960);
  EXPECT_EQ(a.camera->height, 640);
  // Normal of the flat quad in z = 0 region: the vertex 0 only touches the
  // quad's triangles (3,0,1) and (3,1,2)... whose normals point along +Z.
  EXPECT_NEAR(a.normals[0].z, 1.0f, 1e-6f);
}

TEST(TemplateMesh, FramingCameraLooksAlongMinusZAtTheUpperFrontOfTheBox) {
  const std::string dir = test::FreshTmpDir("framing");
  // A box 0.2 wide, 0.3 high (y -0.2 .. 0.1), 0.2 deep (z -0.1 .. 0.1).
  WriteText(dir + "/box.obj",
            "v -0.1 -0.2 -0.1\nv 0.1 -0.2 -0.1\nv 0.1 0.1 -0.1\nv -0.1 0.1 -0.1\n"
            "v -0.1 -0.2 0.1\nv 0.1 -0.2 0.1\nv 0.1 0.1 0.1\nv -0.1 0.1 0.1\n"
            "f 5 6 7 8\nf 1 4 3 2\n");
  const Avatar a = LoadAvatar(dir + "/box.obj");
  const glm::mat4& m = a.camera->camera_to_world;
  const double h = 0.3, distance = 0.297 * h / std::tan(0.3711672746622055 / 2);
  EXPECT_NEAR(m[3].x, 0.0, 1e-7);
  EXPECT_NEAR(m[3].y, 0.1 - 0.42 * h, 1e-7);
  EXPECT_NEAR(m[3].z, 0.1 - 0.29 * 0.2 + distance, 1e-6);
  EXPECT_NEAR(m[2].z, 1.0, 1e-7);  // local +Z (away from the view) is world +Z
  EXPECT_NEAR(m[1].y, 1.0, 1e-7);
  EXPECT_FLOAT_EQ(a.camera->yfov, 0.3711672746622055f);
  EXPECT_NEAR(a.camera->znear, 0.09 * distance, 1e-7);
}

TEST(TemplateMesh, DescriptorUnitsFrameAlbedoAndCamera) {
  const std::string dir = test::FreshTmpDir("descriptor");
  WriteText(dir + "/t.obj", "v 0 0 0\nv 1000 0 0\nv 0 1000 0\nv 0 0 500\nf 1 2 3\nf 1 3 4\n");
  // Millimetres, up = +Z and front = -Y (a Z-up file): world = rotated and
  // scaled by 1/1000.
  WriteText(dir + "/t.avatar.json",
            R"({"schema": "avatar-eval/template", "version": 1, "unit": "mm",
                "up": [0, 0, 1], "front": [0, -1, 0], "albedo": [0.25, 0.5, 1],
                "camera": {"position": [0, -600, 0], "target": [0, 0, 0], "yfov_deg": 20,
                           "znear": 50, "zfar": 5000}})");
  const Avatar a = LoadAvatar(dir + "/t.obj");
  EXPECT_FALSE(a.template_to_world_is_identity);
  // right = up x front = (0,0,1) x (0,-1,0) = (1,0,0): x stays, z -> y, -y -> z.
  EXPECT_NEAR(a.positions[1].x, 1.0f, 1e-7f);
  EXPECT_NEAR(a.positions[2].z, -1.0f, 1e-7f);
  EXPECT_NEAR(a.positions[3].y, 0.5f, 1e-7f);
  EXPECT_EQ(a.materials[0].base_color_factor, glm::vec4(0.25f, 0.5f, 1.0f, 1.0f));
  const glm::mat4& m = a.camera->camera_to_world;
  EXPECT_NEAR(m[3].z, 0.6f, 1e-6f);  // 600 mm in front, in metres
  EXPECT_NEAR(m[1].y, 1.0f, 1e-6f);  // the camera's up is the template's up (+Z)
  EXPECT_NEAR(a.camera->yfov, 20 * M_PI / 180, 1e-7);
  EXPECT_NEAR(a.camera->znear, 0.05f, 1e-8f);
  EXPECT_NEAR(a.camera->zfar, 5.0f, 1e-6f);
  // The file's coordinates decode to the same world positions.
  const Decoder d(a);
  const Frame f = d.Decode(a.NeutralCoefficients());
  for (int v = 0; v < a.vertex_count(); ++v) EXPECT_EQ(f.positions[v], a.positions[v]);

  // --avatar-descriptor (LoadOptions::avatar_descriptor) replaces the sidecar.
  WriteText(dir + "/other.json", R"({"unit": "cm"})");
  LoadOptions lo;
  lo.avatar_descriptor = dir + "/other.json";
  EXPECT_NEAR(LoadAvatar(dir + "/t.obj", lo).positions[1].x, 10.0f, 1e-5f);
}

// (T, V, 3) positions, as NumPy saves them in .npy and .npz, read as
// (T, V*3) for a template avatar only.
TEST(TemplateMesh, VertexTriplesFromNumpyReadAsRows) {
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const std::string dir = test::FreshTmpDir("triples");
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import numpy as np; "
                         "a = np.arange(42, dtype=np.float64).reshape(2, 7, 3) / 8; "
                         "np.save('" +
                         dir + "/seq.npy', a); np.savez('" + dir + "/seq.npz', weights=a)\"")
                            .c_str()),
            0);
  CoefficientFileOptions o;
  o.vertex_positions = true;
  for (const char* name : {"seq.npy", "seq.npz"}) {
    const NamedSequence s = ReadCoefficientFile(dir + "/" + name, o);
    EXPECT_EQ(s.frames, 2u) << name;
    ASSERT_EQ(s.columns, 21u) << name;
    EXPECT_EQ(s.file_shape, (std::vector<size_t>{2, 7, 3})) << name;
    for (size_t i = 0; i < 42; ++i) EXPECT_EQ(s.data[i], i / 8.0f) << name << " " << i;
  }
  EXPECT_EQ(ErrorOf([&] { ReadCoefficientFile(dir + "/seq.npy", {}); }),
            dir + "/seq.npy: shape (2, 7, 3): rank 3, expected 2 (T, D)");
}

TEST(TemplateMesh, DescriptorErrorsNameTheFieldAndValue) {
  const std::string dir = test::FreshTmpDir("descriptor_errors");
  WriteText(dir + "/t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string d = dir + "/t.avatar.json";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"unit": "km"})", d + ": unit = \"km\": expected \"m\", \"cm\" or \"mm\""},
      {R"({"schema": "x"})", d + ": schema = \"x\": expected \"avatar-eval/template\""},
      {R"({"version": 2})", d + ": version = 2: expected 1"},
      {R"({"up": [0, 0, 0]})", d + ": up = [0,0,0]: a zero vector has no direction"},
      {R"({"front": [0, 1, 0]})",
       d + ": front = [0,1,0]: not perpendicular to up (|cos| 1 > 1e-3)"},
      {R"({"albedo": [0.5, 2, 0]})", d + ": albedo[1] = 2: must be in [0, 1]"},
      {R"({"camera": {"position": [0, 0, 1]}})",
       d + ": camera = {\"position\":[0,0,1]}: needs position and target (or matrix)"},
      {R"({"camera": {"matrix": [1, 0]}})", d + ": camera.matrix = [1,0]: expected 16 numbers"},
      {R"({"colour": 1})",
       d + ": colour = 1: unknown field (known: schema, version, unit, up, front, camera, "
           "albedo)"},
  };
  for (const auto& [json, want] : cases) {
    WriteText(d, json);
    Error::Kind kind = Error::Kind::kInternal;
    EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/t.obj"); }, &kind), want) << json;
    EXPECT_EQ(kind, Error::Kind::kInput);
  }
  LoadOptions lo;
  lo.avatar_descriptor = dir + "/missing.json";
  Error::Kind kind = Error::Kind::kInternal;
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/t.obj", lo); }, &kind),
            dir + "/missing.json: cannot open the avatar descriptor: No such file or directory");
  EXPECT_EQ(kind, Error::Kind::kIo);
}

TEST(TemplateMesh, MeshErrorsAreOneLineWithFileAndValue) {
  const std::string dir = test::FreshTmpDir("mesh_errors");
  WriteText(dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/points.obj"); }),
            dir +
                "/points.obj: template has 3 vertices but no faces (a point cloud cannot be "
                "rendered)");
  WriteText(dir + "/bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/bad_index.obj"); }),
            dir + "/bad_index.obj: face 0 (shape ''): vertex index 9 outside [1, 3]");
  Error::Kind kind = Error::Kind::kInternal;
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/head.fbx"); }, &kind),
            dir +
                "/head.fbx: avatar file extension '.fbx': expected .gltf, .glb (glTF 2.0), .obj, "
                ".ply (template mesh) or .json (neural avatar)");
  EXPECT_EQ(kind, Error::Kind::kInput);
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/none.ply"); }, &kind),
            dir + "/none.ply: cannot open: No such file or directory");
  EXPECT_EQ(kind, Error::Kind::kIo);

  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  std::string body(3 * 3 * 4, '\0');
  WriteText(dir + "/truncated.ply", header + body + std::string("\x03\x00\x00\x00\x00", 5));
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(dir + "/truncated.ply"); }),
            dir +
                "/truncated.ply: element face row 0, property vertex_indices[1]: file truncated "
                "(binary body ends at byte " +
                std::to_string(header.size() + body.size() + 5) + ")");
  WriteText(dir + "/short.ply",
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 0 0\n1 1\n");
  EXPECT_EQ(ErrorOf([&] { ReadPlyMesh(dir + "/short.ply"); }),
            dir + "/short.ply: element vertex row 1, property z: file truncated");
  WriteText(dir + "/noend.ply", "ply\nformat ascii 1.0\nelement vertex 2\n");
  EXPECT_EQ(ErrorOf([&] { ReadPlyMesh(dir + "/noend.ply"); }),
            dir + "/noend.ply: header has no end_header line (truncated?)");
  WriteText(dir + "/nan.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 nan 0\n");
  EXPECT_EQ(ErrorOf([&] { ReadPlyMesh(dir + "/nan.ply"); }),
            dir + "/nan.ply: element vertex row 0, property y: value nan is not finite");
}

TEST(TemplateMesh, PositionsDecodeWritesCoordinatesAndAreaWeightedNormals) {
  const std::string dir = test::FreshTmpDir("decode_positions");
  WriteText(dir + "/quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const Avatar a = LoadAvatar(dir + "/quad.obj");
  const Decoder d(a);
  // Lift vertex 2 by 1 along z: triangle (0,1,2) gets normal (0,-1,1)/sqrt2
  // times area sqrt2/2 ... summed unnormalised as cross products.
  std::vector<float> c = a.NeutralCoefficients();
  c[3 * 2 + 2] = 1.0f;
  const Frame f = d.Decode(c);
  EXPECT_EQ(f.positions[2], glm::vec3(1, 1, 1));
  EXPECT_EQ(f.positions[0], glm::vec3(0, 0, 0));
  // Triangle (0,1,2): cross((1,0,0), (1,1,1)) = (0,-1,1); (0,2,3):
  // cross((1,1,1), (0,1,0)) = (-1,0,1). Vertex 0 sums both: (-1,-1,2).
  const glm::vec3 n0 = glm::normalize(glm::vec3(-1, -1, 2));
  EXPECT_FLOAT_EQ(f.normals[0].x, n0.x);
  EXPECT_FLOAT_EQ(f.normals[0].z, n0.z);
  EXPECT_FLOAT_EQ(f.normals[1].y, glm::normalize(glm::vec3(0, -1, 1)).y);
  // Non-finite coordinates: one line naming the frame and column.
  c[7] = NAN;
  Frame g;
  EXPECT_EQ(ErrorOf([&] { d.Decode(c.data(), c.size(), &g, "pred.npy", 3); }),
            "pred.npy: frame 3, column 7 ('v2.y'): value nan is not finite");
  EXPECT_EQ(ErrorOf([&] { d.Decode(c.data(), 11, &g, "pred.npy", 0); }),
            "pred.npy: frame 0: 11 coefficients, but avatar " + dir + "/quad.obj has 12");
}

}  // namespace
}  // namespace ae
