// Face finding, the facemark detector and its trainer.
#include "landmarks/detector.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/kazemi_trainer.h"
#include "landmarks/oracle.h"
#include "landmarks/srgb8.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Tmp(const std::string& name) {
  fs::create_directories(ae::test::TmpRoot());
  return ae::test::TmpRoot() + "/" + name;
}

Image Black(int w = 960, int h = 640) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgb.assign(im.pixel_count() * 3, 0.0f);
  return im;
}

// A few renders of a built-in avatar with their oracle landmarks.
struct Renders {
  std::vector<Image> images;
  std::vector<std::vector<float>> xy;
};

Renders RenderBuiltin(const std::string& name, int count) {
  const std::string path = std::string(AE_ASSET_DIR) + "/avatars/" + name + "/" + name + ".gltf";
  const Avatar avatar = LoadAvatar(path);
  const Decoder decoder(avatar);
  RenderOptions ro;
  Renderer renderer(avatar, ro);
  Renders r;
  for (int k = 0; k < count; ++k) {
    std::vector<float> w(avatar.coefficient_count(), 0.0f);
    const int jaw = avatar.coefficient_index("jawOpen");
    if (jaw >= 0) w[jaw] = 0.1f * k;
    const Frame f = decoder.Decode(w);
    Image im;
    renderer.Render(f, &im);
    std::vector<float> xy(2 * avatar.landmarks.size());
    std::vector<uint8_t> vis(avatar.landmarks.size());
    ProjectOracle(avatar, f, renderer.camera(), &im, OracleOptions{}, xy.data(), vis.data());
    r.images.push_back(std::move(im));
    r.xy.push_back(std::move(xy));
  }
  return r;
}

std::string TrainTiny(const Renders& r, const std::string& path, int threads, uint64_t seed = 5) {
  KazemiTrainOptions o;
  o.cascades = 2;
  o.trees = 3;
  o.depth = 3;
  o.oversampling = 2;
  o.pixels = 50;
  o.seed = seed;
  o.threads = threads;
  FaceFinder finder(FaceFinderOptions{});
  KazemiTrainer trainer(o, static_cast<int>(r.xy[0].size() / 2));
  for (size_t k = 0; k < r.images.size(); ++k) {
    FaceBox box;
    EXPECT_TRUE(finder.Find(r.images[k], &box));
    trainer.AddSample(r.images[k], box, r.xy[k].data());
  }
  trainer.Train(path);
  return HashFile(path);
}

TEST(Srgb8EncoderTest, MatchesTheExactEncoder) {
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  for (int k = 0; k <= 200000; ++k) {
    const float v = static_cast<float>(k) / 200000.0f;
    ASSERT_EQ(enc(v), LinearToSrgb8(v)) << v;
  }
  for (int c = 0; c < 256; ++c) {
    const float v = Srgb8ToLinear(static_cast<unsigned char>(c));
    EXPECT_EQ(enc(v), c);
    EXPECT_EQ(enc(std::nextafter(v, 0.0f)), LinearToSrgb8(std::nextafter(v, 0.0f)));
  }
  EXPECT_EQ(enc(-1.0f), 0);
  EXPECT_EQ(enc(7.0f), 255);
  EXPECT_EQ(enc(std::numeric_limits<float>::quiet_NaN()), 0);
}

TEST(FaceFinderTest, BlackImageHasNoFace) {
  FaceFinder finder(FaceFinderOptions{});
  FaceBox box;
  EXPECT_FALSE(finder.Find(Black(), &box));
}

TEST(FaceFinderTest, FindsTheBuiltinFaceAroundItsLandmarks) {
  const Renders r = RenderBuiltin("kenji", 1);
  FaceFinder finder(FaceFinderOptions{});
  FaceBox box;
  ASSERT_TRUE(finder.Find(r.images[0], &box));
  // The box covers the nose tip (landmark 60) and most of the face.
  const float nx = r.xy[0][2 * 60], ny = r.xy[0][2 * 60 + 1];
  EXPECT_GT(nx, box.x);
  EXPECT_LT(nx, box.x + box.width);
  EXPECT_GT(ny, box.y);
  EXPECT_LT(ny, box.y + box.height);
  EXPECT_GT(box.width, 200);
}

TEST(FaceFinderTest, BadOptionsAndFiles) {
  FaceFinderOptions o;
  o.downscale = 0;
  EXPECT_NE(o.Validate().find("face.downscale = 0"), std::string::npos);
  EXPECT_THROW(FaceFinder{o}, Error);
  o = FaceFinderOptions{};
  o.cascade = "/nonexistent.xml";
  EXPECT_THROW(FaceFinder{o}, Error);
}

