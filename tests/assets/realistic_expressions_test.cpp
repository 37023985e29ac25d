// RealisticExpressions against the capture numbers of issue 18: medians of
// the named channels, ~15 channels above 0.2 per frame, quiet frames with
// jawOpen 0.02-0.05 and mouthClose 0.04-0.11, bilabials with jawOpen,
// correlated mouth shapes, conjugate gaze; the temporal generator's blink
// rate, blink durations, saccade intervals and smoothness.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/realistic_expressions.h"
#include "decoder/error.h"

namespace ae {
namespace {

using namespace assets;  // NOLINT: the ARKit indices

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = a.size();
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Column c of a T x 52 row-major block.
std::vector<double> Column(const std::vector<float>& w, int c) {
  std::vector<double> out;
  for (size_t i = c; i < w.size(); i += kArkitCount) out.push_back(w[i]);
  return out;
}

double MeanCountAbove(const std::vector<float>& w, float level) {
  long n = 0;
  for (float v : w) n += v > level;
  return static_cast<double>(n) / (w.size() / kArkitCount);
}

TEST(RealisticExpressions, DeterministicForASeed) {
  RealisticExpressions a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 50; ++i) {
    const std::vector<float> x = a.Next(), y = b.Next(), z = c.Next();
    ASSERT_EQ(x.size(), 52u);
    EXPECT_EQ(x, y);
    differs = differs || x != z;
  }
  EXPECT_TRUE(differs);
  const ExpressionTake s = a.Sequence(300, 100), t = b.Sequence(300, 100), u = c.Sequence(300, 100);
  EXPECT_EQ(s.weights, t.weights);
  EXPECT_EQ(s.blink, t.blink);
  EXPECT_EQ(s.saccade, t.saccade);
  EXPECT_NE(s.weights, u.weights);
  EXPECT_EQ(a.Background(200, 30), b.Background(200, 30));
}

TEST(RealisticExpressions, StationaryStatisticsMatchTheCapture) {
  RealisticExpressions r(1);
  const int n = 20000;
  std::vector<float> all, quiet, talking;
  for (int i = 0; i < n; ++i) {
    bool talk = false;
    const std::vector<float> w = r.Next(&talk);
    for (float v : w) {
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 1.0f);
    }
    all.insert(all.end(), w.begin(), w.end());
    (talk ? talking : quiet).insert((talk ? talking : quiet).end(), w.begin(), w.end());
  }
  // Capture medians (issue 18), +-0.02.
  EXPECT_NEAR(Quantile(Column(all, kMouthShrugUpper), 0.5), 0.48, 0.02);
  EXPECT_NEAR(Quantile(Column(all, kMouthRollLower), 0.5), 0.19, 0.02);
  EXPECT_NEAR(Quantile(Column(all, kMouthPucker), 0.5), 0.16, 0.02);
  EXPECT_NEAR(Quantile(Column(all, kJawOpen), 0.5), 0.16, 0.02);
  // upperUp / lowerDown around 0.08-0.09 almost everywhere: median in
  // [0.08, 0.09], 80% of frames within [0.06, 0.12].
  for (int c : {kMouthUpperUpLeft, kMouthUpperUpRight, kMouthLowerDownLeft, kMouthLowerDownRight}) {
    const std::vector<double> v = Column(all, c);
    EXPECT_GE(Quantile(v, 0.5), 0.08) << ArkitNames()[c];
    EXPECT_LE(Quantile(v, 0.5), 0.09) << ArkitNames()[c];
    EXPECT_GE(Quantile(v, 0.1), 0.06) << ArkitNames()[c];
    EXPECT_LE(Quantile(v, 0.9), 0.12) << ArkitNames()[c];
  }
  // About 15 channels above 0.2 per frame.
  const double count = MeanCountAbove(all, 0.2f);
  EXPECT_GE(count, 12.0);
  EXPECT_LE(count, 18.0);
  // Quiet frames (35% of them): jawOpen 0.02-0.05 and mouthClose 0.04-0.11
  // (10th-90th percentiles), mouthClose > jawOpen on most.
  const size_t quiet_frames = quiet.size() / kArkitCount;
  EXPECT_NEAR(static_cast<double>(quiet_frames) / n, 0.35, 0.02);
  const std::vector<double> qj = Column(quiet, kJawOpen), qc = Column(quiet, kMouthClose);
  EXPECT_GE(Quantile(qj, 0.1), 0.02);
  EXPECT_LE(Quantile(qj, 0.9), 0.05);
  EXPECT_GE(Quantile(qc, 0.1), 0.04);
  EXPECT_LE(Quantile(qc, 0.9), 0.11);
  int close_over_jaw = 0;
  for (size_t i = 0; i < qj.size(); ++i) close_over_jaw += qc[i] > qj[i];
  EXPECT_GT(close_over_jaw, 0.8 * qj.size());
  // Talking: bilabial closures with the jaw a little open (mouthClose >=
  // 0.5 jawOpen, jawOpen > 0.04), some with mouthClose > jawOpen; and open
  // speech without mouthClose.
  const std::vector<double> tj = Column(talking, kJawOpen), tc = Column(talking, kMouthClose);
  int with_jaw = 0, over = 0, open = 0;
  for (size_t i = 0; i < tj.size(); ++i) {
    with_jaw += tj[i] > 0.04 && tc[i] >= 0.5 * tj[i];
    over += tj[i] > 0.04 && tc[i] > tj[i];
    open += tj[i] > 0.3 && tc[i] < 0.1;
  }
  EXPECT_GT(with_jaw, 0.05 * tj.size());
  EXPECT_GT(over, 0.01 * tj.size());
  EXPECT_GT(open, 0.25 * tj.size());
  // Correlated mouth (and smile) shapes.
  EXPECT_GT(Correlation(Column(all, kMouthShrugUpper), Column(all, kMouthShrugLower)), 0.5);
  EXPECT_GT(Correlation(Column(all, kMouthPucker), Column(all, kMouthFunnel)), 0.5);
  EXPECT_GT(Correlation(Column(all, kMouthSmileLeft), Column(all, kCheekSquintLeft)), 0.5);
  EXPECT_GT(Correlation(Column(all, kMouthSmileLeft), Column(all, kMouthSmileRight)), 0.7);
  // Blinks: ~5% of frames (17/min x 0.2 s) have both lids past 0.6.
  int blinks = 0;
  for (int i = 0; i < n; ++i)
    blinks +=
        all[i * kArkitCount + kEyeBlinkLeft] > 0.6f && all[i * kArkitCount + kEyeBlinkRight] > 0.6f;
  EXPECT_GT(blinks, 0.02 * n);
  EXPECT_LT(blinks, 0.06 * n);
  // Conjugate gaze: the same amount on both eyes, mirrored in/out.
  for (int i = 0; i < n; ++i) {
    const float* w = &all[static_cast<size_t>(i) * kArkitCount];
    ASSERT_EQ(w[kEyeLookOutLeft], w[kEyeLookInRight]);
    ASSERT_EQ(w[kEyeLookInLeft], w[kEyeLookOutRight]);
    ASSERT_EQ(w[kEyeLookUpLeft], w[kEyeLookUpRight]);
    ASSERT_EQ(w[kEyeLookDownLeft], w[kEyeLookDownRight]);
  }
}

