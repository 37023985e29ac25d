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
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "landmarks/anchors.h"
#include "metrics/geometry.h"
#include "pipeline/sequence.h"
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

TEST(VertexModel, DecodedVerticesOnAnObjTemplateScoreAsTheGltf) {
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const auto start = std::chrono::steady_clock::now();
  const std::string dir = test::FreshTmpDir("vertex_model");
  const fs::path d(dir);
  const Avatar amara = LoadAvatar(kAmara.string());
  const AvatarLandmarks lm = ResolveAvatarLandmarks(kAmara.string(), amara, {});
  ASSERT_EQ(lm.anchors.size(), 100u);
  const GeometryRegions g = SelectGeometryRegions(amara);

  // Frames 600:640 of the demo GT and of the 40 ms delayed prediction.
  const std::string demo = std::string(AE_ASSET_DIR) + "/demo";
  const NpyArray gt_w = Rows(demo + "/gt/amara_descriptive.npy", amara, 600, 640);
  const NpyArray pred_w =
      Rows(demo + "/predictions/delay_40ms/amara_descriptive.npy", amara, 600, 640);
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
  std::printf("elapsed %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace
}  // namespace ae
