// A neural avatar end to end through the CLI: an ONNX decoder (written by
// python3-onnx) that is amara's jawOpen and mouthSmileLeft morph targets
// (verts = code @ deltas, then the template's lip contact) on the amara
// template. `info` describes the network; `score` with the oracle and with
// the image detector gives exactly 0 / F1 1 for GT against itself, and a
// delayed prediction scores as the glTF avatar scores the same motion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using nlohmann::json;

const std::string kAmara = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";
const std::string kGt = std::string(AE_ASSET_DIR) + "/demo/gt/amara_descriptive.npy";
const std::string kFlags = " --frames 50:90 --bootstrap 0 --no-cache --threads 2";
const char* kChannels[2] = {"jawOpen", "mouthSmileLeft"};

json ReadJson(const std::string& path) { return json::parse(test::ReadWholeFile(path)); }

// Writes the decoder, its descriptor and the sequences into `dir`: gt2/pred2
// (T, 2) codes; gt52/pred52 the same motion as amara's 52 weights. The
// prediction is the GT delayed by 8 frames (80 ms at 100 fps).
bool WriteNeuralAvatar(const std::string& dir) {
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  const Avatar a = LoadAvatar(kAmara, lo);
  const size_t V = a.positions.size();
  std::vector<float> dpos(2 * 3 * V, 0.0f);
  for (int c = 0; c < 2; ++c) {
    const MorphTarget& t = a.targets[a.coefficient_index(kChannels[c])];
    for (size_t i = 0; i < t.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) dpos[c * 3 * V + 3 * t.vertices[i] + k] = t.d_position[i][k];
  }
  WriteNpy(dir + "/dpos.npy", {2, 3 * V}, dpos.data());
  if (std::system(("/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                   "/tests/decoder/write_onnx_decoders.py offsets " + dir)
                      .c_str()) != 0)
    return false;
  const json d = {{"schema", "avatar-eval/neural-avatar"},
                  {"version", 1},
                  {"template", kAmara},
                  {"decoder", "offsets.onnx"},
                  {"lipContact", true},
                  {"inputs",
                   {{"coefficients",
                     {{"name", "code"}, {"count", 2}, {"names", {kChannels[0], kChannels[1]}}}}}},
                  {"outputs", {{"vertices", {{"name", "verts"}, {"kind", "offsets"}}}}}};
  std::ofstream(dir + "/jaw.neural.json") << d.dump(1);
  const NpyArray gt = ReadNpy(kGt);
  const size_t T = gt.rows(), C = gt.cols();
  std::vector<float> g2(2 * T), p2(2 * T), g52(C * T, 0.0f), p52(C * T, 0.0f);
  for (size_t t = 0; t < T; ++t)
    for (int c = 0; c < 2; ++c) {
      const size_t col = static_cast<size_t>(a.coefficient_index(kChannels[c]));
      const float g = gt.data[t * C + col];
      const float p = gt.data[(t < 8 ? 0 : t - 8) * C + col];
      g2[2 * t + c] = g;
      p2[2 * t + c] = p;
      g52[t * C + col] = g;
      p52[t * C + col] = p;
    }
  WriteNpy(dir + "/gt2.npy", {T, 2}, g2.data());
  WriteNpy(dir + "/pred2.npy", {T, 2}, p2.data());
  WriteNpy(dir + "/gt52.npy", {T, C}, g52.data());
  WriteNpy(dir + "/pred52.npy", {T, C}, p52.data());
  return true;
}

bool HavePythonOnnx() {
  return std::system("/usr/bin/python3 -c 'import numpy, onnx' >/dev/null 2>&1") == 0;
}

TEST(NeuralAvatarCli, InfoDescribesTheNetwork) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("neural_info");
  ASSERT_TRUE(WriteNeuralAvatar(dir));
  const test::CliRun run = test::RunCli("info --avatar " + dir + "/jaw.neural.json");
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* want : {"coefficients 2\n", "latent code of 2 values, input \"code\"",
                           "neural decoder ", "parameters, 1 nodes, opset 11, IR 7",
                           "made by avatar-eval tests", "lip contact after decoding",
                           "operators MatMul\n", "input  code float32 (N, 2): coefficients",
                           "output verts float32 (N, 252705): vertex offsets, m"})
    EXPECT_NE(run.out.find(want), std::string::npos) << want << "\n" << run.out;
}

