// Neural avatars (decoder/neural/): ONNX decoders written by python3-onnx
// (tests/decoder/write_onnx_decoders.py) on the built-in amara template.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/neural/neural_model.h"
#include "decoder/npy.h"
#include "render/renderer.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kAmara = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";

bool HavePythonOnnx() {
  static const bool have =
      std::system("/usr/bin/python3 -c 'import numpy, onnx' >/dev/null 2>&1") == 0;
  return have;
}

LoadOptions Geometry() {
  LoadOptions o;
  o.load_images = false;
  o.load_texture_basis = false;
  return o;
}

// The toy decoders for amara's vertex count with 2 coefficients, written
// once per test binary (into a private folder, then renamed: ctest runs
// the cases as parallel processes). Empty when python3-onnx is missing.
std::string ToyDir() {
  if (!HavePythonOnnx()) return "";
  const std::string dir = ae::test::TmpRoot() + "/onnx_toy";
  if (fs::exists(dir)) return dir;
  const std::string tmp = dir + ".tmp." + std::to_string(::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const int v = LoadAvatar(kAmara, Geometry()).vertex_count();
  const std::string cmd = "/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                          "/tests/decoder/write_onnx_decoders.py toy " + tmp + " " +
                          std::to_string(v) + " 2";
  if (std::system(cmd.c_str()) != 0) return "";
  std::error_code ec;
  fs::rename(tmp, dir, ec);
  if (ec) fs::remove_all(tmp);
  return fs::exists(dir) ? dir : "";
}

#define AE_NEED_TOY(dir)                                                              \
  const std::string dir = ToyDir();                                                   \
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing"; \
  static_assert(true, "")

json Descriptor(const std::string& onnx, const std::string& kind = "offsets") {
  return {{"schema", "avatar-eval/neural-avatar"},
          {"version", 1},
          {"template", kAmara},
          {"decoder", onnx},
          {"batch", 3},
          {"inputs", {{"coefficients", {{"name", "code"}, {"count", 2}}}}},
          {"outputs", {{"vertices", {{"name", "verts"}, {"kind", kind}}}}}};
}

std::string Write(const std::string& dir, const std::string& name, const json& j) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << j.dump(1);
  return path;
}

std::string ErrorOf(const std::string& descriptor, const LoadOptions& o = Geometry()) {
  try {
    const Avatar a = LoadAvatar(descriptor, o);
    const Decoder d(a);
    std::vector<float> codes = {0.1f, 0.2f, -1e6f, 0.0f};
    std::vector<Frame> frames(2);
    d.DecodeBatch(codes.data(), 2, 2, frames.data(), "seq.npy", 10);
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  return "";
}

TEST(NeuralAvatar, OffsetsAreAddedToTheTemplate) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("offsets");
  const Avatar a = LoadAvatar(Write(dir, "a.json", Descriptor(toy + "/offsets.onnx")), Geometry());
  const Avatar base = LoadAvatar(kAmara, Geometry());
  EXPECT_EQ(a.coefficient_kind, CoefficientKind::kNeural);
  ASSERT_EQ(a.coefficient_count(), 2);
  EXPECT_EQ(a.coefficient_names[1], "code_1");
  EXPECT_TRUE(a.targets.empty());
  EXPECT_EQ(a.landmarks.size(), base.landmarks.size());
  const NpyArray w = ReadNpy(toy + "/w.npy");
  const Decoder d(a);
  const std::vector<float> code = {0.5f, -2.0f};
  const Frame f = d.Decode(code);
  ASSERT_EQ(f.positions.size(), base.positions.size());
  const size_t n3 = 3 * base.positions.size();
  double worst = 0;
  for (size_t v = 0; v < base.positions.size(); ++v)
    for (int k = 0; k < 3; ++k) {
      const double want =
          base.positions[v][k] + (0.5 * w.data[3 * v + k] - 2.0 * w.data[n3 + 3 * v + k]);
      worst = std::max(worst, std::abs(f.positions[v][k] - want));
    }
  EXPECT_LT(worst, 1e-6);
  // The zero code decodes to the template exactly, with its normals
  // area-weighted from the positions (no normals output).
  const Frame z = d.Decode(a.NeutralCoefficients());
  EXPECT_EQ(std::memcmp(z.positions.data(), base.positions.data(), n3 * sizeof(float)), 0);
  for (const glm::vec3& n : z.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

TEST(NeuralAvatar, BatchesGiveTheBytesOfSingleFramesAtAnyThreadCount) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("batches");
  const Avatar a = LoadAvatar(Write(dir, "a.json", Descriptor(toy + "/offsets.onnx")), Geometry());
  const Decoder d(a);
  EXPECT_EQ(d.preferred_batch(), 3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-3, 3);
  const int n = 7;
  std::vector<float> codes(2 * n);
  for (float& c : codes) c = u(rng);
  std::vector<Frame> single(n);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  for (int i = 0; i < n; ++i) d.Decode(codes.data() + 2 * i, 2, &single[i], "seq", i);
  for (int t : {1, 2}) {
    cv::setNumThreads(t);
    std::vector<Frame> batched(n);
    d.DecodeBatch(codes.data(), 2, n, batched.data(), "seq", 0);
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::memcmp(batched[i].positions.data(), single[i].positions.data(),
                            single[i].positions.size() * sizeof(glm::vec3)),
                0)
          << "threads " << t << " frame " << i;
      ASSERT_EQ(std::memcmp(batched[i].normals.data(), single[i].normals.data(),
                            single[i].normals.size() * sizeof(glm::vec3)),
                0);
    }
  }
  cv::setNumThreads(threads);
}

