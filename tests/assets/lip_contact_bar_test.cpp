// Issue-18 lip contact bar on the three built-in avatars: signed gaps (mm,
// along the declared opening direction) at every lip seam pair and at the 7
// inner-lip landmark anchor pairs, on the decoded meshes.
//   quiet, capture-like frames: every pair sealed, gap in [-0.1, 0.3] mm;
//   jawOpen >= 0.3 (alone and with the quiet background): centre >= 3 mm;
//   any combination (random full range, mouthClose up to 1 at jawOpen 0):
//   every gap >= -0.1 mm.
// The raw gaps (the same avatar without its lipContact) are printed beside
// the measured ones: they are what g0 / g1 were chosen from.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "tests/assets/avatar_test_util.h"

namespace ae {
namespace {

using assets::kArkitCount;

constexpr int kQuietRandom = 3000;
constexpr int kOpenRandom = 300;
constexpr int kFullRandom = 1000;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// Gaps of one frame, mm.
struct Gaps {
  Range seam;     // every lip seam pair
  Range anchors;  // the 7 inner-lip landmark pairs
  double centre_seam = 0.0, centre_anchor = 0.0;
};

class Avatars {
 public:
  static const Avatar& Get(const std::string& name, bool raw) {
    static std::map<std::string, std::unique_ptr<Avatar>> cache;
    auto& slot = cache[name + (raw ? "/raw" : "")];
    if (!slot) {
      slot = std::make_unique<Avatar>(LoadAvatar(ResolveAvatar(name)));
      if (raw) slot->lip_contact.reset();
    }
    return *slot;
  }
};

// Uniform double in [0, 1) from a 64-bit draw (53 bits), the same everywhere.
double Uniform(std::mt19937_64* rng) { return static_cast<double>((*rng)() >> 11) * 0x1.0p-53; }

class LipContactBar : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const Avatar& a = Avatars::Get(GetParam(), false);
    ASSERT_TRUE(a.lip_contact.has_value()) << a.source << ": no extras.avatar_eval.lipContact";
    contact_ = *a.lip_contact;
    ASSERT_FALSE(contact_.pairs.empty());
    // The centre seam pair: the one nearest x = 0 at rest.
    for (size_t i = 0; i < contact_.pairs.size(); ++i)
      if (std::abs(a.positions[contact_.pairs[i][0]].x) <
          std::abs(a.positions[contact_.pairs[centre_][0]].x))
        centre_ = i;
    anchor_pairs_ = test::InnerLipPairsFromScheme();
    ASSERT_EQ(anchor_pairs_.size(), 7u);
  }

  Gaps Measure(const std::vector<float>& w, bool raw) {
    const Avatar& a = Avatars::Get(GetParam(), raw);
    DecoderPtr& d = raw ? raw_decoder_ : decoder_;
    if (!d) d = std::make_unique<Decoder>(a);
    Frame& f = raw ? raw_frame_ : frame_;
    d->Decode(w.data(), w.size(), &f);
    const glm::vec3 n = contact_.direction;
    Gaps g;
    for (size_t i = 0; i < contact_.pairs.size(); ++i) {
      const double mm =
          1e3 * glm::dot(f.positions[contact_.pairs[i][0]] - f.positions[contact_.pairs[i][1]], n);
      g.seam.Add(mm);
      if (i == centre_) g.centre_seam = mm;
    }
    for (size_t k = 0; k < anchor_pairs_.size(); ++k) {
      const auto [u, l] = anchor_pairs_[k];
      const double mm =
          1e3 * glm::dot(test::AnchorPosition(a, f, u) - test::AnchorPosition(a, f, l), n);
      g.anchors.Add(mm);
      if (k == anchor_pairs_.size() / 2) g.centre_anchor = mm;
    }
    return g;
  }

  // Every gap within [-0.1, 0.3] mm on `frames`; prints the ranges.
  void ExpectSealed(const std::vector<std::vector<float>>& frames, const char* what);

  using DecoderPtr = std::unique_ptr<Decoder>;
  bool with_raw_ = false;  // also decode without lipContact (printed only)
  LipContact contact_;
  size_t centre_ = 0;
  std::vector<std::pair<int, int>> anchor_pairs_;
  DecoderPtr decoder_, raw_decoder_;
  Frame frame_, raw_frame_;
};

