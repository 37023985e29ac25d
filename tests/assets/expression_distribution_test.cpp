// The three expression distributions as one concept: names, the sampler of
// each (plausible = ExpressionSampler draw for draw, the random mixture's
// ranges and shares, realistic = RealisticExpressions), mixes and the
// deterministic frame assignment.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/expression_distribution.h"
#include "assets/expression_sampler.h"
#include "assets/realistic_expressions.h"
#include "decoder/error.h"

namespace ae {
namespace {

using D = ExpressionDistribution;

TEST(ExpressionDistribution, NamesRoundTripAndUnknownNamesAreUsageErrors) {
  ASSERT_EQ(AllExpressionDistributions().size(), 3u);
  EXPECT_STREQ(ExpressionDistributionName(D::kPlausible), "plausible");
  EXPECT_STREQ(ExpressionDistributionName(D::kRandom), "random");
  EXPECT_STREQ(ExpressionDistributionName(D::kRealistic), "realistic");
  for (D d : AllExpressionDistributions())
    EXPECT_EQ(ParseExpressionDistribution(ExpressionDistributionName(d), "x"), d);
  try {
    ParseExpressionDistribution("Random", "--distribution");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_STREQ(
        e.what(),
        "--distribution = 'Random': unknown distribution (plausible, random or realistic)");
  }
}

TEST(ExpressionDistribution, PlausibleAndRealisticAreTheirGenerators) {
  DistributionSampler p(D::kPlausible, 9), q(D::kRealistic, 9);
  ExpressionSampler ref_p(9);
  RealisticExpressions ref_q(9);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(p.Next(), ref_p.Next());
    EXPECT_EQ(q.Next(), ref_q.Next());
  }
}

TEST(ExpressionDistribution, RandomCoversEveryChannelAndStaysInRange) {
  DistributionSampler r(D::kRandom, 11), same(D::kRandom, 11);
  const int n = 4000;
  std::vector<int> high(assets::kArkitCount, 0);
  int negative = 0, over = 0, all_unit = 0;
  double c01 = 0, m0 = 0, m1 = 0, s00 = 0, s11 = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<float> w = r.Next();
    ASSERT_EQ(w, same.Next());
    ASSERT_EQ(w.size(), 52u);
    bool neg = false, big = false, unit = true;
    for (int c = 0; c < assets::kArkitCount; ++c) {
      ASSERT_GE(w[c], -0.2f);
      ASSERT_LE(w[c], 1.5f);
      high[c] += w[c] > 0.5f;
      neg = neg || w[c] < 0;
      big = big || w[c] > 1;
      unit = unit && w[c] > 0 && w[c] < 1;
    }
    negative += neg, over += big, all_unit += unit;
    if (unit) {
      m0 += w[0], m1 += w[30], c01 += w[0] * w[30], s00 += w[0] * w[0], s11 += w[30] * w[30];
    }
  }
  // Half the draws are uniform on every channel: each channel is above 0.5
  // in at least ~25% of the draws.
  for (int c = 0; c < assets::kArkitCount; ++c)
    EXPECT_GT(high[c], 0.22 * n) << assets::ArkitNames()[c];
  // Uniform draws (50%) have every channel in (0, 1); noisy (30%) and
  // over-driven (20%) draws nearly always have a negative channel.
  EXPECT_NEAR(static_cast<double>(all_unit) / n, 0.5, 0.03);
  EXPECT_NEAR(static_cast<double>(negative) / n, 0.5, 0.03);
  EXPECT_GT(over, 0.05 * n);  // over-drive and noise above 1
  // In the uniform draws channels are independent and uniform:
  // eyeBlinkLeft vs mouthStretchRight.
  const double u = all_unit;
  m0 /= u, m1 /= u;
  EXPECT_NEAR(m0, 0.5, 0.03);
  EXPECT_NEAR(s00 / u - m0 * m0, 1.0 / 12, 0.01);
  const double corr = (c01 / u - m0 * m1) / std::sqrt((s00 / u - m0 * m0) * (s11 / u - m1 * m1));
  EXPECT_LT(std::abs(corr), 0.1);
}