// A file that fixes the batch (4) decides it; a short batch is filled up
// with copies of its last row and gives the bytes of the free-batch model.
TEST(NeuralAvatar, ABatchTheFileFixesIsFilledUp) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("fixed4");
  const Avatar fixed =
      LoadAvatar(Write(dir, "a.json", Descriptor(toy + "/fixed4.onnx")), Geometry());
  const Avatar free =
      LoadAvatar(Write(dir, "b.json", Descriptor(toy + "/offsets.onnx")), Geometry());
  const Decoder df(fixed), dd(free);
  EXPECT_EQ(df.preferred_batch(), 4);
  const std::vector<float> codes = {0.5f,  1.0f,  -1.0f, 2.0f,  3.0f,
                                    -0.5f, 0.25f, 0.75f, -2.0f, 1.5f};
  std::vector<Frame> a(5), b(5);
  df.DecodeBatch(codes.data(), 2, 5, a.data(), "seq", 0);
  dd.DecodeBatch(codes.data(), 2, 5, b.data(), "seq", 0);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(std::memcmp(a[i].positions.data(), b[i].positions.data(),
                          a[i].positions.size() * sizeof(glm::vec3)),
              0)
        << i;
}

TEST(NeuralAvatar, PositionsInAnotherUnitAndFrame) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("unit_frame");
  json j = Descriptor(toy + "/offsets.onnx", "positions");
  // Decoder frame in mm, rotated 90 degrees about Y and moved 1 m along X.
  j["outputs"]["vertices"]["unit"] = "mm";
  j["outputs"]["vertices"]["matrix"] = {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1};
  const Avatar a = LoadAvatar(Write(dir, "a.json", j), Geometry());
  const NpyArray w = ReadNpy(toy + "/w.npy");
  const Frame f = Decoder(a).Decode(std::vector<float>{1.0f, 0.0f});
  for (size_t v = 0; v < 50; ++v) {
    const glm::dvec3 p(w.data[3 * v], w.data[3 * v + 1], w.data[3 * v + 2]);
    const glm::dvec3 want(1.0 + 0.001 * p.z, 0.001 * p.y, -0.001 * p.x);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.positions[v][k], want[k], 1e-6);
  }
}