TEST(RealisticExpressions, TakeHasBlinksSaccadesAndIsSmooth) {
  RealisticExpressions r(3);
  const double fps = 100;
  const int frames = 60000;  // 10 minutes
  const ExpressionTake take = r.Sequence(frames, fps);
  ASSERT_EQ(take.weights.size(), static_cast<size_t>(frames) * kArkitCount);
  // Blinks: 17 / min of 0.15-0.25 s.
  int blinks = 0;
  for (int t = 0; t < frames; ++t) {
    if (!take.blink[t] || (t > 0 && take.blink[t - 1])) continue;
    int len = 0;
    while (t + len < frames && take.blink[t + len]) ++len;
    if (t > 0 && t + len < frames) {
      ++blinks;
      EXPECT_GE(len, 15) << "frame " << t;
      EXPECT_LE(len, 26) << "frame " << t;
      // The lids close: the blink peaks above 0.95.
      double peak = 0;
      for (int k = 0; k < len; ++k)
        peak = std::max<double>(peak, take.weights[(t + k) * kArkitCount + kEyeBlinkLeft]);
      EXPECT_GT(peak, 0.95) << "frame " << t;
    }
  }
  const double per_min = blinks / (frames / fps / 60);
  EXPECT_GE(per_min, 14.0);
  EXPECT_LE(per_min, 20.0);
  // Saccades: travels of 4 frames (0.04 s), onsets 0.3-1.0 s apart
  // (uniform: mean 0.65 s).
  std::vector<int> onsets;
  for (int t = 1; t < frames; ++t)
    if (take.saccade[t] && !take.saccade[t - 1]) onsets.push_back(t);
  ASSERT_GT(onsets.size(), 500u);
  double mean_interval = 0;
  for (size_t i = 1; i < onsets.size(); ++i) {
    const int d = onsets[i] - onsets[i - 1];
    EXPECT_GE(d, 30);
    EXPECT_LE(d, 101);
    mean_interval += d / fps / (onsets.size() - 1);
  }
  EXPECT_NEAR(mean_interval, 0.655, 0.03);
  // Smooth away from blinks and saccades: at most 0.25 per 10 ms frame in
  // any channel, 0.005 on average. Independent stationary frames jump by
  // far more (checked below), so this measures the temporal model.
  double max_step = 0, sum_step = 0;
  long steps = 0;
  for (int t = 1; t < frames; ++t) {
    if (take.blink[t] || take.blink[t - 1] || take.saccade[t] || take.saccade[t - 1]) continue;
    for (int c = 0; c < kArkitCount; ++c) {
      const double d =
          std::abs(take.weights[t * kArkitCount + c] - take.weights[(t - 1) * kArkitCount + c]);
      max_step = std::max(max_step, d);
      sum_step += d;
      ++steps;
    }
  }
  EXPECT_LE(max_step, 0.25);
  EXPECT_LE(sum_step / steps, 0.005);
  std::vector<float> a = r.Next(), b;
  double iid_step = 0;
  for (int i = 0; i < 200; ++i) {
    b = r.Next();
    for (int c = 0; c < kArkitCount; ++c) iid_step += std::abs(a[c] - b[c]) / (200 * 52);
    a = b;
  }
  EXPECT_GT(iid_step, 0.03);
  // The take's marginals are the stationary ones.
  EXPECT_NEAR(Quantile(Column(take.weights, kMouthShrugUpper), 0.5), 0.48, 0.04);
  EXPECT_NEAR(Quantile(Column(take.weights, kJawOpen), 0.5), 0.16, 0.04);
  const double count = MeanCountAbove(take.weights, 0.2f);
  EXPECT_GE(count, 12.0);
  EXPECT_LE(count, 18.0);
}

