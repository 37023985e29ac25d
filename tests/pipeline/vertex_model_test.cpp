// The vertex-model path (issue 12 bar): amara's decoded vertices over a stretch
// of the demo GT and of a demo prediction, written as (T, V*3) .npy, scored
// against amara's neutral mesh exported to OBJ (by us and by NumPy) with
// amara's anchors, vertex sets and camera in sidecars, give the same oracle
// landmark metrics as the glTF path, and LVE equals a direct NumPy
// computation of CodeTalker's definition on the same vertices.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "landmarks/anchors.h"
#include "metrics/geometry.h"
#include "pipeline/io/sequence.h"
#include "tests/decoder/python_files.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kAmara = fs::path(AE_ASSET_DIR) / "avatars" / "amara" / "amara.gltf";
const std::string kScript =
    "/usr/bin/python3 " + std::string(AE_SOURCE_DIR) + "/tests/pipeline/vertex_model_files.py ";

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// Rows [begin, end) of a coefficient file mapped onto `avatar`.
NpyArray Rows(const std::string& path, const Avatar& avatar, size_t begin, size_t end) {
  const NpyArray all = LoadSequenceFor(path, avatar);
  NpyArray a;
  a.shape = {end - begin, all.cols()};
  a.data.assign(all.data.begin() + begin * all.cols(), all.data.begin() + end * all.cols());
  return a;
}

// Each frame of `weights` decoded with amara's decoder (lip contact
// included), as a (T, V*3) array of metres.
NpyArray DecodedPositions(const Avatar& avatar, const NpyArray& weights) {
  const Decoder d(avatar);
  NpyArray out;
  out.shape = {weights.rows(), 3 * static_cast<size_t>(avatar.vertex_count())};
  Frame f;
  for (size_t t = 0; t < weights.rows(); ++t) {
    d.Decode(weights.data.data() + t * weights.cols(), weights.cols(), &f);
    for (const glm::vec3& p : f.positions) out.data.insert(out.data.end(), {p.x, p.y, p.z});
  }
  return out;
}

void WriteObj(const fs::path& p, const Avatar& a) {
  FILE* f = std::fopen(p.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, "# amara neutral\n");
  for (const glm::vec3& v : a.positions) std::fprintf(f, "v %.9g %.9g %.9g\n", v.x, v.y, v.z);
  for (size_t t = 0; t < a.indices.size(); t += 3)
    std::fprintf(f, "f %u %u %u\n", a.indices[t] + 1, a.indices[t + 1] + 1, a.indices[t + 2] + 1);
  std::fclose(f);
}

// Sidecars for template `stem` in `dir`: amara's anchors (triangle +
// barycentric), its vertex sets (the lips/skin material rule) and its camera.
void WriteSidecars(const fs::path& dir, const std::string& stem, const Avatar& amara,
                   const AvatarLandmarks& lm, const GeometryRegions& g) {
  json anchors = {{"schema", "avatar-eval/anchors"}, {"version", 1}, {"scheme", lm.scheme.name}};
  for (const LandmarkAnchor& a : lm.anchors)
    anchors["landmarks"].push_back(
        {{"name", a.name},
         {"triangle", a.triangle},
         {"barycentric", {a.barycentric[0], a.barycentric[1], a.barycentric[2]}}});
  WriteText(dir / (stem + ".anchors.json"), anchors.dump());
  const json sets = {{"schema", "avatar-eval/vertex_sets"},
                     {"version", 1},
                     {"lips", g.lips},
                     {"face", g.face},
                     {"upper_face", g.upper_face}};
  WriteText(dir / (stem + ".vertex_sets.json"), sets.dump());
  const Camera& c = *amara.camera;
  json matrix = json::array();
  for (int k = 0; k < 16; ++k) matrix.push_back(c.camera_to_world[k / 4][k % 4]);
  const json descriptor = {
      {"schema", "avatar-eval/template"},
      {"version", 1},
      {"unit", "m"},
      {"camera", {{"matrix", matrix}, {"yfov", c.yfov}, {"znear", c.znear}, {"zfar", c.zfar}}}};
  WriteText(dir / (stem + ".avatar.json"), descriptor.dump());
}