TEST(NeuralAvatar, TextureOutputFillsItsRectangle) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("texture");
  json j = Descriptor(toy + "/textured.onnx");
  j["outputs"]["textures"] = {{{"name", "tex"},
                               {"texture", "amara_albedo"},
                               {"layout", "NCHW"},
                               {"range", {-1, 1}},
                               {"colorSpace", "srgb"},
                               {"rect", {100, 200, 8, 4}}}};
  LoadOptions o;
  o.load_texture_basis = false;
  const Avatar a = LoadAvatar(Write(dir, "a.json", j), o);
  const Frame f = Decoder(a).Decode(std::vector<float>{1.0f, 0.0f});
  ASSERT_EQ(f.textures.size(), 1u);
  const Texture& t = f.textures[0];
  const Texture& base = a.textures[0];
  ASSERT_EQ(t.width, base.width);
  // 0.25 in [-1, 1] is 0.625 sRGB-encoded.
  const float s = 0.625f;
  const float want = std::pow((s + 0.055f) / 1.055f, 2.4f);
  const size_t ch = static_cast<size_t>(t.channels);
  for (int y = 0; y < base.height; y += 1)
    for (int x : {99, 100, 107, 108}) {
      const size_t i = (static_cast<size_t>(y) * t.width + x) * ch;
      const bool inside = x >= 100 && x < 108 && y >= 200 && y < 204;
      for (int c = 0; c < 3; ++c) {
        if (inside)
          ASSERT_NEAR(t.data[i + c], want, 1e-6) << x << "," << y;
        else
          ASSERT_EQ(t.data[i + c], base.data[i + c]) << x << "," << y;
      }
    }
}

TEST(NeuralAvatar, ListedVerticesAndATextureDelta) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("listed");
  const std::vector<int64_t> idx = {7, 100, 84000};
  WriteNpyI64(dir + "/idx.npy", {3}, idx.data());
  json j = Descriptor(toy + "/listed.onnx");
  j["outputs"]["vertices"]["indices"] = "idx.npy";
  j["outputs"]["textures"] = {{{"name", "tex"},
                               {"texture", 0},
                               {"layout", "NCHW"},
                               {"kind", "delta"},
                               {"rect", {100, 200, 8, 4}}}};
  LoadOptions o;
  o.load_texture_basis = false;
  const Avatar a = LoadAvatar(Write(dir, "a.json", j), o);
  const NpyArray w = ReadNpy(toy + "/w.npy");
  const size_t n3 = w.data.size() / 2;
  const Frame f = Decoder(a).Decode(std::vector<float>{2.0f, 1.0f});
  const Avatar base = LoadAvatar(kAmara, o);
  for (size_t v = 0; v < base.positions.size(); ++v) {
    const auto it = std::find(idx.begin(), idx.end(), static_cast<int64_t>(v));
    if (it == idx.end()) {
      ASSERT_EQ(f.positions[v], base.positions[v]) << v;
      continue;
    }
    const size_t j3 = 3 * static_cast<size_t>(it - idx.begin());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(f.positions[v][k],
                  base.positions[v][k] + 2.0 * w.data[j3 + k] + 1.0 * w.data[n3 + j3 + k], 1e-6);
  }
  // Delta 0.5 added to the template texel, clamped to 1.
  const Texture& t = f.textures[0];
  const size_t ch = static_cast<size_t>(t.channels);
  for (int y : {199, 200, 203, 204})
    for (int x : {99, 100, 107, 108}) {
      const size_t i = (static_cast<size_t>(y) * t.width + x) * ch;
      const bool inside = x >= 100 && x < 108 && y >= 200 && y < 204;
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(t.data[i + c], inside ? std::min(1.0f, base.textures[0].data[i + c] + 0.5f)
                                        : base.textures[0].data[i + c]);
    }
  // Three indices but a listed index out of range, or twice.
  const std::vector<int64_t> bad = {7, 7, 9};
  WriteNpyI64(dir + "/bad.npy", {3}, bad.data());
  j["outputs"]["vertices"]["indices"] = "bad.npy";
  EXPECT_NE(ErrorOf(Write(dir, "b.json", j), o)
                .find("bad.npy: outputs.vertices.indices[1] = 7: "
                      "listed twice"),
            std::string::npos);
  j["outputs"]["vertices"]["indices"] = "idx.npy";
  j["outputs"]["textures"][0]["colorSpace"] = "srgb";
  EXPECT_NE(ErrorOf(Write(dir, "c.json", j), o).find("a delta texture is linear RGB"),
            std::string::npos);
}

