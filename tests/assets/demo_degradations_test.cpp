// The demo degradations (assets/demo/degradations.h) do what their names say.
#include "assets/demo/degradations.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/demo/demo_rng.h"
#include "decoder/error.h"

namespace ae::demo {
namespace {

constexpr size_t kT = 300;
constexpr size_t kD = ae::assets::kArkitCount;

// Smooth random curves in [0.1, 0.9] plus white jitter: some structure for
// the smoothing and delay checks.
NpyArray TestSequence(uint64_t seed = 7) {
  DemoRng rng(seed);
  NpyArray a;
  a.shape = {kT, kD};
  a.data.resize(kT * kD);
  for (size_t c = 0; c < kD; ++c) {
    const double freq = rng.Uniform(0.01, 0.08), phase = rng.Uniform(0.0, 6.283);
    for (size_t t = 0; t < kT; ++t)
      a.data[t * kD + c] =
          static_cast<float>(0.5 + 0.3 * std::sin(freq * t + phase) + rng.Uniform(-0.1, 0.1));
  }
  return a;
}

double Variance(const NpyArray& a, size_t c) {
  double m = 0.0, v = 0.0;
  for (size_t t = 0; t < a.rows(); ++t) m += a.data[t * a.cols() + c];
  m /= a.rows();
  for (size_t t = 0; t < a.rows(); ++t) v += std::pow(a.data[t * a.cols() + c] - m, 2);
  return v / a.rows();
}

double ColumnMean(const NpyArray& a, size_t c) {
  double m = 0.0;
  for (size_t t = 0; t < a.rows(); ++t) m += a.data[t * a.cols() + c];
  return m / a.rows();
}

TEST(Degradations, CopyIsExact) {
  const NpyArray a = TestSequence();
  const NpyArray b = CopySequence(a);
  EXPECT_EQ(b.shape, a.shape);
  EXPECT_EQ(b.data, a.data);
}

TEST(Degradations, DelayShiftsExactlyAndPadsWithTheFirstFrame) {
  const NpyArray a = TestSequence();
  for (int d : {0, 4, 8, 16}) {
    const NpyArray b = DelaySequence(a, d);
    ASSERT_EQ(b.shape, a.shape);
    for (size_t t = 0; t < kT; ++t)
      for (size_t c = 0; c < kD; ++c) {
        const size_t src = t < static_cast<size_t>(d) ? 0 : t - d;
        ASSERT_EQ(b.data[t * kD + c], a.data[src * kD + c]) << "delay " << d << " t " << t;
      }
  }
  EXPECT_THROW(DelaySequence(a, -1), Error);
}

TEST(Degradations, SmoothingKeepsAConstantAndReducesVariance) {
  NpyArray flat = TestSequence();
  for (size_t i = 0; i < flat.data.size(); ++i) flat.data[i] = 0.25f + 0.01f * (i % kD);
  const NpyArray a = TestSequence();
  for (double sigma : {2.0, 4.0, 8.0}) {
    const NpyArray f = SmoothSequence(flat, sigma);
    for (size_t i = 0; i < f.data.size(); ++i) ASSERT_NEAR(f.data[i], flat.data[i], 1e-6);
    const NpyArray s = SmoothSequence(a, sigma);
    ASSERT_EQ(s.shape, a.shape);
    for (size_t c = 0; c < kD; ++c) EXPECT_LT(Variance(s, c), Variance(a, c)) << sigma << " " << c;
  }
  // Wider kernels smooth more.
  EXPECT_LT(Variance(SmoothSequence(a, 8.0), 0), Variance(SmoothSequence(a, 2.0), 0));
}

TEST(Degradations, SmoothingMissesAShortClosure) {
  // A 5-frame pulse (a bilabial closure's length) loses most of its height.
  NpyArray a;
  a.shape = {100, 1};
  a.data.assign(100, 0.0f);
  for (int t = 50; t < 55; ++t) a.data[t] = 1.0f;
  EXPECT_LT(SmoothSequence(a, 4.0).data[52], 0.5f);
  EXPECT_GT(SmoothSequence(a, 2.0).data[52], SmoothSequence(a, 8.0).data[52]);
}

TEST(Degradations, NoiseIsSeededAndStaysInRange) {
  const NpyArray a = TestSequence();
  for (double sigma : {0.02, 0.05, 0.10}) {
    const NpyArray n1 = AddNoise(a, sigma, 42), n2 = AddNoise(a, sigma, 42);
    const NpyArray n3 = AddNoise(a, sigma, 43);
    EXPECT_EQ(n1.data, n2.data) << "same seed, same noise";
    EXPECT_NE(n1.data, n3.data) << "another seed, other noise";
    size_t changed = 0;
    double sum2 = 0.0;
    for (size_t i = 0; i < a.data.size(); ++i) {
      ASSERT_GE(n1.data[i], 0.0f);
      ASSERT_LE(n1.data[i], 1.0f);
      changed += n1.data[i] != a.data[i];
      sum2 += std::pow(n1.data[i] - a.data[i], 2);
    }
    EXPECT_GT(changed, a.data.size() * 99 / 100);
    // Values are in [0.1, 0.9], so clamping is rare: the RMS change is sigma.
    EXPECT_NEAR(std::sqrt(sum2 / a.data.size()), sigma, 0.05 * sigma);
  }
  // Values at the bounds stay in [0, 1].
  NpyArray edge = a;
  for (size_t i = 0; i < edge.data.size(); ++i) edge.data[i] = i % 2 ? 1.0f : 0.0f;
  for (float v : AddNoise(edge, 0.1, 1).data) {
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
  }
}

TEST(Degradations, MeanFaceIsTheColumnMean) {
  const NpyArray a = TestSequence();
  const NpyArray m = MeanFace(a);
  ASSERT_EQ(m.shape, a.shape);
  for (size_t c = 0; c < kD; ++c) {
    const double mean = ColumnMean(a, c);
    for (size_t t = 0; t < kT; ++t) ASSERT_NEAR(m.data[t * kD + c], mean, 1e-6) << c;
  }
}

TEST(Degradations, FrozenUpperFaceTouchesOnlyEyeAndBrowColumns) {
  const std::vector<std::string>& names = ae::assets::ArkitNames();
  const std::vector<int> upper = UpperFaceColumns();
  EXPECT_EQ(upper.size(), 19u);  // 14 eye*, 5 brow*
  const NpyArray a = TestSequence();
  const NpyArray f = FreezeUpperFace(a);
  ASSERT_EQ(f.shape, a.shape);
  for (size_t c = 0; c < kD; ++c) {
    const bool is_upper = names[c].rfind("eye", 0) == 0 || names[c].rfind("brow", 0) == 0;
    const double mean = ColumnMean(a, c);
    for (size_t t = 0; t < kT; ++t) {
      if (is_upper)
        ASSERT_NEAR(f.data[t * kD + c], mean, 1e-6) << names[c];
      else
        ASSERT_EQ(f.data[t * kD + c], a.data[t * kD + c]) << names[c];
    }
  }
  NpyArray narrow;
  narrow.shape = {2, 51};
  narrow.data.assign(102, 0.0f);
  EXPECT_THROW(FreezeUpperFace(narrow), Error);
}

TEST(Degradations, DegradationsDoNotChangeTheirInput) {
  const NpyArray a = TestSequence();
  const std::vector<float> before = a.data;
  for (const DemoModel& m : DemoModels()) m.apply(a, 0);
  EXPECT_EQ(a.data, before);
}

TEST(Degradations, TheTwelveModels) {
  std::vector<std::string> names;
  for (const DemoModel& m : DemoModels()) names.push_back(m.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"copy", "delay_40ms", "delay_80ms", "delay_160ms",
                                      "smooth_s2", "smooth_s4", "smooth_s8", "noise_0.02",
                                      "noise_0.05", "noise_0.10", "frozen_upper", "mean_face"}));
  const NpyArray a = TestSequence();
  const std::vector<DemoModel>& m = DemoModels();
  EXPECT_EQ(m[0].apply(a, 0).data, a.data);
  EXPECT_EQ(m[2].apply(a, 0).data, DelaySequence(a, 8).data);
  EXPECT_EQ(m[5].apply(a, 0).data, SmoothSequence(a, 4.0).data);
  // The noise differs between sequences but not between runs.
  EXPECT_EQ(m[8].apply(a, 3).data, m[8].apply(a, 3).data);
  EXPECT_NE(m[8].apply(a, 3).data, m[8].apply(a, 4).data);
}

}  // namespace
}  // namespace ae::demo
