// The scoring path's on-demand pixels (issue 14): the image detector's
// landmarks from pixels traced as it reads them (blocks and single pixels)
// are bit-identical to the same detector on the full render, at 1 and 4
// spp, on GT frames and on noisy predictions, found from scratch and
// tracked, while far fewer pixels are traced.
#include <gtest/gtest.h>

#include <cctype>
#include <cstring>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "landmarks/anchors.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "pipeline/scoring/on_demand_pixels.h"
#include "render/renderer.h"

namespace ae {
namespace {

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }

struct Case {
  const char* avatar;
  const char* sequence;  // GT or a prediction, under demo/
  int spp;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.avatar << " " << c.sequence << " " << c.spp << " spp";
}

class OnDemandTest : public ::testing::TestWithParam<Case> {};

// One case's avatar, detector and two renderers: `full` landmarks full
// renders, `lazy` the on-demand pixels; Step(t) runs both on frame t.
struct Rig {
  explicit Rig(const Case& c)
      : path(ResolveAvatar(c.avatar)),
        avatar(LoadAvatar(path)),
        scheme(ApplyAvatarLandmarks(path, {}, &avatar).scheme),
        method(MakeLandmarkMethod("image", "", false, scheme, path)),
        ro(Options(c.spp)),
        full_renderer(avatar, ro),
        lazy_renderer(avatar, ro),
        pixels(lazy_renderer),
        full(method),
        lazy(method),
        decoder(avatar),
        seq(ReadNpy(Demo(c.sequence))),
        L(scheme.size()),
        a(2 * L),
        b(2 * L),
        va(L),
        vb(L) {}
  static RenderOptions Options(int spp) {
    RenderOptions ro;
    ro.spp = spp;
    ro.threads = 1;
    ro.aovs = false;
    return ro;
  }
  // Frame t through both paths (tracked with the two states when given);
  // the found flags of the full and the lazy path.
  std::pair<bool, bool> Step(size_t t, TrackState* full_track = nullptr,
                             TrackState* lazy_track = nullptr) {
    decoder.Decode(seq.data.data() + t * seq.cols(), seq.cols(), &frame);
    full_renderer.Render(frame, &image);
    const bool fa =
        full.Run(avatar, frame, full_renderer, image, L, a.data(), va.data(), full_track);
    const bool fb = lazy.RunOnDemand(avatar, frame, pixels, L, b.data(), vb.data(), lazy_track);
    return {fa, fb};
  }
  bool SamePoints() const { return std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0; }
  double Traced() const {
    return static_cast<double>(pixels.pixels_traced()) / pixels.pixels_total();
  }