// A decoder PyTorch exported (tests/data/neural/make_torch_decoder.py: Gemm
// with transB, LeakyRelu, ConvTranspose, bilinear upsampling, dynamic batch)
// gives what PyTorch computed for the same codes.
TEST(NeuralAvatar, APyTorchExportGivesWhatPyTorchComputed) {
  const std::string data = std::string(AE_TEST_DATA_DIR) + "/neural";
  const std::string dir = test::FreshTmpDir("torch_export");
  std::vector<int64_t> idx;
  for (int i = 0; i < 8; ++i) idx.push_back(1000 * i + 3);
  WriteNpyI64(dir + "/idx.npy", {8}, idx.data());
  const json j = {
      {"schema", "avatar-eval/neural-avatar"},
      {"version", 1},
      {"template", kAmara},
      {"decoder", data + "/torch_decoder.onnx"},
      {"batch", 2},
      {"inputs", {{"coefficients", {{"name", "code"}, {"count", 16}}}}},
      {"outputs",
       {{"vertices", {{"name", "offsets"}, {"kind", "offsets"}, {"indices", "idx.npy"}}},
        {"textures",
         {{{"name", "texture"},
           {"texture", 0},
           {"layout", "NCHW"},
           {"kind", "delta"},
           {"rect", {300, 400, 16, 16}}}}}}}};
  LoadOptions o;
  o.load_texture_basis = false;
  const Avatar a = LoadAvatar(Write(dir, "torch.json", j), o);
  const NpyArray codes = ReadNpy(data + "/torch_decoder.codes.npy");
  const NpyArray offsets = ReadNpy(data + "/torch_decoder.offsets.npy");
  const NpyArray texture = ReadNpy(data + "/torch_decoder.texture.npy");
  ASSERT_EQ(codes.shape, (std::vector<size_t>{3, 16}));
  std::vector<Frame> frames(3);
  Decoder(a).DecodeBatch(codes.data.data(), 16, 3, frames.data(), "codes", 0);
  const Texture& base = a.textures[0];
  const size_t ch = static_cast<size_t>(base.channels);
  int compared = 0;
  for (int f = 0; f < 3; ++f) {
    for (int k = 0; k < 8; ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(frames[f].positions[idx[k]][c] - a.positions[idx[k]][c],
                    offsets.data[(f * 8 + k) * 3 + c], 1e-7);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
          const size_t t = ((static_cast<size_t>(400 + y)) * base.width + 300 + x) * ch + c;
          const float want = base.data[t] + texture.data[((f * 3 + c) * 16 + y) * 16 + x];
          if (want <= 0.0f || want >= 1.0f) continue;  // clamped
          EXPECT_NEAR(frames[f].textures[0].data[t], want, 1e-6);
          ++compared;
        }
  }
  EXPECT_GT(compared, 2000);
}

// The view direction (DAMs' view-dependent texture input) is the unit vector
// from the template's bounding-box centre to the camera, in the decoder's
// frame; the neutral code is the descriptor's.
TEST(NeuralAvatar, ViewDirectionAndNeutralCode) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("view");
  json j = Descriptor(toy + "/view.onnx");
  j["inputs"]["viewDirection"] = {{"name", "view"}};
  j["neutral"] = {0.25, -0.5};
  const Avatar a = LoadAvatar(Write(dir, "a.json", j), Geometry());
  EXPECT_EQ(a.NeutralCoefficients(), (std::vector<float>{0.25f, -0.5f}));
  ASSERT_TRUE(a.camera.has_value());
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : a.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const glm::dvec3 want =
      glm::normalize(glm::dvec3(a.camera->camera_to_world[3]) - 0.5 * (lo + hi));
  const Frame f = Decoder(a).Decode(std::vector<float>{0.0f, 0.0f});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.positions[0][k] - a.positions[0][k], want[k], 1e-6);
  EXPECT_GT(want.z, 0.9);  // the camera is in front of the face
  // In a decoder frame rotated 90 degrees about Y the same direction reads
  // (-z, y, x).
  j["outputs"]["vertices"]["matrix"] = {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  const Avatar b = LoadAvatar(Write(dir, "b.json", j), Geometry());
  const Frame g = Decoder(b).Decode(std::vector<float>{0.0f, 0.0f});
  // vertex 0's offset is the decoder-frame view mapped back to the world.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(g.positions[0][k] - b.positions[0][k], want[k], 1e-6);
}