TEST(RealisticExpressions, BlinkRateHoldsAt30Fps) {
  RealisticExpressions r(4);
  const double fps = 30;
  const int frames = 18000;  // 10 minutes
  const ExpressionTake take = r.Sequence(frames, fps);
  int blinks = 0;
  for (int t = 1; t < frames; ++t) blinks += take.blink[t] && !take.blink[t - 1];
  const double per_min = blinks / (frames / fps / 60);
  EXPECT_GE(per_min, 14.0);
  EXPECT_LE(per_min, 20.0);
}

TEST(RealisticExpressions, BackgroundIsQuietWithoutBlinksOrGaze) {
  RealisticExpressions r(5);
  const int frames = 3000;
  const std::vector<float> w = r.Background(frames, 100);
  ASSERT_EQ(w.size(), static_cast<size_t>(frames) * kArkitCount);
  for (int t = 0; t < frames; ++t) {
    const float* f = &w[static_cast<size_t>(t) * kArkitCount];
    for (int c : {kEyeLookDownLeft, kEyeLookInLeft, kEyeLookOutLeft, kEyeLookUpLeft,
                  kEyeLookDownRight, kEyeLookInRight, kEyeLookOutRight, kEyeLookUpRight})
      ASSERT_EQ(f[c], 0.0f) << ArkitNames()[c] << " frame " << t;
    ASSERT_LT(f[kEyeBlinkLeft], 0.5f) << "frame " << t;
    ASSERT_LT(f[kJawOpen], 0.1f) << "frame " << t;
  }
  const std::vector<double> jaw = Column(w, kJawOpen), close = Column(w, kMouthClose);
  EXPECT_GE(Quantile(jaw, 0.5), 0.02);
  EXPECT_LE(Quantile(jaw, 0.5), 0.05);
  EXPECT_GE(Quantile(close, 0.5), 0.04);
  EXPECT_LE(Quantile(close, 0.5), 0.11);
  EXPECT_NEAR(Quantile(Column(w, kMouthUpperUpLeft), 0.5), 0.085, 0.015);
  // Still many small activations.
  EXPECT_GE(MeanCountAbove(w, 0.2f), 8.0);
}

TEST(RealisticExpressions, BadOptionsNameTheField) {
  RealisticExpressionOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.talking_fraction = 1.0;
  EXPECT_EQ(o.Validate(), "talking_fraction = 1.000000: must be in (0, 1)");
  o = {};
  o.saccade_s = 0.5;
  EXPECT_NE(o.Validate().find("saccade_s = 0.5"), std::string::npos) << o.Validate();
  try {
    RealisticExpressions r(1, o);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
  }
  RealisticExpressions r(1);
  EXPECT_THROW(r.Sequence(0, 100), Error);
  EXPECT_THROW(r.Background(10, 0), Error);
}

}  // namespace
}  // namespace ae
