// CNN part models (landmarks/cnn_part.h): patch geometry and pixels, the
// model description, and the shipped mouth model run by OpenCV dnn.
#include "landmarks/cnn_part.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/oracle.h"
#include "landmarks/pixel_source.h"
#include "landmarks/srgb8.h"
#include "render/renderer.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Tmp(const std::string& name) {
  static const std::string dir = test::FreshTmpDir("cnn_part");
  return dir + "/" + name;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The shipped stages, in the order they run.
const std::string kCoarse = std::string(AE_ASSET_DIR) + "/landmarks/kazemi100.dat.mouth.cnn1.onnx";
const std::string kModel = std::string(AE_ASSET_DIR) + "/landmarks/kazemi100.dat.mouth.cnn2.onnx";

TEST(CnnPatch, CornerIsThePatchWhoseCentreIsNearestThePoint) {
  int x0 = 0, y0 = 0;
  ASSERT_TRUE(CnnPatchCorner(100.4f, 50.6f, 32, &x0, &y0));
  EXPECT_EQ(x0, 84);  // centre x0 + 16 = 100 = lround(100.4)
  EXPECT_EQ(y0, 35);  // 35 + 16 = 51 = lround(50.6)
  ASSERT_TRUE(CnnPatchCorner(-3.6f, 0.0f, 8, &x0, &y0));
  EXPECT_EQ(x0, -8);
  EXPECT_EQ(y0, -4);
  EXPECT_FALSE(CnnPatchCorner(std::nanf(""), 1.0f, 32, &x0, &y0));
  EXPECT_FALSE(CnnPatchCorner(1.0f, INFINITY, 32, &x0, &y0));
  EXPECT_FALSE(CnnPatchCorner(1e7f, 1.0f, 32, &x0, &y0));
}

TEST(CnnPatch, PixelsAreTheEncodedImageAndZeroOutside) {
  Image im;
  im.width = 7;
  im.height = 5;
  im.rgb.resize(im.pixel_count() * 3);
  for (size_t i = 0; i < im.rgb.size(); ++i) im.rgb[i] = static_cast<float>(i) / im.rgb.size();
  std::vector<uint8_t> out = {9};  // appended after what is there
  AppendCnnPatch(im, -2, 3, 4, 1, &out);
  ASSERT_EQ(out.size(), 1u + 4 * 4 * 3);
  EXPECT_EQ(out[0], 9);
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  for (int py = 0; py < 4; ++py)
    for (int px = 0; px < 4; ++px) {
      const int x = px - 2, y = py + 3;
      const uint8_t* o = &out[1 + (py * 4 + px) * 3];
      if (x < 0 || y >= im.height) {
        EXPECT_EQ(o[0] | o[1] | o[2], 0) << px << "," << py;
        continue;
      }
      const float* src = &im.rgb[(static_cast<size_t>(y) * im.width + x) * 3];
      EXPECT_EQ(o[0], enc(src[2]));  // BGR
      EXPECT_EQ(o[1], enc(src[1]));
      EXPECT_EQ(o[2], enc(src[0]));
    }
}