TEST(NeuralAvatar, AnOutputOfTheWrongShapeIsNamedAtLoad) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("short");
  const std::string e = ErrorOf(Write(dir, "a.json", Descriptor(toy + "/short.onnx")));
  EXPECT_NE(e.find("short.onnx: output \"verts\""), std::string::npos) << e;
  EXPECT_NE(e.find("has shape (2, 252702)"), std::string::npos) << e;
  EXPECT_NE(e.find("expected (2, 252705)"), std::string::npos) << e;
}

TEST(NeuralAvatar, ANonFiniteOutputNamesTheFrameAndTheTensor) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("nan");
  const std::string e = ErrorOf(Write(dir, "a.json", Descriptor(toy + "/nan.onnx")));
  EXPECT_NE(e.find("seq.npy: frame 11: "), std::string::npos) << e;
  EXPECT_NE(e.find("nan.onnx: output \"verts\" element "), std::string::npos) << e;
  EXPECT_NE(e.find("(not finite)"), std::string::npos) << e;
}

TEST(NeuralAvatar, AModelThatRunsOnlyOneFrameAtATimeIsRefusedAtLoad) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("one_row");
  const std::string e = ErrorOf(Write(dir, "a.json", Descriptor(toy + "/batch_one.onnx")));
  EXPECT_NE(e.find("batch_one.onnx: the network runs on one frame but not on 2 (OpenCV 4.6 does "
                   "not broadcast"),
            std::string::npos)
      << e;
  json j = Descriptor(toy + "/batch_one.onnx");
  j["batch"] = 1;
  EXPECT_EQ(ErrorOf(Write(dir, "b.json", j)), "");
}

TEST(NeuralAvatar, WeightsInAnExternalDataFileAreRefusedWithTheFix) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("external");
  const std::string e = ErrorOf(Write(dir, "a.json", Descriptor(toy + "/external.onnx")));
  EXPECT_NE(e.find("external.onnx: initializer w (external.onnx.data) and 0 more keep their "
                   "weights in external files"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("save_as_external_data=False"), std::string::npos) << e;
}