json Pooled(const std::string& out_dir) {
  std::ifstream f(out_dir + "/results.json");
  return json::parse(f)["pooled"]["metrics"];
}

json Settings(const std::string& out_dir) {
  std::ifstream f(out_dir + "/results.json");
  return json::parse(f)["settings"];
}

double Value(const json& m, const std::string& key) {
  EXPECT_TRUE(m.contains(key) && m[key]["value"].is_number()) << key;
  return m.contains(key) && m[key]["value"].is_number() ? m[key]["value"].get<double>() : NAN;
}

// The bar on frames [begin, end) of the demo GT and prediction, in scratch
// folder `name`.
void CheckVertexPathScoresAsTheGltf(size_t begin, size_t end, const std::string& name) {
  const auto start = std::chrono::steady_clock::now();
  const std::string dir = test::FreshTmpDir(name);
  const fs::path d(dir);
  const Avatar amara = LoadAvatar(kAmara.string());
  const AvatarLandmarks lm = ResolveAvatarLandmarks(kAmara.string(), amara, {});
  ASSERT_EQ(lm.anchors.size(), 100u);
  const GeometryRegions g = SelectGeometryRegions(amara);

  // Frames of the demo GT and of the 40 ms delayed prediction.
  const std::string demo = std::string(AE_ASSET_DIR) + "/demo";
  const NpyArray gt_w = Rows(demo + "/gt/amara_descriptive.npy", amara, begin, end);
  const NpyArray pred_w =
      Rows(demo + "/predictions/delay_40ms/amara_descriptive.npy", amara, begin, end);
  WriteNpy(dir + "/gt_w.npy", gt_w.shape, gt_w.data.data());
  WriteNpy(dir + "/pred_w.npy", pred_w.shape, pred_w.data.data());
  const NpyArray gt_v = DecodedPositions(amara, gt_w), pred_v = DecodedPositions(amara, pred_w);
  WriteNpy(dir + "/gt_v.npy", gt_v.shape, gt_v.data.data());
  WriteNpy(dir + "/pred_v.npy", pred_v.shape, pred_v.data.data());

  // The neutral mesh as an OBJ we write and one NumPy writes.
  WriteObj(d / "head.obj", amara);
  std::vector<float> pos;
  for (const glm::vec3& p : amara.positions) pos.insert(pos.end(), {p.x, p.y, p.z});
  WriteNpy(dir + "/neutral.npy", {amara.positions.size(), 3}, pos.data());
  std::vector<float> faces(amara.indices.begin(), amara.indices.end());
  WriteNpy(dir + "/faces.npy", {amara.indices.size() / 3, 3}, faces.data());
  ASSERT_EQ(std::system((kScript + "obj " + dir + "/neutral.npy " + dir + "/faces.npy " + dir +
                         "/numpy_head.obj")
                            .c_str()),
            0);
  // The NumPy path also takes its sequences as (T, V, 3) float64.
  ASSERT_EQ(std::system((kScript + "rank3 " + dir + "/gt_v.npy " + dir + "/gt_v3.npy").c_str()), 0);
  ASSERT_EQ(std::system((kScript + "rank3 " + dir + "/pred_v.npy " + dir + "/pred_v3.npy").c_str()),
            0);
  for (const std::string stem : {"head", "numpy_head"}) {
    WriteSidecars(d, stem, amara, lm, g);
    const Avatar t = LoadAvatar(dir + "/" + stem + ".obj");
    ASSERT_EQ(t.coefficient_kind, CoefficientKind::kPositions);
    // Same vertices (bit for bit) and the same merged triangle list, so the
    // anchors' triangles mean the same.
    ASSERT_EQ(t.positions, amara.positions) << stem;
    ASSERT_EQ(t.indices, amara.indices) << stem;
  }

  const std::string flags = " --detector oracle --bootstrap 0 --no-cache --threads 2";
  test::CliRun run = test::RunCli("score --avatar amara --gt " + dir + "/gt_w.npy --pred " + dir +
                                  "/pred_w.npy" + flags + " --out " + dir + "/r_gltf");
  ASSERT_EQ(run.code, 0) << run.err;
  run = test::RunCli("score --avatar " + dir + "/head.obj --gt " + dir + "/gt_v.npy --pred " + dir +
                     "/pred_v.npy" + flags + " --out " + dir + "/r_obj");
  ASSERT_EQ(run.code, 0) << run.err;
  run =
      test::RunCli("score --avatar " + dir + "/numpy_head.obj --gt " + dir + "/gt_v3.npy --pred " +
                   dir + "/pred_v3.npy" + flags + " --out " + dir + "/r_numpy");
  ASSERT_EQ(run.code, 0) << run.err;

  const json ref = Pooled(dir + "/r_gltf");
  EXPECT_EQ(Settings(dir + "/r_obj")["landmark_anchors"], "sidecar");
  EXPECT_EQ(Settings(dir + "/r_obj")["vertex_sets"], "sidecar");
  EXPECT_EQ(Settings(dir + "/r_gltf")["vertex_sets"], "materials");
  for (const std::string out : {"r_obj", "r_numpy"}) {
    const json m = Pooled(dir + "/" + out);
    for (const char* region : {"eyebrows", "eyes", "nose", "mouth", "jaw", "all"}) {
      const std::string key = std::string(region) + ".mse_px2";
      const double want = Value(ref, key), got = Value(m, key);
      EXPECT_GT(want, 0.0) << key;  // the delayed prediction differs from the GT
      EXPECT_NEAR(got, want, 1e-6) << out << " " << key;
      std::printf("%s %-18s gltf %.12g  template %.12g  |diff| %.3g px^2\n", out.c_str(),
                  key.c_str(), want, got, std::abs(got - want));
    }
    for (const char* key :
         {"lip_closure.f1", "geometry.lve_max_sq_mm2", "geometry.mve_mm", "geometry.fdd_abs_mm"}) {
      if (!ref.contains(key)) continue;
      EXPECT_NEAR(Value(m, key), Value(ref, key), 1e-9 * std::abs(Value(ref, key)))
          << out << " " << key;
    }
  }

  // LVE against NumPy's CodeTalker computation on the same files and lip set.
  for (const auto& [out, gt, pred] : std::vector<std::array<std::string, 3>>{
           {"r_obj", "gt_v.npy", "pred_v.npy"}, {"r_numpy", "gt_v3.npy", "pred_v3.npy"}}) {
    const std::string cmd = kScript + "lve " + dir + "/" + gt + " " + dir + "/" + pred + " " + dir +
                            "/head.vertex_sets.json > " + dir + "/lve.txt";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const double numpy_lve = std::stod(test::ReadWholeFile(dir + "/lve.txt"));
    const double ours = Value(Pooled(dir + "/" + out), "geometry.lve_max_sq_mm2");
    EXPECT_GT(numpy_lve, 0.0);
    EXPECT_NEAR(ours, numpy_lve, 1e-9 * numpy_lve) << out;
    std::printf("%s LVE ours %.17g mm^2  numpy %.17g mm^2  rel %.3g\n", out.c_str(), ours,
                numpy_lve, std::abs(ours - numpy_lve) / numpy_lve);
  }
  std::printf("frames %zu:%zu elapsed %.1f s\n", begin, end,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

// The bar as issue 12 states it: a few dozen frames (slow label).
TEST(VertexModel, DecodedVerticesOnAnObjTemplateScoreAsTheGltf) {
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  CheckVertexPathScoresAsTheGltf(600, 640, "vertex_model_bar");
}

// The same checks on a few frames, in the fast subset.
TEST(VertexModel, FewFramesOnAnObjTemplateScoreAsTheGltf) {
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  CheckVertexPathScoresAsTheGltf(610, 614, "vertex_model_fast");
}

// An ellipsoid head stand-in (0.16 wide, 0.24 high, 0.20 deep, metres) as
// an ASCII PLY with quads and triangle caps; returns its vertex count.
size_t WriteEllipsoidPly(const fs::path& p) {
  const int rings = 12, segments = 16;
  std::vector<glm::vec3> v;
  v.push_back({0, 0.12f, 0});
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * k / segments;
      v.push_back(glm::vec3(0.08 * std::sin(th) * std::sin(ph), 0.12 * std::cos(th),
                            0.10 * std::sin(th) * std::cos(ph)));
    }
  v.push_back({0, -0.12f, 0});
  std::vector<std::vector<int>> faces;
  const int bottom = static_cast<int>(v.size()) - 1;
  auto at = [&](int r, int k) { return 1 + (r - 1) * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) {
    faces.push_back({0, at(1, k), at(1, k + 1)});
    for (int r = 1; r + 1 < rings; ++r)
      faces.push_back({at(r, k), at(r + 1, k), at(r + 1, k + 1), at(r, k + 1)});
    faces.push_back({bottom, at(rings - 1, k + 1), at(rings - 1, k)});
  }
  std::ofstream f(p);
  f << "ply\nformat ascii 1.0\nelement vertex " << v.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << faces.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  f.precision(9);
  for (const glm::vec3& q : v) f << q.x << " " << q.y << " " << q.z << "\n";
  for (const auto& face : faces) {
    f << face.size();
    for (int i : face) f << " " << i;
    f << "\n";
  }
  return v.size();
}

// Pixels of a rendered PNG (8-bit RGB).
std::vector<unsigned char> ReadPng(const std::string& path, int* w, int* h) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  std::vector<unsigned char> px(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, -1, OIIO::TypeDesc::UINT8, px.data());
  std::vector<unsigned char> rgb;
  for (size_t i = 0; i < px.size(); i += spec.nchannels)
    rgb.insert(rgb.end(), {px[i], px[i + 1], px[i + 2]});
  return rgb;
}

