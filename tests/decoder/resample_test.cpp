#include "decoder/resample.h"

#include <gtest/gtest.h>

#include <vector>

#include "decoder/error.h"

namespace ae {
namespace {

TEST(Resample, SixtyToHundredOnTheCommonGridIsExact) {
  // Frame i of a 60 Hz ramp holds i; at 100 Hz, frame k is at 0.6 k source frames.
  std::vector<float> ramp(6);
  for (int i = 0; i < 6; ++i) ramp[i] = static_cast<float>(i);
  size_t k = 0;
  const std::vector<float> out = ResampleLinear(ramp, 6, 1, {}, 60, 100, &k);
  ASSERT_EQ(k, 10u);  // 6 frames = 0.1 s = 10 frames at 100 Hz
  // k = 0, 5 fall on source frames 0 and 3 (t = 0, 0.05 s): exact.
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_EQ(out[5], 3.0f);
  EXPECT_FLOAT_EQ(out[1], 0.6f);
  EXPECT_FLOAT_EQ(out[4], 2.4f);
  // Past the last source frame (t = 5/60 s) the last value is held.
  EXPECT_EQ(out[9], 5.0f);
}

TEST(Resample, DownsamplesAndInterpolatesEveryColumn) {
  // Two columns at 100 Hz, 10 frames; to 50 Hz picks every other frame exactly.
  std::vector<float> d;
  for (int i = 0; i < 10; ++i) {
    d.push_back(static_cast<float>(i));
    d.push_back(static_cast<float>(-2 * i));
  }
  size_t k = 0;
  const std::vector<float> out = ResampleLinear(d, 10, 2, {}, 100, 50, &k);
  ASSERT_EQ(k, 5u);
  for (size_t j = 0; j < 5; ++j) {
    EXPECT_EQ(out[2 * j], static_cast<float>(2 * j));
    EXPECT_EQ(out[2 * j + 1], static_cast<float>(-4.0 * j));
  }
}

TEST(Resample, UsesGivenFrameTimes) {
  // Jittered capture: frames at 0, 0.011, 0.02 s (nominal 100 Hz) onto 200 Hz.
  const std::vector<float> d = {0, 1.1f, 2};
  size_t k = 0;
  const std::vector<float> out = ResampleLinear(d, 3, 1, {0, 0.011, 0.02}, 100, 200, &k);
  ASSERT_EQ(k, 6u);  // duration 0.02 + 0.01 s
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], 0.5f);  // t = 0.005, halfway to 0.011 * (0.005 / 0.011) = 0.5
  EXPECT_FLOAT_EQ(out[3], 1.1f + 0.9f * (0.015 - 0.011) / 0.009);
  EXPECT_EQ(out[4], 2.0f);  // t = 0.02: a source time
  EXPECT_EQ(out[5], 2.0f);  // held
}

TEST(Resample, SameRateIsIdentity) {
  const std::vector<float> d = {0.25f, 0.5f, 0.125f};
  size_t k = 0;
  EXPECT_EQ(ResampleLinear(d, 3, 1, {}, 30, 30, &k), d);
  EXPECT_EQ(k, 3u);
}

TEST(Resample, BadArgumentsThrow) {
  size_t k = 0;
  EXPECT_THROW(ResampleLinear({}, 0, 1, {}, 60, 100, &k), Error);
  EXPECT_THROW(ResampleLinear({1, 2}, 2, 1, {}, 0, 100, &k), Error);
  EXPECT_THROW(ResampleLinear({1, 2}, 2, 1, {0}, 60, 100, &k), Error);
}

}  // namespace
}  // namespace ae
