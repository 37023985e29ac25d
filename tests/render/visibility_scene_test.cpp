// VisibilityScene (the oracle's visibility in score) answers as
// Renderer::Visible on the same frames, bit for bit, and the decoder's
// moving-vertex flags it relies on are true: an unflagged vertex decodes to
// its rest position at any coefficients.
#include "render/visibility_scene.h"

#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "render/renderer.h"

namespace ae {
namespace {

// Coefficient rows to test on: every 25th frame of the avatar's demo GT
// (plausible motion), then random rows with every channel drawn
// independently from [0, 1] and, over-driven, from [-0.5, 1.5].
std::vector<std::vector<float>> TestRows(const std::string& name, const Avatar& a) {
  std::vector<std::vector<float>> rows;
  const NpyArray gt =
      ReadCoefficientSequence(std::string(AE_ASSET_DIR) + "/demo/gt/" + name + "_descriptive.npy");
  EXPECT_EQ(gt.cols(), static_cast<size_t>(a.coefficient_count()));
  for (size_t t = 0; t < gt.rows(); t += 25)
    rows.emplace_back(gt.data.begin() + t * gt.cols(), gt.data.begin() + (t + 1) * gt.cols());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), over(-0.5f, 1.5f);
  for (int i = 0; i < 40; ++i) {
    std::vector<float> w(a.coefficient_count());
    for (float& x : w) x = i % 2 ? over(rng) : unit(rng);
    rows.push_back(w);
  }
  return rows;
}

// Points to test: 2,000 random surface points of the frame's mesh, so that
// both visible and hidden ones (the back of the head, the mouth's inside)
// are asked about.
std::vector<glm::vec3> SurfacePoints(const Avatar& a, const Frame& f, std::mt19937* rng) {
  std::uniform_int_distribution<size_t> tri(0, a.indices.size() / 3 - 1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<glm::vec3> points;
  for (int i = 0; i < 2000; ++i) {
    const uint32_t* v = &a.indices[3 * tri(*rng)];
    float b1 = u(*rng), b2 = u(*rng);
    if (b1 + b2 > 1.0f) {
      b1 = 1.0f - b1;
      b2 = 1.0f - b2;
    }
    points.push_back((1.0f - b1 - b2) * f.positions[v[0]] + b1 * f.positions[v[1]] +
                     b2 * f.positions[v[2]]);
  }
  return points;
}

// A built-in avatar as the oracle loads it: geometry, no images.
Avatar GeometryOf(const std::string& name) {
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  return LoadAvatar(ResolveAvatar(name), lo);
}

TEST(VisibilityScene, AnswersAsTheRendererDoesOnEveryBuiltinAvatar) {
  for (const std::string& name : BuiltinAvatarNames()) {
    SCOPED_TRACE(name);
    const Avatar a = GeometryOf(name);
    RenderOptions o;
    o.threads = 1;
    o.aovs = false;
    Renderer renderer(a, o);
    const Decoder full(a);
    const Decoder positions(a, DecodeOutputs::kPositions);
    VisibilityScene scene(a, positions.MovingVertices(), o);
    std::printf("%s: %zu of %zu triangles can move\n", name.c_str(), scene.moving_triangles(),
                a.indices.size() / 3);
    EXPECT_GT(scene.moving_triangles(), 0u);
    EXPECT_LT(scene.moving_triangles(), a.indices.size() / 3);
    std::mt19937 rng(3);
    size_t rays = 0, visible = 0;
    Frame f, g;
    for (const std::vector<float>& w : TestRows(name, a)) {
      full.Decode(w.data(), w.size(), &f);
      positions.Decode(w.data(), w.size(), &g);
      ASSERT_EQ(std::memcmp(f.positions.data(), g.positions.data(),
                            f.positions.size() * sizeof(glm::vec3)),
                0);
      renderer.Update(f);
      scene.Update(g.positions);
      const std::vector<glm::vec3> points = SurfacePoints(a, f, &rng);
      const std::vector<uint8_t> want = renderer.Visible(points), got = scene.Visible(points);
      ASSERT_EQ(want, got);
      rays += points.size();
      for (uint8_t v : got) visible += v;
    }
    // Both answers occur often, so an equal answer is not a constant one.
    EXPECT_GT(visible, rays / 10);
    EXPECT_LT(visible, rays - rays / 10);
  }
}

TEST(VisibilityScene, UnflaggedVerticesDecodeToTheirRestPositions) {
  for (const std::string& name : BuiltinAvatarNames()) {
    SCOPED_TRACE(name);
    const Avatar a = GeometryOf(name);
    const Decoder d(a, DecodeOutputs::kPositions);
    const std::vector<uint8_t> moving = d.MovingVertices();
    ASSERT_EQ(moving.size(), a.positions.size());
    size_t still = 0, moved = 0;
    Frame f;
    for (const std::vector<float>& w : TestRows(name, a)) {
      d.Decode(w.data(), w.size(), &f);
      EXPECT_TRUE(f.normals.empty());
      for (size_t v = 0; v < moving.size(); ++v) {
        if (moving[v]) {
          moved += f.positions[v] != a.positions[v];
          continue;
        }
        ++still;
        ASSERT_EQ(std::memcmp(&f.positions[v], &a.positions[v], sizeof(glm::vec3)), 0)
            << "vertex " << v;
      }
    }
    EXPECT_GT(still, 0u);
    EXPECT_GT(moved, 0u);
  }
}

TEST(VisibilityScene, RefusesFlagsOfAnotherMesh) {
  const Avatar a = GeometryOf("amara");
  try {
    VisibilityScene scene(a, std::vector<uint8_t>(a.positions.size() - 1, 1), RenderOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("moving-vertex flags for 84235 vertices"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ae