TEST(KazemiTrainerTest, DeterministicAtAnyThreadCountAndLoadable) {
  const Renders r = RenderBuiltin("amara", 3);
  const std::string h1 = TrainTiny(r, Tmp("tiny1.dat"), 1);
  const std::string h2 = TrainTiny(r, Tmp("tiny2.dat"), 3);
  EXPECT_EQ(h1, h2);
  EXPECT_NE(TrainTiny(r, Tmp("tiny3.dat"), 1, 6), h1);  // the seed matters

  DetectorOptions d;
  d.model = Tmp("tiny1.dat");
  // A part model whose point count does not match its index list.
  d.parts = {PartModel{Tmp("tiny1.dat"), {1, 2, 3}}};
  EXPECT_THROW(LandmarkDetector{d}, Error);
  d.parts.clear();
  LandmarkDetector det(d);
  EXPECT_EQ(det.points(), 100);
  EXPECT_EQ(det.model_hash(), h1);
  std::vector<float> xy(200, -1.0f);
  FaceBox box;
  ASSERT_TRUE(det.Detect(r.images[0], xy.data(), &box));
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(std::isfinite(xy[2 * i]));
    // Even a 6-tree model lands in the face box region.
    EXPECT_GT(xy[2 * i], box.x - 0.2f * box.width);
    EXPECT_LT(xy[2 * i], box.x + 1.2f * box.width);
  }

  // The native evaluator runs the same model to the same points.
  DetectorOptions dn = d;
  dn.evaluator = "native";
  LandmarkDetector native(dn);
  for (const Image& im : r.images) {
    std::vector<float> a(200), b(200);
    ASSERT_TRUE(det.Detect(im, a.data()));
    ASSERT_TRUE(native.Detect(im, b.data()));
    for (int k = 0; k < 200; ++k) EXPECT_NEAR(a[k], b[k], 1e-3) << k;
  }

  // Missing face: false, and nothing written into the output.
  std::vector<float> untouched(200, -7.0f);
  EXPECT_FALSE(det.Detect(Black(), untouched.data()));
  EXPECT_FALSE(native.Detect(Black(), untouched.data()));
  for (float v : untouched) EXPECT_EQ(v, -7.0f);
}

TEST(PartBoxTest, SquareAroundThePartPoints) {
  // Points 1 and 2 span 100 x 40 px around (250, 420); point 0 is not in the part.
  const float xy[6] = {0, 0, 200, 400, 300, 440};
  FaceBox b;
  ASSERT_TRUE(PartBox(xy, {1, 2}, &b));
  EXPECT_EQ(b.width, 158);  // 1.5 * 100 + 8
  EXPECT_EQ(b.height, 158);
  EXPECT_EQ(b.x, 171);  // 250 - 79
  EXPECT_EQ(b.y, 341);  // 420 - 79
  EXPECT_FALSE(PartBox(xy, {}, &b));
  const float bad[2] = {std::numeric_limits<float>::quiet_NaN(), 1};
  EXPECT_FALSE(PartBox(bad, {0}, &b));
}

TEST(LandmarkDetectorTest, RejectsMissingAndForeignModels) {
  DetectorOptions d;
  EXPECT_NE(d.Validate().find("model"), std::string::npos);
  d.model = "/nonexistent/model.dat";
  try {
    LandmarkDetector det(d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
  const std::string junk = Tmp("junk.dat");
  std::ofstream(junk) << "this is not a model";
  d.model = junk;
  try {
    LandmarkDetector det(d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("junk.dat"), std::string::npos) << e.what();
  }
}

// Tracking (issue 14): an empty state is a Detect from scratch; a state
// from the previous frame fits the face model once in place; a state the
// face has moved away from is detected from scratch again.
TEST(LandmarkDetectorTest, TrackFitsInPlaceAndFindsAMovedFaceFromScratch) {
  const Renders r = RenderBuiltin("kenji", 2);
  DetectorOptions d;
  d.model = std::string(AE_ASSET_DIR) + "/landmarks/kazemi100.dat";
  LandmarkDetector det(d);
  const size_t n = 2 * static_cast<size_t>(det.points());
  std::vector<float> a(n), b(n), c(n);
  auto same = [](const std::vector<float>& x, const std::vector<float>& y) {
    return std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
  };
  FullImageSource first(r.images[0]), second(r.images[1]);
  ASSERT_TRUE(det.Detect(first, a.data()));
  TrackState state;
  ASSERT_TRUE(det.Track(first, &state, b.data()));
  EXPECT_FALSE(det.last_tracked());
  EXPECT_TRUE(same(a, b));
  EXPECT_EQ(state.face_xy, b);  // no part models: the face model's points

  ASSERT_TRUE(det.Detect(second, a.data()));
  const TrackState previous = state;
  ASSERT_TRUE(det.Track(second, &state, b.data()));
  EXPECT_TRUE(det.last_tracked());
  double sq = 0;
  for (size_t i = 0; i < n; ++i) sq += (a[i] - b[i]) * (a[i] - b[i]);
  EXPECT_LT(std::sqrt(sq / (n / 2)), 2.0) << "tracked and from-scratch fits agree";
  for (size_t i = 0; i < n; ++i) EXPECT_TRUE(std::isfinite(b[i]));

  // The face 150 px to the right of where the state says: not kept.
  TrackState moved = previous;
  for (size_t i = 0; i < n; i += 2) moved.face_xy[i] += 150.0f;
  ASSERT_TRUE(det.Track(second, &moved, c.data()));
  EXPECT_FALSE(det.last_tracked());
  EXPECT_TRUE(same(a, c));

  // No face found from scratch: the state is emptied.
  const Image black = Black();
  FullImageSource black_source(black);
  TrackState lost;
  EXPECT_FALSE(det.Track(black_source, &lost, c.data()));
  EXPECT_TRUE(lost.face_xy.empty());

  d.track_tolerance = 0.0f;
  EXPECT_NE(d.Validate().find("track_tolerance"), std::string::npos);
}

}  // namespace
}  // namespace ae