TEST(NeuralAvatarCli, ScoresLikeTheGltfAvatarAndGtAgainstItselfIsExact) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("neural_score");
  ASSERT_TRUE(WriteNeuralAvatar(dir));
  const std::string neural = " --avatar " + dir + "/jaw.neural.json";
  const std::string model =
      " --landmark-model " + std::string(AE_ASSET_DIR) + "/landmarks/kazemi100.dat";
  for (const std::string detector : {"oracle", "image"}) {
    const std::string out = dir + "/self_" + detector;
    const test::CliRun run = test::RunCli(
        "score" + neural + " --gt " + dir + "/gt2.npy --pred " + dir + "/gt2.npy --detector " +
        detector + (detector == "image" ? model : "") + kFlags + " --out " + out);
    ASSERT_EQ(run.code, 0) << run.err;
    const json m = ReadJson(out + "/results.json")["pooled"]["metrics"];
    for (const char* region : {"all", "jaw", "eyebrows", "eyes", "nose", "mouth"})
      EXPECT_EQ(m[std::string(region) + ".mse_px2"]["value"], 0.0) << detector << " " << region;
    EXPECT_EQ(m["lip_closure.f1"]["value"], 1.0) << detector;
    EXPECT_GT(m["lip_closure.gt_closed_frames"]["value"].get<double>(), 0.0) << detector;
  }
  // The delayed prediction: the neural avatar against the glTF one.
  test::CliRun run =
      test::RunCli("score" + neural + " --gt " + dir + "/gt2.npy --pred " + dir +
                   "/pred2.npy --detector oracle" + kFlags + " --out " + dir + "/neural");
  ASSERT_EQ(run.code, 0) << run.err;
  run = test::RunCli("score --avatar amara --gt " + dir + "/gt52.npy --pred " + dir +
                     "/pred52.npy --detector oracle" + kFlags + " --out " + dir + "/gltf");
  ASSERT_EQ(run.code, 0) << run.err;
  const json n = ReadJson(dir + "/neural/results.json")["pooled"]["metrics"];
  const json g = ReadJson(dir + "/gltf/results.json")["pooled"]["metrics"];
  int compared = 0;
  for (const auto& [name, metric] : g.items()) {
    if (!metric["value"].is_number()) continue;
    ASSERT_TRUE(n.contains(name)) << name;
    const double a = metric["value"].get<double>(), b = n[name]["value"].get<double>();
    EXPECT_NEAR(b, a, 1e-4 * std::max(1.0, std::abs(a))) << name;
    ++compared;
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(g["mouth.mse_px2"]["value"].get<double>(), 0.1);
}

