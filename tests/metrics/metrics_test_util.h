// Shared fixtures for the metrics tests: a tiny hand-made avatar, a small
// landmark layout and synthetic sequence scores.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"
#include "metrics/frame_record.h"
#include "metrics/geometry.h"
#include "metrics/sequence_score.h"
#include "metrics/summary.h"

namespace ae::test {

// Positions are multiples of 1/1024 m, so the differences the tests make are
// exact in float and double.
constexpr float kStep = 1.0f / 1024.0f;

// Vertices 0-3: lips (triangles 0, 1); 4-7: skin (triangles 2, 3); 8-10:
// teeth (triangle 4). Anchors: eyes at y = 50 and 20 steps (mean 35), nose at
// y = 0 and 20 steps (lowest 0), so the upper face is the skin above y = 17.5
// steps: vertices 4, 5 (y = 50) and 6 (y = 20), not 7 (y = 10).
inline Avatar TinyAvatar() {
  Avatar a;
  a.source = "tiny.gltf";
  a.positions = {
      {0, 0, 0},
      {4 * kStep, 0, 0},
      {0, 0, 4 * kStep},
      {4 * kStep, 0, 4 * kStep},
      {0, 50 * kStep, 0},
      {8 * kStep, 50 * kStep, 0},
      {0, 20 * kStep, 0},
      {8 * kStep, 10 * kStep, 0},
      {0, -8 * kStep, 0},
      {2 * kStep, -8 * kStep, 0},
      {0, -8 * kStep, 2 * kStep},
  };
  a.indices = {0, 1, 2, 1, 3, 2, 4, 5, 6, 5, 7, 6, 8, 9, 10};
  Material skin, lips, teeth;
  skin.name = "skin";
  lips.name = "lips";
  teeth.name = "teeth";
  a.materials = {skin, lips, teeth};
  a.triangle_material = {1, 1, 0, 0, 2};
  a.triangle_object = {0, 0, 0, 0, 0};
  a.landmarks = {
      {2, {1, 0, 0}, "eyes", "eye_a"},   // vertex 4, y = 50 steps
      {2, {0, 0, 1}, "eyes", "eye_b"},   // vertex 6, y = 20 steps
      {0, {1, 0, 0}, "nose", "nose_a"},  // vertex 0, y = 0
      {2, {0, 0, 1}, "nose", "nose_b"},  // vertex 6, y = 20 steps
  };
  return a;
}

// The regions of TestRegions(), by index: the paper's, in PaperRegionsWithAll()
// order.
enum TestRegion : int { kEyebrows = 0, kEyes, kNose, kMouth, kJaw, kAll, kTestRegionCount };

// 10 landmarks: eyebrows {0, 1}, eyes {2, 3}, nose {4}, mouth {5, 6, 7, 8},
// jaw {9}, all; inner-lip pairs (5, 6) and (7, 8); the nose orients the
// opening.
inline LandmarkRegions TestRegions() {
  LandmarkRegions r;
  r.points = 10;
  r.names = PaperRegionsWithAll();
  r.indices = {{0, 1}, {2, 3}, {4}, {5, 6, 7, 8}, {9}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  r.inner_lip_pairs = {{5, 6}, {7, 8}};
  r.opening_reference = {4};
  return r;
}

// The same 10 landmarks in regions of a user's scheme: brow_l {0}, brow_r
// {1}, eyes {2, 3}, lips_outer {5, 7}, lips_inner {6, 8}, cheeks {4, 9}, all;
// the pairs as in TestRegions(), landmark 4 orients the opening.
inline LandmarkRegions CustomRegions() {
  LandmarkRegions r;
  r.points = 10;
  r.names = {"brow_l", "brow_r", "eyes", "lips_outer", "lips_inner", "cheeks", "all"};
  r.indices = {{0}, {1}, {2, 3}, {5, 7}, {6, 8}, {4, 9}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  r.inner_lip_pairs = {{5, 6}, {7, 8}};
  r.opening_reference = {4};
  return r;
}

// A frame's 10 points on a grid; lips closed (pairs coincide) or 10 px open.
struct TestFrame {
  std::vector<float> xy = std::vector<float>(20);
  std::vector<uint8_t> visibility = std::vector<uint8_t>(10, 1);
  bool found = true;
  LandmarkFrame view() const { return {xy.data(), visibility.data(), found}; }
};

inline TestFrame MakeFrame(bool closed, float dx = 0, float dy = 0) {
  TestFrame f;
  for (int i = 0; i < 10; ++i) {
    f.xy[2 * i] = 100.0f + 10.0f * i + dx;
    f.xy[2 * i + 1] = 200.0f + dy;
  }
  // The nose (4) sits 50 px above the mouth, centred between the two pairs,
  // so the opening direction is exactly +y.
  f.xy[2 * 4] = 160.0f + dx;
  f.xy[2 * 4 + 1] = 150.0f + dy;
  // Upper lip points 5, 7 sit 10 px (open) or 0 px (closed) above 6, 8.
  f.xy[2 * 6] = f.xy[2 * 5];
  f.xy[2 * 8] = f.xy[2 * 7];
  f.xy[2 * 6 + 1] = f.xy[2 * 5 + 1] + (closed ? 0.0f : 10.0f);
  f.xy[2 * 8 + 1] = f.xy[2 * 7 + 1] + (closed ? 0.0f : 10.0f);
  return f;
}

// Closure pattern of a synthetic sequence: closed in runs of 7 frames every
// 40 frames, starting at `phase`.
inline bool ClosedAt(long t, long phase) { return ((t + 40 - phase % 40) % 40) < 7; }

// A sequence scored end to end on the tiny avatar: the prediction's
// landmarks offset by ((1 + t % 3) dx, dy) px, its lips displaced in z by
// (1 + t % 2) lip_steps steps and its closures shifted by `closure_shift`
// frames; GT and prediction share the upper-face motion.
inline SequenceScore ScoredSequence(const std::string& id, long frames, float dx, float dy,
                                    float lip_steps, long closure_shift, bool closures = true) {
  const Avatar avatar = TinyAvatar();
  const GeometryRegions regions = SelectGeometryRegions(avatar);
  const LandmarkRegions lm = TestRegions();
  SequenceScore s;
  s.id = id;
  s.subject = "tiny";
  s.task = "test";
  s.begin = 0;
  s.end = frames;
  s.dynamics = UpperFaceDynamics(regions.upper_face);
  for (long t = 0; t < frames; ++t) {
    const bool gt_closed = closures && ClosedAt(t, 0);
    const bool pred_closed = closures && ClosedAt(t, closure_shift);
    const TestFrame g = MakeFrame(gt_closed);
    const TestFrame p = MakeFrame(pred_closed, dx * (1 + t % 3), dy);
    FrameRecord r;
    ScoreLandmarkFrame(lm, g.view(), p.view(), 2.0, &r);
    std::vector<glm::vec3> gt = avatar.positions, pred = avatar.positions;
    const float wave = static_cast<float>(t % 5) * kStep;
    for (uint32_t v : regions.upper_face) gt[v].z += wave;
    for (uint32_t v : regions.upper_face) pred[v].z += wave;
    for (uint32_t v : regions.lips) pred[v].z += lip_steps * kStep * static_cast<float>(1 + t % 2);
    ScoreGeometryFrame(regions, gt, pred, &r);
    s.dynamics.AddFrame(avatar.positions, gt, pred);
    s.frames.push_back(r);
  }
  return s;
}

inline uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Frames [begin, end) of a sequence of random records (no geometry meaning),
// for statistics tests. Each frame depends only on (seed, frame index), so
// shards of a range reproduce the frames of the whole range exactly.
inline SequenceScore RandomSequence(const std::string& id, long begin, long end, uint64_t seed,
                                    double offset = 0) {
  SequenceScore s;
  s.id = id;
  s.subject = "subject";
  s.begin = begin;
  s.end = end;
  const std::vector<uint32_t> upper = {0, 1, 2};
  s.dynamics = UpperFaceDynamics(upper);
  std::vector<glm::vec3> neutral(3, glm::vec3(0.0f)), gt = neutral, pred = neutral;
  for (long t = begin; t < end; ++t) {
    std::mt19937_64 rng(Mix(seed * 1000003u + static_cast<uint64_t>(t)));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    FrameRecord r;
    r.ResizeRegions(kTestRegionCount);
    for (int k = 0; k < kTestRegionCount; ++k) {
      const int n = k == kAll ? 10 : 2;
      r.count[k] = u(rng) < 0.02 ? n - 1 : n;
      r.excluded[k] = n - r.count[k];
      const double e = offset + 3.0 * u(rng);
      r.sq_px2[k] = r.count[k] * e * e;
      r.dist_px[k] = r.count[k] * e;
    }
    r.gt_closed = Mix(seed ^ static_cast<uint64_t>(t / 9)) % 3 == 0;
    r.pred_closed = Mix((seed + 1) ^ static_cast<uint64_t>((t + 2) / 9)) % 3 == 0;
    r.gt_found = u(rng) < 0.99;
    r.pred_found = 1;
    r.lve_max_mm = offset + u(rng);
    r.lve_max_sq_mm2 = r.lve_max_mm * r.lve_max_mm;
    r.lve_centred_max_mm = 0.5 * r.lve_max_mm;
    r.mve_mm = 0.1 * u(rng);
    for (int v = 0; v < 3; ++v) {
      gt[v] = glm::vec3(0.001f * static_cast<float>(u(rng)), 0, 0);
      pred[v] = glm::vec3(0.001f * static_cast<float>(u(rng)), 0, 0);
    }
    s.dynamics.AddFrame(neutral, gt, pred);
    s.frames.push_back(r);
  }
  return s;
}

// Bit-level equality of doubles (NaN equals NaN of the same payload).
inline bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

inline bool SameMetrics(const std::vector<MetricValue>& a, const std::vector<MetricValue>& b,
                        std::string* why) {
  if (a.size() != b.size()) {
    *why = "sizes differ";
    return false;
  }
  for (size_t i = 0; i < a.size(); ++i) {
    const MetricValue &x = a[i], &y = b[i];
    if (x.name != y.name || x.unit != y.unit || x.better != y.better || x.has_ci != y.has_ci ||
        !SameBits(x.value, y.value) ||
        (x.has_ci && (!SameBits(x.ci_low, y.ci_low) || !SameBits(x.ci_high, y.ci_high)))) {
      *why = x.name + " differs";
      return false;
    }
  }
  return true;
}

inline const MetricValue& Get(const std::vector<MetricValue>& ms, const std::string& name) {
  for (const MetricValue& m : ms)
    if (m.name == name) return m;
  static const MetricValue missing = [] {
    MetricValue m;
    m.name = "missing";
    return m;
  }();
  return missing;
}

}  // namespace ae::test