TEST(CnnPartInfo, ReadsAndRefusesWithTheField) {
  const std::string good = Tmp("cnn_good.json");
  Write(good, R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth", "points": 3,)"
              R"( "patchSize": 16, "passes": 2, "recipe": {}})");
  const CnnPartInfo info = ReadCnnPartInfo(good);
  EXPECT_EQ(info.region, "mouth");
  EXPECT_EQ(info.points, 3);
  EXPECT_EQ(info.patch_size, 16);
  EXPECT_EQ(info.passes, 2);

  auto error_of = [](const std::string& text) {
    const std::string p = Tmp("cnn_bad.json");
    Write(p, text);
    try {
      ReadCnnPartInfo(p);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(R"({"format": "x"})").find("format"), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "avatar-eval-cnn-part", "version": 2, "region": "m",)"
                     R"( "points": 3, "patchSize": 16, "passes": 1})")
                .find("version = 2"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "m",)"
                     R"( "points": 3, "patchSize": 15, "passes": 1})")
                .find("patchSize = 15: must be even"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "m",)"
                     R"( "patchSize": 16, "passes": 1})")
                .find("points: expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "m",)"
                     R"( "points": 3, "patchSize": 16, "passes": 1, "shapeHead": "s.onnx"})")
                .find("shapeHead.file: expected a string"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "m",)"
                     R"( "points": 3, "patchSize": 16, "passes": 1,)"
                     R"( "shapeHead": {"file": "../s.onnx"}})")
                .find("must be a file name beside the description"),
            std::string::npos);
  EXPECT_EQ(info.shape_head, "");  // none named
  try {
    ReadCnnPartInfo(Tmp("no_such.json"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
}

std::vector<int> MouthIndices(const Avatar& avatar) {
  std::vector<int> idx;
  for (size_t i = 0; i < avatar.landmarks.size(); ++i)
    if (avatar.landmarks[i].region == "mouth") idx.push_back(static_cast<int>(i));
  return idx;
}

TEST(CnnPartModel, ShippedModelRefinesTowardsTheOracleAndDoesNotDependOnThreads) {
  const std::string path = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";
  const Avatar avatar = LoadAvatar(path);
  const Decoder decoder(avatar);
  Renderer renderer(avatar, RenderOptions{});
  std::vector<float> w(avatar.coefficient_count(), 0.0f);
  w[avatar.coefficient_index("jawOpen")] = 0.4f;
  w[avatar.coefficient_index("mouthSmileLeft")] = 0.6f;
  const Frame f = decoder.Decode(w);
  Image im;
  renderer.Render(f, &im);
  std::vector<float> oracle(2 * avatar.landmarks.size());
  std::vector<uint8_t> vis(avatar.landmarks.size());
  ProjectOracle(avatar, f, renderer.camera(), &im, OracleOptions{}, oracle.data(), vis.data());
  const std::vector<int> mouth = MouthIndices(avatar);

  // Start 3 px off on every mouth point; the model moves them back.
  std::vector<float> start = oracle;
  for (size_t k = 0; k < mouth.size(); ++k) {
    start[2 * mouth[k]] += (k % 2 ? 3.0f : -3.0f);
    start[2 * mouth[k] + 1] += (k % 3 ? 2.0f : -2.0f);
  }
  auto rmse = [&](const std::vector<float>& xy) {
    double s = 0;
    for (int i : mouth)
      s += std::pow(xy[2 * i] - oracle[2 * i], 2) + std::pow(xy[2 * i + 1] - oracle[2 * i + 1], 2);
    return std::sqrt(s / mouth.size());
  };
  CnnPartModel coarse(kCoarse, mouth), model(kModel, mouth);
  EXPECT_EQ(coarse.info().scale, 1);
  EXPECT_EQ(model.info().region, "mouth");
  EXPECT_EQ(model.info().scale, 1);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<float> one = start;
  ASSERT_TRUE(coarse.Fit(im, one.data()));
  const double after_coarse = rmse(one);
  ASSERT_TRUE(model.Fit(im, one.data()));
  cv::setNumThreads(2);
  std::vector<float> two = start;
  ASSERT_TRUE(coarse.Fit(im, two.data()));
  ASSERT_TRUE(model.Fit(im, two.data()));
  cv::setNumThreads(threads);
  EXPECT_EQ(one, two);  // bit for bit
  // Each stage brings 3 px errors to under half. On one frame the fine stage
  // may move a point a fraction of a pixel either way (here 0.94 -> 0.97 px);
  // its gain over many frames is the bench's (landmarks/README.md).
  EXPECT_LT(after_coarse, 0.5 * rmse(start));
  EXPECT_LT(rmse(one), 0.5 * rmse(start))
      << rmse(start) << " -> " << after_coarse << " -> " << rmse(one);
  // Points outside the part are not touched.
  for (size_t i = 0; i < avatar.landmarks.size(); ++i) {
    if (avatar.landmarks[i].region == "mouth") continue;
    EXPECT_EQ(one[2 * i], start[2 * i]);
    EXPECT_EQ(one[2 * i + 1], start[2 * i + 1]);
  }
  // A non-finite point: nothing changes.
  std::vector<float> bad = start;
  bad[2 * mouth[3]] = std::nanf("");
  std::vector<float> bad_copy = bad;
  EXPECT_FALSE(model.Fit(im, bad.data()));
  for (size_t i = 0; i < bad.size(); ++i) {
    if (!std::isnan(bad_copy[i])) {
      EXPECT_EQ(bad[i], bad_copy[i]);
    }
  }
}

// A stage with a shape head (tests/data/cnn/make_shape_head.py: the training
// scripts' own exports of seeded weights): the point heads' offsets and the
// normalised points fed to the shape head, its output used, the points moved
// where PyTorch moves them, at 1 and 2 OpenCV threads.
TEST(CnnPartModel, ShapeHeadMovesThePointsAsPyTorchDoes) {
  const std::string model = std::string(AE_TEST_DATA_DIR) + "/cnn/tiny_k3.onnx";
  const nlohmann::json ref =
      nlohmann::json::parse(test::ReadWholeFile(model + ".json"))["testReference"];
  Image im;
  im.width = ref["width"].get<int>();
  im.height = ref["height"].get<int>();
  im.rgb.resize(im.pixel_count() * 3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        im.rgb[(static_cast<size_t>(y) * im.width + x) * 3 + c] =
            (7 * x + 3 * y + 5 * c) % 11 < 5 ? 1.0f : 0.0f;
  const std::vector<float> start = ref["points"].get<std::vector<float>>();
  const std::vector<float> want = ref["moved"].get<std::vector<float>>();
  ASSERT_EQ(start.size(), 6u);
  CnnPartModel m(model, {0, 1, 2});
  EXPECT_EQ(fs::path(m.info().shape_head).filename(), "tiny_k3.shape.onnx");
  const int threads = cv::getNumThreads();
  std::vector<std::vector<float>> got;
  for (int t : {1, 2}) {
    cv::setNumThreads(t);
    std::vector<float> xy = start;
    ASSERT_TRUE(m.Fit(im, xy.data()));
    got.push_back(xy);
  }
  cv::setNumThreads(threads);
  EXPECT_EQ(got[0], got[1]);  // bit for bit
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[0][i], want[i], 1e-4) << i;
  // Points that coincide have no shape: nothing moves.
  std::vector<float> same = {5.0f, 5.0f, 5.0f, 5.0f, 5.0f, 5.0f};
  EXPECT_FALSE(m.Fit(im, same.data()));
  EXPECT_EQ(same, std::vector<float>(6, 5.0f));
  // Without its shape head the stage moves them elsewhere (the head is used).
  const std::string dir = test::FreshTmpDir("cnn_shape");
  const std::string plain = dir + "/m.onnx";
  fs::copy_file(model, plain);
  Write(plain + ".json", R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth",)"
                         R"( "points": 3, "patchSize": 8, "passes": 1})");
  CnnPartModel heads_only(plain, {0, 1, 2});
  std::vector<float> xy = start;
  ASSERT_TRUE(heads_only.Fit(im, xy.data()));
  EXPECT_GT(std::fabs(xy[0] - want[0]) + std::fabs(xy[1] - want[1]), 1e-2);
  // A shape head named but missing: an I/O error naming it. The point model
  // given as the shape head: refused, naming the file.
  auto load_with_head = [&](const std::string& file, Error::Kind kind, const std::string& named) {
    Write(plain + ".json", R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth",)"
                           R"( "points": 3, "patchSize": 8, "passes": 1,)"
                           R"( "shapeHead": {"file": ")" +
                               file + R"("}})");
    try {
      CnnPartModel bad(plain, {0, 1, 2});
      ADD_FAILURE() << "shape head " << file << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  load_with_head("gone.onnx", Error::Kind::kIo, dir + "/gone.onnx");
  load_with_head("m.onnx", Error::Kind::kInput, plain);
}

// A coarse stage (scale 2, as a user's own stage may be; the shipped ones
// are both scale 1): each patch pixel is the mean of a 2x2 block of encoded
// bytes, the stage asks for exactly its 2P x 2P blocks, and it reads nothing
// else: pixels it did not ask for are garbage in the source's image and the
// points still move as on the full image.
TEST(CnnPartModel, CoarseStageReadsTheMeanOfTheBlocksItAsksFor) {
  Image im;
  im.width = 40;
  im.height = 30;
  im.rgb.resize(im.pixel_count() * 3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        im.rgb[(static_cast<size_t>(y) * im.width + x) * 3 + c] =
            static_cast<float>((7 * x + 3 * y + 5 * c) % 11) / 10.0f;
  std::vector<uint8_t> out;
  AppendCnnPatch(im, 3, 2, 4, 2, &out);  // the 8 x 8 block at (3, 2), shrunk to 4 x 4
  ASSERT_EQ(out.size(), 4u * 4 * 3);
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  for (int py = 0; py < 4; ++py)
    for (int px = 0; px < 4; ++px)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int x = 3 + 2 * px + dx, y = 2 + 2 * py + dy;
            sum += enc(im.rgb[(static_cast<size_t>(y) * im.width + x) * 3 + (2 - c)]);
          }
        EXPECT_LE(std::abs(4 * out[(py * 4 + px) * 3 + c] - sum), 2) << px << "," << py << "," << c;
      }

  const std::string dir = test::FreshTmpDir("cnn_coarse");
  const std::string model = dir + "/m.onnx";
  fs::copy_file(std::string(AE_TEST_DATA_DIR) + "/cnn/tiny_k3.onnx", model);
  Write(model + ".json", R"({"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth",)"
                         R"( "points": 3, "patchSize": 8, "scale": 2, "passes": 2})");
  CnnPartModel coarse(model, {0, 1, 2});
  EXPECT_EQ(coarse.info().scale, 2);
  const std::vector<float> start = {10.3f, 12.2f, 20.6f, 15.4f, 28.1f, 9.7f};
  std::vector<float> full = start;
  ASSERT_TRUE(coarse.Fit(im, full.data()));
  EXPECT_NE(full, start);

  // Serves only what was asked for; every other pixel reads as garbage.
  class AskedOnly final : public PixelSource {
   public:
    explicit AskedOnly(const Image& truth) : truth_(truth), image_(truth) {
      std::fill(image_.rgb.begin(), image_.rgb.end(), 0.77f);
    }
    const Image& image() const override { return image_; }
    void Need(const PixelRect* rects, size_t count) override {
      for (size_t i = 0; i < count; ++i) {
        const PixelRect& r = rects[i];
        sides.push_back(r.x1 - r.x0);
        sides.push_back(r.y1 - r.y0);
        for (int y = std::max(r.y0, 0); y < std::min(r.y1, image_.height); ++y)
          for (int x = std::max(r.x0, 0); x < std::min(r.x1, image_.width); ++x)
            for (int c = 0; c < 3; ++c) {
              const size_t j = (static_cast<size_t>(y) * image_.width + x) * 3 + c;
              image_.rgb[j] = truth_.rgb[j];
            }
      }
    }
    std::vector<int> sides;

   private:
    const Image& truth_;
    Image image_;
  };
  AskedOnly source(im);
  std::vector<float> lazy = start;
  ASSERT_TRUE(coarse.Fit(source, lazy.data()));
  EXPECT_EQ(lazy, full);  // bit for bit
  // 3 blocks of 16 x 16 per pass, 2 passes.
  EXPECT_EQ(source.sides, std::vector<int>(2 * 3 * 2, 16));
}

TEST(CnnPartModel, RefusesBrokenFilesWithTheirName) {
  const std::string dir = test::FreshTmpDir("cnn_broken");
  const std::string onnx = dir + "/m.mouth.cnn1.onnx";
  // A truncated network.
  const std::string bytes = test::ReadWholeFile(kModel);
  std::ofstream(onnx, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  fs::copy_file(kModel + ".json", onnx + ".json", fs::copy_options::overwrite_existing);
  std::vector<int> idx(32);
  for (int i = 0; i < 32; ++i) idx[i] = i;
  try {
    CnnPartModel m(onnx, idx);
    ADD_FAILURE() << "truncated model loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(onnx), std::string::npos) << e.what();
  }
  // The region's size differs from the description's.
  fs::copy_file(kModel, onnx, fs::copy_options::overwrite_existing);
  idx.pop_back();
  try {
    CnnPartModel m(onnx, idx);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("points = 32"), std::string::npos) << e.what();
  }
  // No description beside it.
  fs::remove(onnx + ".json");
  try {
    CnnPartModel m(onnx, idx);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
}

}  // namespace
}  // namespace ae