// train-landmarks renders given codes for a neural avatar (--expressions);
// the model, saved as NAME.kazemi.dat beside the descriptor, is the one
// score uses by default, without a warning.
TEST(NeuralAvatarCli, TrainLandmarksOnGivenCodesMakesTheAvatarsDefaultModel) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("neural_train");
  ASSERT_TRUE(WriteNeuralAvatar(dir));
  const std::string avatar = dir + "/jaw.neural.json";
  const std::string model = dir + "/jaw.neural.kazemi.dat";
  const std::string tiny = " --cascades 1 --trees 4 --shape-modes 4 --quiet --out " + model;
  const std::string score = "score --avatar " + avatar + " --gt " + dir + "/gt2.npy --pred " + dir +
                            "/pred2.npy --detector image --frames 50:54 --bootstrap 0 --no-cache";
  // Before: the installed model is refused, naming where to put one.
  test::CliRun run = test::RunCli(score + " --out " + dir + "/refused");
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.err.find("--expressions CODES.npy --out " + model), std::string::npos) << run.err;
  run = test::RunCli("train-landmarks --avatars " + avatar + tiny);
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.err.find("pass --expressions"), std::string::npos) << run.err;
  run = test::RunCli("train-landmarks --avatars " + avatar + " --expressions " + dir +
                     "/gt2.npy --frames-per-avatar 100000" + tiny);
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.err.find("gt2.npy has only "), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(model));
  run = test::RunCli("train-landmarks --avatars " + avatar + " --expressions " + dir +
                     "/gt2.npy --frames-per-avatar 30" + tiny);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("rows of " + dir + "/gt2.npy"), std::string::npos) << run.err;
  const json p = ReadJson(model + ".json");
  EXPECT_EQ(p["avatars"][0]["name"], avatar);
  EXPECT_NE(p["recipe"].get<std::string>().find("--expressions " + dir + "/gt2.npy"),
            std::string::npos)
      << p["recipe"];
  run = test::RunCli(score + " --out " + dir + "/by_default");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  run = test::RunCli(score + " --landmark-model " + model + " --out " + dir + "/named");
  ASSERT_EQ(run.code, 0) << run.err;
  const json a = ReadJson(dir + "/by_default/results.json")["settings"];
  const json b = ReadJson(dir + "/named/results.json")["settings"];
  EXPECT_EQ(a["landmark_model_hash"], b["landmark_model_hash"]);
}

// Batches are cut from the window's start, so shards group frames otherwise
// than the whole run does: the bytes must not change (rows are decoded
// independently), nor with the thread count.
TEST(NeuralAvatarCli, ThreadsAndShardsGiveTheSameBytes) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("neural_shards");
  ASSERT_TRUE(WriteNeuralAvatar(dir));
  const std::string base = "score --avatar " + dir + "/jaw.neural.json --gt " + dir +
                           "/gt2.npy --pred " + dir + "/pred2.npy --detector image" +
                           " --landmark-model " + std::string(AE_ASSET_DIR) +
                           "/landmarks/kazemi100.dat --bootstrap 0 --no-cache";
  for (const std::string& run : {" --frames 50:70 --threads 1 --out " + dir + "/t1",
                                 " --frames 50:70 --threads 2 --out " + dir + "/t2",
                                 " --frames 50:61 --threads 2 --out " + dir + "/a",
                                 " --frames 61:70 --threads 2 --out " + dir + "/b"}) {
    const test::CliRun r = test::RunCli(base + run);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const test::CliRun m = test::RunCli("merge --out " + dir + "/ab " + dir + "/a/results.json " +
                                      dir + "/b/results.json");
  ASSERT_EQ(m.code, 0) << m.err;
  const std::string whole = test::ReadWholeFile(dir + "/t1/results.json");
  ASSERT_FALSE(whole.empty());
  EXPECT_EQ(test::ReadWholeFile(dir + "/t2/results.json"), whole);
  EXPECT_EQ(test::ReadWholeFile(dir + "/ab/results.json"), whole);
}

TEST(NeuralAvatarCli, ABadSequenceOrDescriptorIsOneLineAndNoOutput) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("neural_errors");
  ASSERT_TRUE(WriteNeuralAvatar(dir));
  test::CliRun run =
      test::RunCli("score --avatar " + dir + "/jaw.neural.json --gt " + dir + "/gt2.npy --pred " +
                   dir + "/gt52.npy --detector oracle" + kFlags + " --out " + dir + "/r");
  EXPECT_NE(run.code, 0);
  EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("gt52.npy"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r"));
  std::ofstream(dir + "/bad.neural.json") << "{\"schema\": \"avatar-eval/neural-avatar\", "
                                             "\"version\": 1, \"template\": \"missing.glb\"}";
  run = test::RunCli("info --avatar " + dir + "/bad.neural.json");
  EXPECT_NE(run.code, 0);
  EXPECT_EQ(test::CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("bad.neural.json: "), std::string::npos) << run.err;
}

}  // namespace
}  // namespace ae
