#include "assets/expression_sampler.h"

#include <algorithm>
#include <cmath>

#include "assets/arkit.h"

namespace ae {

using namespace ae::assets;  // NOLINT: the ARKit indices

double ExpressionSampler::Uniform() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

double ExpressionSampler::Normal() {
  constexpr double kTwoPi = 6.283185307179586476925;
  const double u1 = 1.0 - Uniform();  // (0, 1]: the log is finite
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

std::vector<float> ExpressionSampler::Next() {
  std::vector<double> w(kArkitCount, 0.0);
  auto both = [&](int left, int right, double v, double asym) {
    w[left] += v * (1.0 + asym);
    w[right] += v * (1.0 - asym);
  };
  // Draws the amount in [lo, hi), then the asymmetry in [-asym, asym): two
  // statements, because the order of evaluation of call arguments is
  // unspecified and would make the sequence compiler-dependent.
  auto both_random = [&](int left, int right, double lo, double hi, double asym) {
    const double v = Uniform(lo, hi);
    const double a = Uniform(-asym, asym);
    both(left, right, v, a);
  };
  // Speech viseme (or rest).
  if (Uniform() < 0.65) {
    const double a = Uniform(0.4, 1.0);
    switch (Index(7)) {
      case 0:  // bilabial m/b/p: lips closed, jaw a little open
        w[kJawOpen] += 0.12 * a;
        w[kMouthClose] += 0.12 * a;
        both(kMouthPressLeft, kMouthPressRight, 0.4 * a, Uniform(-0.1, 0.1));
        break;
      case 1:  // open vowel "aa"
        w[kJawOpen] += 0.55 * a;
        both(kMouthLowerDownLeft, kMouthLowerDownRight, 0.3 * a, Uniform(-0.1, 0.1));
        both(kMouthUpperUpLeft, kMouthUpperUpRight, 0.15 * a, Uniform(-0.1, 0.1));
        break;
      case 2:  // rounded "oo"
        w[kMouthFunnel] += 0.45 * a;
        w[kMouthPucker] += 0.5 * a;
        w[kJawOpen] += 0.12 * a;
        break;
      case 3:  // spread "ee"
        both(kMouthStretchLeft, kMouthStretchRight, 0.4 * a, Uniform(-0.1, 0.1));
        both(kMouthSmileLeft, kMouthSmileRight, 0.2 * a, Uniform(-0.1, 0.1));
        w[kJawOpen] += 0.15 * a;
        break;
      case 4:  // labiodental f/v
        w[kMouthRollLower] += 0.6 * a;
        both(kMouthUpperUpLeft, kMouthUpperUpRight, 0.25 * a, 0.0);
        w[kJawOpen] += 0.05 * a;
        break;
      case 5:  // dental "th"
        w[kJawOpen] += 0.2 * a;
        w[kTongueOut] += 0.35 * a;
        break;
      default:  // mid vowel "eh"
        w[kJawOpen] += 0.3 * a;
        both(kMouthLowerDownLeft, kMouthLowerDownRight, 0.2 * a, Uniform(-0.1, 0.1));
        w[kMouthShrugUpper] += 0.15 * a;
        break;
    }
  }
  // Smile, with the cheeks and lower lids that come with it.
  if (Uniform() < 0.35) {
    const double s = Uniform(0.25, 0.9), asym = Uniform(-0.15, 0.15);
    both(kMouthSmileLeft, kMouthSmileRight, s, asym);
    both(kCheekSquintLeft, kCheekSquintRight, 0.5 * s, asym);
    both(kEyeSquintLeft, kEyeSquintRight, 0.3 * s, asym);
    w[kMouthDimpleLeft] += 0.15 * s * Uniform();
    w[kMouthDimpleRight] += 0.15 * s * Uniform();
  } else if (Uniform() < 0.12) {
    both_random(kMouthFrownLeft, kMouthFrownRight, 0.2, 0.7, 0.15);
    w[kMouthShrugLower] += Uniform(0.0, 0.4);
  }
  // Blinks: full blinks sometimes, partial lid closure otherwise.
  if (Uniform() < 0.15) {
    both_random(kEyeBlinkLeft, kEyeBlinkRight, 0.6, 1.0, 0.05);
  } else {
    both_random(kEyeBlinkLeft, kEyeBlinkRight, 0.0, 0.2, 0.1);
  }
  if (Uniform() < 0.1) both(kEyeWideLeft, kEyeWideRight, Uniform(0.2, 0.7), 0.0);
  // Brows.
  const double brow = Uniform();
  if (brow < 0.2) {
    const double b = Uniform(0.3, 0.9);
    w[kBrowInnerUp] += b;
    both_random(kBrowOuterUpLeft, kBrowOuterUpRight, 0.4 * b, b, 0.15);
  } else if (brow < 0.35) {
    both_random(kBrowDownLeft, kBrowDownRight, 0.3, 0.8, 0.15);
  } else if (brow < 0.45) {
    w[kBrowInnerUp] += Uniform(0.2, 0.6);
  }
  // Conjugate gaze: h > 0 looks to the subject's left (+X): left eye out, right eye in.
  if (Uniform() < 0.7) {
    const double h = Uniform(-0.6, 0.6), v = Uniform(-0.45, 0.45);
    if (h > 0) {
      w[kEyeLookOutLeft] += h;
      w[kEyeLookInRight] += h;
    } else {
      w[kEyeLookInLeft] += -h;
      w[kEyeLookOutRight] += -h;
    }
    if (v > 0) {
      w[kEyeLookUpLeft] += v;
      w[kEyeLookUpRight] += v;
    } else {
      w[kEyeLookDownLeft] += -v;
      w[kEyeLookDownRight] += -v;
    }
  }
  // Occasional extras. Each draw is its own statement so the order of the
  // draws is explicit.
  auto one_of = [&](double p, int a, int b, double lo, double hi) {
    if (Uniform() >= p) return;
    const int which = Uniform() < 0.5 ? a : b;
    w[which] += Uniform(lo, hi);
  };
  one_of(0.08, kJawLeft, kJawRight, 0.1, 0.4);
  one_of(0.08, kMouthLeft, kMouthRight, 0.1, 0.5);
  one_of(0.05, kCheekPuff, kCheekPuff, 0.2, 0.7);
  if (Uniform() < 0.06) {
    const double v = Uniform(0.2, 0.6);
    both(kNoseSneerLeft, kNoseSneerRight, v, Uniform(-0.2, 0.2));
  }
  one_of(0.05, kJawForward, kJawForward, 0.1, 0.4);
  one_of(0.06, kMouthRollUpper, kMouthRollUpper, 0.1, 0.5);

  std::vector<float> out(kArkitCount);
  for (int i = 0; i < kArkitCount; ++i) out[i] = static_cast<float>(std::clamp(w[i], 0.0, 1.0));
  return out;
}

}  // namespace ae