  const std::string path;
  Avatar avatar;
  const LandmarkScheme scheme;
  LandmarkMethod method;
  const RenderOptions ro;
  Renderer full_renderer, lazy_renderer;
  OnDemandPixels pixels;
  FrameLandmarker full, lazy;
  const Decoder decoder;
  const NpyArray seq;
  const int L;
  std::vector<float> a, b;
  std::vector<uint8_t> va, vb;
  Image image;
  Frame frame;
};

TEST_P(OnDemandTest, LandmarksAreBitIdenticalToTheFullRender) {
  const Case& c = GetParam();
  Rig r(c);
  double traced = 0;
  int frames = 0, found = 0;
  // Every 15th frame of a 1.5 s window: lips open, closed and in between.
  for (size_t t = 600; t < 750; t += 15, ++frames) {
    const auto [fa, fb] = r.Step(t);
    ASSERT_EQ(fa, fb) << "frame " << t;
    found += fa;
    EXPECT_TRUE(r.SamePoints()) << "frame " << t;
    EXPECT_EQ(r.va, r.vb) << "frame " << t;
    traced += r.Traced();
  }
  EXPECT_EQ(found, frames);
  // The face pass alone reads a quarter of the pixels; the fits add the face.
  EXPECT_GT(traced / frames, 0.25);
  EXPECT_LT(traced / frames, 0.6);
  std::printf("%s %s %d spp: %d frames, %.1f%% of the pixels traced\n", c.avatar, c.sequence, c.spp,
              frames, 100 * traced / frames);
}

// Consecutive frames, tracked as `score` tracks them (keyframes at multiples
// of 16): the same bytes as the same tracking on full renders, while a
// tracked frame traces a fraction of what a found-from-scratch one does.
TEST_P(OnDemandTest, TrackedLandmarksAreBitIdenticalToTheFullRender) {
  const Case& c = GetParam();
  Rig r(c);
  TrackState full_track, lazy_track;
  double traced_tracked = 0;
  int tracked = 0;
  for (size_t t = 604; t < 636; ++t) {
    if (IsKeyframe(static_cast<long>(t), 16)) full_track.Reset(), lazy_track.Reset();
    const auto [fa, fb] = r.Step(t, &full_track, &lazy_track);
    ASSERT_TRUE(fa && fb) << "frame " << t;
    ASSERT_EQ(r.full.last_tracked(), r.lazy.last_tracked()) << "frame " << t;
    EXPECT_TRUE(r.SamePoints()) << "frame " << t;
    ASSERT_EQ(full_track.face_xy, lazy_track.face_xy) << "frame " << t;
    if (r.lazy.last_tracked()) {
      ++tracked;
      traced_tracked += r.Traced();
    }
  }
  // 32 frames, keyframes 608 and 624 and the untracked first frame 604.
  EXPECT_GE(tracked, 27);
  EXPECT_LT(traced_tracked / tracked, 0.1);
  std::printf("%s %s %d spp: %d of 32 frames tracked, %.1f%% of the pixels traced on them\n",
              c.avatar, c.sequence, c.spp, tracked, 100 * traced_tracked / tracked);
}

// The source itself: after requests of single pixels, small rectangles and
// patches in any mix (traced as single pixels, or as whole blocks when a
// request reads several of a block's pixels), every requested pixel is the
// full render's, and nothing is traced twice into a stale value.
TEST(OnDemandPixels, EveryRequestedPixelIsTheFullRendersPixel) {
  const std::string path = ResolveAvatar("lukas");
  Avatar avatar = LoadAvatar(path);
  ApplyAvatarLandmarks(path, {}, &avatar);
  const Decoder decoder(avatar);
  const NpyArray seq = ReadNpy(Demo("gt/lukas_conversation.npy"));
  for (int spp : {1, 4}) {
    RenderOptions ro;
    ro.spp = spp;
    ro.threads = 1;
    ro.aovs = false;
    Renderer full_renderer(avatar, ro), lazy_renderer(avatar, ro);
    OnDemandPixels pixels(lazy_renderer);
    std::mt19937 rng(11);
    Image image;
    Frame frame;
    for (size_t t : {700, 701, 900}) {
      decoder.Decode(seq.data.data() + t * seq.cols(), seq.cols(), &frame);
      full_renderer.Render(frame, &image);
      pixels.Begin(frame);
      std::vector<PixelRect> asked;
      for (int request = 0; request < 12; ++request) {
        std::vector<PixelRect> rects;
        std::uniform_int_distribution<int> kind(0, 9), x(300, 660), y(150, 560), side(2, 40);
        for (int r = 0; r < 300; ++r) {
          const int k = kind(rng), x0 = x(rng), y0 = y(rng);
          const int s = k < 7 ? 1 : k < 9 ? 2 : side(rng);  // mostly single pixels
          rects.push_back({x0, y0, x0 + s, y0 + s});
        }
        // A cluster: several pixels of a few blocks in one request.
        for (int r = 0; r < 40; ++r)
          rects.push_back({480 + r % 8, 320 + r / 8, 481 + r % 8, 321 + r / 8});
        pixels.Need(rects.data(), rects.size());
        asked.insert(asked.end(), rects.begin(), rects.end());
      }
      size_t differing = 0, checked = 0;
      const Image& lazy = pixels.image();
      for (const PixelRect& r : asked)
        for (int py = r.y0; py < r.y1; ++py)
          for (int px = r.x0; px < r.x1; ++px, ++checked) {
            const size_t i = 3 * (static_cast<size_t>(py) * image.width + px);
            differing += std::memcmp(&lazy.rgb[i], &image.rgb[i], 3 * sizeof(float)) != 0;
          }
      EXPECT_EQ(differing, 0u) << spp << " spp, frame " << t << ", of " << checked;
      EXPECT_LT(pixels.pixels_traced(), pixels.pixels_total() / 2);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Demo, OnDemandTest,
    ::testing::Values(Case{"kenji", "gt/kenji_conversation.npy", 1},
                      Case{"amara", "predictions/noise_0.10/amara_descriptive.npy", 1},
                      Case{"lukas", "gt/lukas_descriptive.npy", 4},
                      Case{"kenji", "predictions/noise_0.10/kenji_descriptive.npy", 4}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string s = std::string(info.param.avatar) + "_" + info.param.sequence + "_" +
                      std::to_string(info.param.spp) + "spp";
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

}  // namespace
}  // namespace ae