// The quiet background: jawOpen <= 0.1, mouthClose in [0.5, 1] x jawOpen,
// upperUp / lowerDown <= 0.1, press / roll / shrug / pucker <= 0.6. `u` are
// 13 numbers in [0, 1] (independent left and right).
std::vector<float> Quiet(const double* u) {
  std::vector<float> w(kArkitCount, 0.0f);
  using namespace assets;
  w[kJawOpen] = static_cast<float>(0.1 * u[0]);
  w[kMouthClose] = static_cast<float>(w[kJawOpen] * (0.5 + 0.5 * u[1]));
  const int small[4] = {kMouthUpperUpLeft, kMouthUpperUpRight, kMouthLowerDownLeft,
                        kMouthLowerDownRight};
  for (int k = 0; k < 4; ++k) w[small[k]] = static_cast<float>(0.1 * u[2 + k]);
  const int lip[7] = {kMouthPressLeft,  kMouthPressRight, kMouthRollUpper, kMouthRollLower,
                      kMouthShrugUpper, kMouthShrugLower, kMouthPucker};
  for (int k = 0; k < 7; ++k) w[lip[k]] = static_cast<float>(0.6 * u[6 + k]);
  return w;
}

// The corners of the quiet box (left = right: 2^10 frames).
std::vector<std::vector<float>> QuietCorners() {
  std::vector<std::vector<float>> out;
  for (int bits = 0; bits < (1 << 10); ++bits) {
    double b[10], u[13];
    for (int k = 0; k < 10; ++k) b[k] = (bits >> k) & 1;
    const int from[13] = {0, 1, 2, 2, 3, 3, 4, 4, 5, 6, 7, 8, 9};  // tie left / right
    for (int k = 0; k < 13; ++k) u[k] = b[from[k]];
    out.push_back(Quiet(u));
  }
  return out;
}

// kQuietRandom uniform draws from the quiet box (left and right independent).
std::vector<std::vector<float>> QuietRandom() {
  std::vector<std::vector<float>> out;
  std::mt19937_64 rng(18);
  for (int i = 0; i < kQuietRandom; ++i) {
    double u[13];
    for (double& x : u) x = Uniform(&rng);
    out.push_back(Quiet(u));
  }
  return out;
}

void LipContactBar::ExpectSealed(const std::vector<std::vector<float>>& frames, const char* what) {
  Range seam, anchors, raw;
  for (const auto& w : frames) {
    const Gaps g = Measure(w, false);
    seam.Add(g.seam.lo);
    seam.Add(g.seam.hi);
    anchors.Add(g.anchors.lo);
    anchors.Add(g.anchors.hi);
    if (with_raw_) raw.Add(Measure(w, true).seam.hi);
  }
  std::printf("%s %s (%zu frames): seam gap [%.4f, %.4f] mm, anchor gap [%.4f, %.4f] mm",
              GetParam().c_str(), what, frames.size(), seam.lo, seam.hi, anchors.lo, anchors.hi);
  if (with_raw_) std::printf(", raw largest %.4f mm", raw.hi);
  std::printf("\n");
  EXPECT_GE(seam.lo, -0.1);
  EXPECT_LE(seam.hi, 0.3);
  EXPECT_GE(anchors.lo, -0.1);
  EXPECT_LE(anchors.hi, 0.3);
}

TEST_P(LipContactBar, QuietCornersSeal) { ExpectSealed(QuietCorners(), "quiet corners"); }

TEST_P(LipContactBar, QuietRandomSeal) {
  with_raw_ = true;
  ExpectSealed(QuietRandom(), "quiet random");
}