TEST(NeuralAvatar, AnOperatorOpenCvCannotImportIsNamed) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("unsupported");
  const std::string e = ErrorOf(Write(dir, "a.json", Descriptor(toy + "/unsupported.onnx")));
  EXPECT_NE(e.find("unsupported.onnx: OpenCV"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot import operator Hardmax"), std::string::npos) << e;
}

TEST(NeuralAvatar, DescriptorErrorsNameTheFieldAndValue) {
  AE_NEED_TOY(toy);
  const std::string dir = test::FreshTmpDir("descriptor_errors");
  const std::string onnx = toy + "/offsets.onnx";
  json j = Descriptor(onnx);
  j["outputs"]["vertices"]["name"] = "v";
  EXPECT_NE(ErrorOf(Write(dir, "a.json", j))
                .find("a.json: outputs.vertices.name = \"v\": the decoder offsets.onnx has no "
                      "output \"v\" (outputs: verts)"),
            std::string::npos);
  j = Descriptor(onnx);
  j["inputs"]["coefficients"]["count"] = 3;
  EXPECT_NE(ErrorOf(Write(dir, "b.json", j))
                .find("b.json: inputs.coefficients.count = 3: the decoder's input \"code\" has "
                      "shape (N, 2)"),
            std::string::npos);
  j = Descriptor(onnx);
  j["outputs"]["vertices"]["unit"] = "inch";
  EXPECT_NE(ErrorOf(Write(dir, "c.json", j))
                .find("c.json: outputs.vertices.unit = \"inch\": expected \"m\", \"cm\" or \"mm\""),
            std::string::npos);
  j = Descriptor(onnx);
  j["decoder"] = dir + "/missing.onnx";
  EXPECT_NE(ErrorOf(Write(dir, "d.json", j)).find("d.json: decoder = "), std::string::npos);
  j = Descriptor(onnx);
  j["inputs"]["viewDirection"] = {{"name", "view"}};
  EXPECT_NE(ErrorOf(Write(dir, "e.json", j))
                .find("e.json: inputs.viewDirection.name = \"view\": the decoder offsets.onnx has "
                      "no input \"view\" (inputs: code)"),
            std::string::npos);
  j = Descriptor(onnx);
  j["outputs"]["textures"] = {{{"name", "verts"}, {"texture", "nope.png"}}};
  EXPECT_NE(ErrorOf(Write(dir, "f.json", j))
                .find("f.json: outputs.textures[0].texture = \"nope.png\": the template"),
            std::string::npos);
  std::ofstream(dir + "/g.json") << "{\"schema\": ";
  EXPECT_NE(ErrorOf(dir + "/g.json").find("g.json: JSON parse error"), std::string::npos);
}

// The bar of issue 13: an ONNX decoder that is exactly amara's linear model
// (morph targets and texture basis, lip contact after it as the glTF decoder
// does) gives the glTF decoder's vertices to 1e-5 m and renders within
// PSNR 50 dB.
TEST(NeuralAvatar, AnOnnxCopyOfTheLinearModelMatchesTheGltfDecoder) {
  if (!HavePythonOnnx()) GTEST_SKIP() << "/usr/bin/python3 with numpy and onnx is missing";
  const std::string dir = test::FreshTmpDir("linear");
  const Avatar gltf = LoadAvatar(kAmara);
  const size_t V = gltf.positions.size(), C = gltf.targets.size();
  std::vector<float> x0(3 * V), n0(3 * V), dpos(C * 3 * V, 0.0f), dnrm(C * 3 * V, 0.0f);
  for (size_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) {
      x0[3 * v + k] = gltf.positions[v][k];
      n0[3 * v + k] = gltf.normals[v][k];
    }
  for (size_t c = 0; c < C; ++c) {
    const MorphTarget& t = gltf.targets[c];
    for (size_t i = 0; i < t.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        dpos[c * 3 * V + 3 * t.vertices[i] + k] = t.d_position[i][k];
        if (!t.d_normal.empty()) dnrm[c * 3 * V + 3 * t.vertices[i] + k] = t.d_normal[i][k];
      }
  }
  WriteNpy(dir + "/x0.npy", {3 * V}, x0.data());
  WriteNpy(dir + "/n0.npy", {3 * V}, n0.data());
  WriteNpy(dir + "/dpos.npy", {C, 3 * V}, dpos.data());
  WriteNpy(dir + "/dnrm.npy", {C, 3 * V}, dnrm.data());
  // The texture basis: every layer on texture 0, padded into their union.
  int X0 = 1 << 30, Y0 = 1 << 30, X1 = 0, Y1 = 0;
  for (const auto& l : gltf.texture_basis) {
    ASSERT_EQ(l.texture, 0);
    X0 = std::min(X0, l.x0);
    Y0 = std::min(Y0, l.y0);
    X1 = std::max(X1, l.x0 + l.width);
    Y1 = std::max(Y1, l.y0 + l.height);
  }
  ASSERT_GT(X1, X0);
  const Texture& tex = gltf.textures[0];
  const int W = X1 - X0, H = Y1 - Y0;
  std::vector<float> tex0(static_cast<size_t>(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        tex0[(static_cast<size_t>(y) * W + x) * 3 + c] =
            tex.data[(static_cast<size_t>(y + Y0) * tex.width + x + X0) * tex.channels + c];
  WriteNpy(dir + "/tex0.npy", {static_cast<size_t>(H), static_cast<size_t>(W), 3}, tex0.data());
  json layers = json::array();
  for (size_t i = 0; i < gltf.texture_basis.size(); ++i) {
    const auto& l = gltf.texture_basis[i];
    const std::string file = "layer" + std::to_string(i) + ".npy";
    WriteNpy(dir + "/" + file, {static_cast<size_t>(l.height), static_cast<size_t>(l.width), 3},
             l.delta.data());
    layers.push_back({{"coefficient", l.coefficient},
                      {"x0", l.x0},
                      {"y0", l.y0},
                      {"width", l.width},
                      {"height", l.height},
                      {"file", file}});
  }
  std::ofstream(dir + "/tex.json") << json{{"union", {X0, Y0, W, H}}, {"layers", layers}}.dump();
  ASSERT_EQ(std::system(("/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                         "/tests/decoder/write_onnx_decoders.py linear " + dir)
                            .c_str()),
            0);
  json j = {
      {"schema", "avatar-eval/neural-avatar"},
      {"version", 1},
      {"template", kAmara},
      {"decoder", "linear.onnx"},
      {"batch", 4},
      {"lipContact", true},
      {"inputs", {{"coefficients", {{"name", "code"}, {"count", C}}}}},
      {"outputs",
       {{"vertices", {{"name", "verts"}, {"kind", "positions"}}},
        {"normals", {{"name", "nrm"}}},
        {"textures",
         {{{"name", "tex"}, {"texture", 0}, {"layout", "NHWC"}, {"rect", {X0, Y0, W, H}}}}}}}};
  const Avatar neural = LoadAvatar(Write(dir, "linear.neural.json", j));
  ASSERT_EQ(neural.coefficient_count(), static_cast<int>(C));

  // Codes: neutral, single channels, a viseme mix, random combinations.
  std::vector<std::vector<float>> codes(6, std::vector<float>(C, 0.0f));
  codes[1][gltf.coefficient_index("jawOpen")] = 1.0f;
  codes[2][gltf.coefficient_index("mouthSmileLeft")] = 0.8f;
  codes[2][gltf.coefficient_index("eyeBlinkLeft")] = 1.0f;
  codes[2][gltf.coefficient_index("browInnerUp")] = 0.6f;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  for (int i = 3; i < 6; ++i)
    for (float& w : codes[i]) w = u(rng);
  const Decoder lin(gltf), net(neural);
  // All six in batches of 4 (Slice, Pad and broadcast Add over N > 1) give
  // the bytes of one frame at a time.
  std::vector<float> rows;
  for (const auto& c : codes) rows.insert(rows.end(), c.begin(), c.end());
  std::vector<Frame> batched(codes.size());
  net.DecodeBatch(rows.data(), C, static_cast<int>(codes.size()), batched.data(), "codes", 0);
  RenderOptions ro;
  Renderer r_lin(gltf, ro), r_net(neural, ro);
  Image a, b;
  for (size_t i = 0; i < codes.size(); ++i) {
    const Frame fl = lin.Decode(codes[i]);
    const Frame fn = net.Decode(codes[i]);
    ASSERT_EQ(std::memcmp(fn.positions.data(), batched[i].positions.data(), V * sizeof(glm::vec3)),
              0);
    ASSERT_EQ(std::memcmp(fn.textures[0].data.data(), batched[i].textures[0].data.data(),
                          fn.textures[0].data.size() * sizeof(float)),
              0);
    double worst = 0;
    for (size_t v = 0; v < V; ++v)
      worst = std::max(worst, static_cast<double>(glm::length(fl.positions[v] - fn.positions[v])));
    EXPECT_LE(worst, 1e-5) << "code " << i;
    r_lin.Render(fl, &a);
    r_net.Render(fn, &b);
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    double se = 0;
    for (size_t k = 0; k < a.rgb.size(); ++k) {
      const double d =
          std::min(1.0f, std::max(0.0f, a.rgb[k])) - std::min(1.0f, std::max(0.0f, b.rgb[k]));
      se += d * d;
    }
    const double rmse = std::sqrt(se / a.rgb.size());
    const double psnr = rmse > 0 ? 20 * std::log10(1.0 / rmse) : 999;
    std::printf("code %zu: max vertex distance %.3g m, PSNR %.2f dB\n", i, worst, psnr);
    EXPECT_GE(psnr, 50.0) << "code " << i;
  }
}

}  // namespace
}  // namespace ae