// A PLY template renders with its framing camera: the neutral face without
// --coeffs, then a (T, V, 3) sequence frame by frame.
TEST(VertexModelCli, PlyTemplateRendersFramedNeutralAndSequence) {
  const std::string dir = test::FreshTmpDir("vertex_model_render");
  const size_t v = WriteEllipsoidPly(fs::path(dir) / "egg.ply");
  test::CliRun run =
      test::RunCli("render --avatar " + dir + "/egg.ply --threads 2 --out " + dir + "/neutral");
  ASSERT_EQ(run.code, 0) << run.err;
  int w = 0, h = 0;
  const std::vector<unsigned char> px = ReadPng(dir + "/neutral/frame_000000.png", &w, &h);
  ASSERT_EQ(w, 960);
  ASSERT_EQ(h, 640);
  // Background is the corner's colour. The rule frames 0.594 of the box
  // height around a point 0.42 h below the top, as the built-ins frame
  // their heads (scalp and neck cropped): the egg spans 3/4 of the width
  // and overflows the height, covering about 62% of the frame.
  const unsigned char* bg = &px[0];
  size_t covered = 0;
  for (size_t i = 0; i < px.size(); i += 3)
    covered += px[i] != bg[0] || px[i + 1] != bg[1] || px[i + 2] != bg[2];
  const double share = static_cast<double>(covered) / (w * h);
  EXPECT_GT(share, 0.5) << share;
  EXPECT_LT(share, 0.75) << share;
  const unsigned char* centre = &px[(static_cast<size_t>(h / 2) * w + w / 2) * 3];
  EXPECT_TRUE(centre[0] != bg[0] || centre[1] != bg[1] || centre[2] != bg[2]);
  // Grey material: channels within the lights' tint of each other.
  EXPECT_NEAR(centre[0], centre[1], 12);
  EXPECT_NEAR(centre[1], centre[2], 12);

  // Two frames of positions as (T, V, 3): the template, then lifted 2 cm.
  const Avatar egg = LoadAvatar(dir + "/egg.ply");
  ASSERT_EQ(static_cast<size_t>(egg.vertex_count()), v);
  std::vector<float> seq = egg.NeutralCoefficients();
  std::vector<float> lifted = egg.NeutralCoefficients();
  for (size_t i = 0; i < v; ++i) lifted[3 * i + 1] += 0.02f;
  seq.insert(seq.end(), lifted.begin(), lifted.end());
  WriteNpy(dir + "/seq.npy", {2, v, 3}, seq.data());
  run = test::RunCli("render --avatar " + dir + "/egg.ply --coeffs " + dir +
                     "/seq.npy --threads 2 --out " + dir + "/seq");
  ASSERT_EQ(run.code, 0) << run.err;
  int w1 = 0, h1 = 0;
  EXPECT_EQ(ReadPng(dir + "/seq/frame_000000.png", &w1, &h1), px);
  EXPECT_NE(ReadPng(dir + "/seq/frame_000001.png", &w1, &h1), px);
}