TEST_P(LipContactBar, JawOpenStillOpens) {
  using namespace assets;
  double alone = std::numeric_limits<double>::infinity();
  for (float jaw : {0.3f, 0.4f, 0.6f, 1.0f}) {
    std::vector<float> w(kArkitCount, 0.0f);
    w[kJawOpen] = jaw;
    const Gaps g = Measure(w, false);
    alone = std::min({alone, g.centre_seam, g.centre_anchor});
  }
  // With the quiet background (mouthClose <= 0.1 as there, the rest as in
  // Quiet) and jawOpen uniform in [0.3, 1], plus its corners at jawOpen 0.3.
  double background = std::numeric_limits<double>::infinity();
  auto add = [&](std::vector<float> w, double jaw, double close) {
    w[kJawOpen] = static_cast<float>(jaw);
    w[kMouthClose] = static_cast<float>(close);
    const Gaps g = Measure(w, false);
    background = std::min({background, g.centre_seam, g.centre_anchor});
  };
  for (const auto& w : QuietCorners()) add(w, 0.3, 0.1);
  std::mt19937_64 rng(1818);
  for (int i = 0; i < kOpenRandom; ++i) {
    double u[13];
    for (double& x : u) x = Uniform(&rng);
    add(Quiet(u), 0.3 + 0.7 * u[0], 0.1 * Uniform(&rng));
  }
  std::printf(
      "%s open: centre gap at jawOpen >= 0.3 alone >= %.4f mm, with background >= %.4f mm\n",
      GetParam().c_str(), alone, background);
  EXPECT_GE(alone, 3.0);
  EXPECT_GE(background, 3.0);
}

TEST_P(LipContactBar, MouthCloseAloneDoesNotCross) {
  double lo = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 20; ++k) {
    std::vector<float> w(kArkitCount, 0.0f);
    w[assets::kMouthClose] = 0.05f * static_cast<float>(k);
    const Gaps g = Measure(w, false);
    lo = std::min({lo, g.seam.lo, g.anchors.lo});
  }
  std::printf("%s mouthClose 0..1 alone: smallest gap %.4f mm\n", GetParam().c_str(), lo);
  EXPECT_GE(lo, -0.1);
}

TEST_P(LipContactBar, NoCombinationCrosses) {
  using namespace assets;
  Range all, raw;
  auto check = [&](const std::vector<float>& w) {
    const Gaps g = Measure(w, false);
    all.Add(std::min(g.seam.lo, g.anchors.lo));
    raw.Add(Measure(w, true).seam.lo);
  };
  std::mt19937_64 rng(181818);
  for (int i = 0; i < kFullRandom; ++i) {
    std::vector<float> w(kArkitCount);
    for (float& x : w) x = static_cast<float>(Uniform(&rng));
    check(w);
    // And mouthClose beyond jawOpen.
    w[kJawOpen] *= static_cast<float>(Uniform(&rng));
    w[kMouthClose] = static_cast<float>(1.0 - 0.5 * Uniform(&rng));
    check(w);
  }
  std::printf("%s random full range (%d frames): smallest gap %.4f mm (raw %.4f mm)\n",
              GetParam().c_str(), 2 * kFullRandom, all.lo, raw.lo);
  EXPECT_GE(all.lo, -0.1);
}

// The rows beside the seam stay on their side when mouthClose (alone or
// beyond jawOpen) pushes the lower lip up: no lower-lip row above the upper
// seam point of its column, no upper-lip row below the lower one.
TEST_P(LipContactBar, NeighbourhoodDoesNotCross) {
  double lower_above = -1e9, upper_below = -1e9;
  for (int k = 0; k <= 10; ++k)
    for (float jo : {0.0f, 0.25f, 0.5f}) {
      std::vector<float> w(kArkitCount, 0.0f);
      w[assets::kMouthClose] = 0.1f * static_cast<float>(k);
      w[assets::kJawOpen] = jo;
      Measure(w, false);
      const glm::vec3 n = contact_.direction;
      for (const auto& e : contact_.influence) {
        const auto& pr = contact_.pairs[e.pair];
        if (e.vertex == pr[0] || e.vertex == pr[1]) continue;
        const glm::vec3 p = frame_.positions[e.vertex];
        if (e.side == 1)
          lower_above = std::max(lower_above, 1e3 * glm::dot(p - frame_.positions[pr[0]], n));
        else
          upper_below = std::max(upper_below, 1e3 * glm::dot(frame_.positions[pr[1]] - p, n));
      }
    }
  std::printf(
      "%s mouthClose sweep: lower rows at most %.4f mm above the upper seam, upper rows at "
      "most %.4f mm below the lower seam\n",
      GetParam().c_str(), lower_above, upper_below);
  EXPECT_LT(lower_above, 0.0);
  EXPECT_LT(upper_below, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Builtin, LipContactBar, ::testing::ValuesIn(BuiltinAvatarNames()));

}  // namespace
}  // namespace ae