TEST(ExpressionDistribution, MixParsesFormatsAndValidates) {
  const DistributionMix mix = ParseDistributionMix("plausible=0.4,random=0.3,realistic=0.3", "m");
  ASSERT_EQ(mix.size(), 3u);
  EXPECT_EQ(mix[0], std::make_pair(D::kPlausible, 0.4));
  EXPECT_EQ(mix[2], std::make_pair(D::kRealistic, 0.3));
  EXPECT_EQ(FormatDistributionMix(mix), "plausible=0.4,random=0.3,realistic=0.3");
  EXPECT_EQ(ParseDistributionMix("realistic", "m"), (DistributionMix{{D::kRealistic, 1.0}}));
  auto error = [](const std::string& text) {
    try {
      ParseDistributionMix(text, "--mix");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kUsage);
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(error("plausible=0.5,gauss=0.5"),
            "--mix item 'gauss=0.5': name = 'gauss': unknown distribution (plausible, random or "
            "realistic)");
  EXPECT_EQ(error("random=x"),
            "--mix item 'random=x': the share must be a finite number >= 0 (NAME=SHARE)");
  EXPECT_EQ(error("random=-1"),
            "--mix item 'random=-1': the share must be a finite number >= 0 (NAME=SHARE)");
  EXPECT_EQ(error("random=1,random=2"), "--mix: random appears twice");
  EXPECT_EQ(error("random=0"), "--mix = random=0: shares sum to 0");
  EXPECT_EQ(error(""),
            "--mix item '': name = '': unknown distribution (plausible, random or "
            "realistic)");
  EXPECT_EQ(ValidateDistributionMix({}, "mix"), "mix: empty: name at least one distribution");
  EXPECT_EQ(ValidateDistributionMix({{D::kRandom, NAN}}, "mix"),
            "mix share of random = nan: must be >= 0");
}

TEST(ExpressionDistribution, AssignmentHasExactCountsInterleaved) {
  const DistributionMix mix = {{D::kPlausible, 0.4}, {D::kRandom, 0.3}, {D::kRealistic, 0.3}};
  // 10 frames: 4 / 3 / 3, spread out.
  const std::vector<D> ten = AssignDistributions(mix, 10);
  EXPECT_EQ(ten, (std::vector<D>{D::kPlausible, D::kRandom, D::kRealistic, D::kPlausible,
                                 D::kRandom, D::kRealistic, D::kPlausible, D::kRandom,
                                 D::kRealistic, D::kPlausible}));
  // 4 frames: 1.6 / 1.2 / 1.2 -> the largest remainder (plausible) gets the
  // extra frame.
  const std::vector<D> four = AssignDistributions(mix, 4);
  EXPECT_EQ(std::count(four.begin(), four.end(), D::kPlausible), 2);
  EXPECT_EQ(std::count(four.begin(), four.end(), D::kRandom), 1);
  // 1500 frames (the shipped training): 600 / 450 / 450, and every prefix
  // stays within one frame of its pro-rata share.
  const std::vector<D> big = AssignDistributions(mix, 1500);
  const double share[] = {0.4, 0.3, 0.3};
  long seen[3] = {0, 0, 0};
  for (int f = 0; f < 1500; ++f) {
    ++seen[static_cast<int>(big[f])];
    for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(seen[k] - share[k] * (f + 1)), 1.0) << f;
  }
  EXPECT_EQ(seen[0], 600);
  EXPECT_EQ(seen[1], 450);
  EXPECT_EQ(seen[2], 450);
  // Shares are relative; a zero share gets no frame; one distribution gets all.
  EXPECT_EQ(AssignDistributions({{D::kRandom, 2}, {D::kRealistic, 2}}, 6),
            AssignDistributions({{D::kRandom, 0.5}, {D::kRealistic, 0.5}}, 6));
  const std::vector<D> none = AssignDistributions({{D::kRandom, 0}, {D::kRealistic, 1}}, 7);
  EXPECT_EQ(none, std::vector<D>(7, D::kRealistic));
  EXPECT_EQ(AssignDistributions({{D::kPlausible, 1}}, 5), std::vector<D>(5, D::kPlausible));
  EXPECT_THROW(AssignDistributions({}, 5), Error);
}

}  // namespace
}  // namespace ae