// Sequences of the wrong shape or with non-finite positions, and template
// files that cannot be used: one line, exit 3 (kInput) or 4 (kIo).
TEST(VertexModelCli, WrongShapesAndBadTemplatesAreOneLineErrors) {
  const std::string dir = test::FreshTmpDir("vertex_model_errors");
  WriteText(fs::path(dir) / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const std::string q = dir + "/q.obj";
  auto info = [&](const std::string& coeffs) {
    return test::RunCli("info --avatar " + q + " --coeffs " + coeffs);
  };
  std::vector<float> data(2 * 5 * 4, 0.25f);
  WriteNpy(dir + "/t11.npy", {2, 11}, data.data());
  test::CliRun run = info(dir + "/t11.npy");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/t11.npy: shape (2, 11): expected (T, V*3) = (T, 12) or (T, 4, 3) "
                         "vertex positions of template " +
                         q + " (V = 4)\n");
  WriteNpy(dir + "/t53.npy", {2, 5, 3}, data.data());
  run = info(dir + "/t53.npy");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/t53.npy: shape (2, 5, 3): expected (T, V*3) = (T, 12) or (T, 4, 3) "
                         "vertex positions of template " +
                         q + " (V = 4)\n");
  WriteNpy(dir + "/t44.npy", {2, 4, 4}, data.data());
  run = info(dir + "/t44.npy");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/t44.npy: shape (2, 4, 4): expected (T, V, 3) vertex positions or "
                         "(T, V*3)\n");
  WriteNpy(dir + "/t4d.npy", {1, 2, 2, 3}, data.data());
  run = info(dir + "/t4d.npy");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/t4d.npy: shape (1, 2, 2, 3): rank 4, expected 2 (T, D)\n");
  std::vector<float> bad(24, 0.5f);
  bad[12 + 7] = std::numeric_limits<float>::infinity();
  WriteNpy(dir + "/inf.npy", {2, 4, 3}, bad.data());
  run = info(dir + "/inf.npy");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/inf.npy: frame 1, column 7 (v2.y): value inf is not finite\n");
  // A (T, V, 3) file of the right size is accepted.
  bad[19] = 0.5f;
  WriteNpy(dir + "/ok.npy", {2, 4, 3}, bad.data());
  run = info(dir + "/ok.npy");
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("frames       2"), std::string::npos) << run.out;

  WriteText(fs::path(dir) / "nofaces.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  run = test::RunCli("info --avatar " + dir + "/nofaces.ply");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/nofaces.ply: template has 3 vertices but no faces (a point cloud "
                         "cannot be rendered)\n");
  WriteText(fs::path(dir) / "head.fbx", "binary");
  run = test::RunCli("info --avatar " + dir + "/head.fbx");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/head.fbx: avatar file extension '.fbx': expected .gltf, .glb (glTF "
                         "2.0), .obj, .ply (template mesh) or .json (neural avatar)\n");
  run = test::RunCli("render --avatar " + q + " --avatar-descriptor " + dir + "/none.json --out " +
                     dir + "/r");
  EXPECT_EQ(run.code, 4);
  EXPECT_EQ(run.err, "avatar-eval: error: " + dir +
                         "/none.json: cannot open the avatar descriptor: No such file or "
                         "directory\n");
  EXPECT_FALSE(fs::exists(dir + "/r"));
}

}  // namespace
}  // namespace ae
