#include "assets/realistic_expressions.h"

#include <algorithm>
#include <cmath>

#include "assets/arkit.h"
#include "decoder/error.h"

namespace ae {
namespace {

using namespace ae::assets;  // NOLINT: the ARKit indices

constexpr double kPi = 3.14159265358979323846;

// Latent factors, each standard normal in the stationary distribution.
enum Factor : int {
  kOpen,        // speech openness (jawOpen while talking)
  kSmile,       // smile, cheek and eye squint, dimples
  kPress,       // lip press (press, dimple, roll lower)
  kRoll,        // lip roll
  kShrug,       // chin raise: shrug upper and lower
  kPucker,      // pucker and funnel
  kBrowRaise,   // inner/outer brow up, eye wide
  kBrowLower,   // brow down
  kSquint,      // eye squint, lid baseline
  kSneer,       // nose sneer, upper lip up
  kJawSide,     // jaw left (+) / right (-)
  kMouthSide,   // mouth left (+) / right (-)
  kQuietJaw,    // jawOpen on quiet frames and inside bilabials
  kQuietClose,  // mouthClose on quiet frames
  kFactorCount,
};

// Bilabial closure duration, uniform in [min, max), s; and its mouthClose /
// jawOpen ratio (capture apps report mouthClose up to a little above
// jawOpen while the lips meet).
constexpr double kBilabialMinS = 0.08, kBilabialMaxS = 0.16;
constexpr double kBilabialMinK = 0.8, kBilabialMaxK = 1.3;
// Gaze: fixations are N(0, 0.22) horizontally and N(-0.2, 0.15) vertically
// (a phone held below the eyes: eyeLookDown ~0.2 most of the time), plus a
// drift of sd 0.02.
constexpr double kGazeSdH = 0.25, kGazeMeanV = -0.25, kGazeSdV = 0.15, kDriftSd = 0.02;

struct Latents {
  double z[kFactorCount] = {};
  double n[kArkitCount] = {};  // idiosyncratic, standard normal
  double talk = 0;             // 0 quiet .. 1 talking
  double bilabial = 0;         // closure envelope, 0..1
  double bilabial_k = 1;       // mouthClose / jawOpen inside the closure
  double blink = 0;            // lid envelope, 0..1
  bool gaze = true;            // false: every eyeLook* channel is 0
  double gaze_h = 0, gaze_v = 0;
};

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

// Blink lid envelope at phase p in [0, 1): closes in the first 40%, opens in
// the remaining 60% (sin^2 / cos^2 ramps, written with std::cos only).
double BlinkEnvelope(double p) {
  if (p < 0.4) return 0.5 * (1 - std::cos(kPi * p / 0.4));
  return 0.5 * (1 + std::cos(kPi * (p - 0.4) / 0.6));
}

// Bilabial closure envelope sin^2(pi p), p in [0, 1).
double BilabialEnvelope(double p) { return 0.5 * (1 - std::cos(2 * kPi * p)); }

// The calibration (issue 18's capture): medians mouthShrugUpper 0.48,
// mouthRollLower 0.19, mouthPucker 0.16 are the bases of symmetric terms;
// jawOpen: talking N(0.25, 0.12), quiet N(0.035, 0.01) (0.02-0.05);
// mouthClose quiet N(0.075, 0.02) (0.04-0.11); upperUp/lowerDown 0.085 with
// sd ~0.01, rising a little only with a wide jaw; the other bases put ~15 channels
// above 0.2 per frame (tests/assets/realistic_expressions_test.cpp).
std::vector<float> Compose(const Latents& l) {
  const double* z = l.z;
  const double* n = l.n;
  double w[kArkitCount];
  for (double& v : w) v = 0.0;
  // Lips and jaw first: other channels read the jaw.
  const double e = l.bilabial;
  const double jaw_closed = 0.07 + 0.015 * z[kQuietJaw];
  double jaw = l.talk * (0.29 + 0.13 * z[kOpen]) + (1 - l.talk) * (0.035 + 0.01 * z[kQuietJaw]);
  jaw = Clamp01((1 - e) * jaw + e * jaw_closed);
  double close =
      l.talk * (0.03 + 0.015 * n[kMouthClose]) + (1 - l.talk) * (0.075 + 0.02 * z[kQuietClose]);
  close = (1 - e) * close + e * l.bilabial_k * jaw_closed;
  w[kJawOpen] = jaw;
  w[kMouthClose] = close;
  const double wide_jaw = std::max(0.0, jaw - 0.29);
  w[kJawForward] = 0.06 + 0.03 * n[kJawForward];
  w[kJawLeft] = 0.03 + 0.03 * z[kJawSide] + 0.02 * n[kJawLeft];
  w[kJawRight] = 0.03 - 0.03 * z[kJawSide] + 0.02 * n[kJawRight];
  w[kMouthFunnel] = 0.07 + 0.05 * z[kPucker] + 0.03 * n[kMouthFunnel];
  w[kMouthPucker] = 0.16 + 0.09 * z[kPucker] + 0.04 * n[kMouthPucker];
  w[kMouthLeft] = 0.03 + 0.03 * z[kMouthSide] + 0.02 * n[kMouthLeft];
  w[kMouthRight] = 0.03 - 0.03 * z[kMouthSide] + 0.02 * n[kMouthRight];
  w[kMouthRollLower] = 0.19 + 0.09 * z[kRoll] + 0.04 * z[kPress] + 0.04 * n[kMouthRollLower];
  w[kMouthRollUpper] = 0.08 + 0.05 * z[kRoll] + 0.03 * n[kMouthRollUpper];
  w[kMouthShrugLower] = 0.30 + 0.10 * z[kShrug] + 0.05 * n[kMouthShrugLower];
  w[kMouthShrugUpper] = 0.48 + 0.12 * z[kShrug] + 0.05 * n[kMouthShrugUpper];
  w[kCheekPuff] = 0.04 + 0.03 * n[kCheekPuff];
  w[kBrowInnerUp] = 0.24 + 0.10 * z[kBrowRaise] + 0.05 * n[kBrowInnerUp];
  w[kTongueOut] = 0.01 * n[kTongueOut];
  // Left/right pairs: shared loadings, own noise.
  const int pairs[][2] = {
      {kEyeSquintLeft, kEyeSquintRight},       {kEyeWideLeft, kEyeWideRight},
      {kMouthSmileLeft, kMouthSmileRight},     {kMouthFrownLeft, kMouthFrownRight},
      {kMouthDimpleLeft, kMouthDimpleRight},   {kMouthStretchLeft, kMouthStretchRight},
      {kMouthPressLeft, kMouthPressRight},     {kMouthLowerDownLeft, kMouthLowerDownRight},
      {kMouthUpperUpLeft, kMouthUpperUpRight}, {kBrowDownLeft, kBrowDownRight},
      {kBrowOuterUpLeft, kBrowOuterUpRight},   {kCheekSquintLeft, kCheekSquintRight},
      {kNoseSneerLeft, kNoseSneerRight},       {kEyeBlinkLeft, kEyeBlinkRight}};
  for (const auto& pair : pairs) {
    for (const int c : pair) {
      double v = 0;
      switch (pair[0]) {
        case kEyeSquintLeft:
          v = 0.28 + 0.10 * z[kSquint] + 0.06 * z[kSmile] + 0.05 * n[c];
          break;
        case kEyeWideLeft:
          v = 0.04 + 0.04 * z[kBrowRaise] + 0.03 * n[c];
          break;
        case kMouthSmileLeft:
          v = 0.17 + 0.12 * z[kSmile] + 0.04 * n[c];
          break;
        case kMouthFrownLeft:
          v = 0.06 - 0.03 * z[kSmile] + 0.04 * n[c];
          break;
        case kMouthDimpleLeft:
          v = 0.22 + 0.06 * z[kSmile] + 0.05 * z[kPress] + 0.05 * n[c];
          break;
        case kMouthStretchLeft:
          v = 0.16 + 0.05 * z[kSmile] + 0.05 * n[c] + 0.05 * l.talk;
          break;
        case kMouthPressLeft:
          v = 0.24 + 0.09 * z[kPress] + 0.05 * n[c] + 0.25 * e;
          break;
        case kMouthLowerDownLeft:
          v = 0.085 + 0.008 * n[c] + 0.15 * wide_jaw;
          break;
        case kMouthUpperUpLeft:
          v = 0.085 + 0.008 * n[c] + 0.08 * wide_jaw + 0.015 * z[kSneer];
          break;
        case kBrowDownLeft:
          v = 0.14 + 0.08 * z[kBrowLower] + 0.04 * n[c];
          break;
        case kBrowOuterUpLeft:
          v = 0.12 + 0.08 * z[kBrowRaise] + 0.04 * n[c];
          break;
        case kCheekSquintLeft:
          v = 0.21 + 0.08 * z[kSmile] + 0.04 * z[kSquint] + 0.04 * n[c];
          break;
        case kNoseSneerLeft:
          v = 0.17 + 0.06 * z[kSneer] + 0.04 * n[c];
          break;
        case kEyeBlinkLeft: {
          const double lid = Clamp01(0.16 + 0.04 * z[kSquint] + 0.05 * n[c]);
          v = lid + (1 - lid) * l.blink;
          break;
        }
        default:
          break;
      }
      w[c] = v;
    }
  }
  // Conjugate gaze (the ExpressionSampler convention).
  if (l.gaze) {
    const double h = l.gaze_h, v = l.gaze_v;
    if (h > 0) {
      w[kEyeLookOutLeft] = w[kEyeLookInRight] = h;
    } else {
      w[kEyeLookInLeft] = w[kEyeLookOutRight] = -h;
    }
    if (v > 0) {
      w[kEyeLookUpLeft] = w[kEyeLookUpRight] = v;
    } else {
      w[kEyeLookDownLeft] = w[kEyeLookDownRight] = -v;
    }
  }
  std::vector<float> out(kArkitCount);
  for (int c = 0; c < kArkitCount; ++c) out[c] = static_cast<float>(Clamp01(w[c]));
  return out;
}

// A smoothed Ornstein-Uhlenbeck process sampled every dt: x is an AR(1) with
// unit variance and coefficient a = exp(-dt / tau1), y a first-order low-pass
// of x (b = exp(-dt / tau2)); value() = y / sd(y), so the stationary marginal
// is N(0, 1). Exact discrete-time moments: var(y) = (1-b)^2 (1+ab) /
// ((1-b^2)(1-ab)), cov(x, y) = (1-b) / (1-ab); Start draws (x, y) from them.
class SmoothOu {
 public:
  SmoothOu(double tau1, double tau2, double dt)
      : a_(std::exp(-dt / tau1)), b_(std::exp(-dt / tau2)) {
    var_y_ = (1 - b_) * (1 - b_) * (1 + a_ * b_) / ((1 - b_ * b_) * (1 - a_ * b_));
    cov_ = (1 - b_) / (1 - a_ * b_);
    scale_ = 1.0 / std::sqrt(var_y_);
  }
  void Start(ExpressionSampler& r) {
    x_ = r.Normal();
    const double u = r.Normal();
    y_ = cov_ * x_ + std::sqrt(std::max(0.0, var_y_ - cov_ * cov_)) * u;
  }
  void Step(ExpressionSampler& r) {
    x_ = a_ * x_ + std::sqrt(1 - a_ * a_) * r.Normal();
    y_ = b_ * y_ + (1 - b_) * x_;
  }
  double value() const { return y_ * scale_; }

 private:
  double a_, b_, var_y_ = 1, cov_ = 0, scale_ = 1;
  double x_ = 0, y_ = 0;
};

// One event at a time (a blink, a bilabial): started with a per-frame hazard
// while idle, lasting a uniform duration. A realised rate r with mean
// duration d needs the hazard r / (1 - r d) while idle.
struct EventTrack {
  bool active = false;
  double phase = 0, step = 0, k = 1;
};

}  // namespace

std::string RealisticExpressionOptions::Validate() const {
  const double bilabial_mean = 0.5 * (kBilabialMinS + kBilabialMaxS);
  if (!(talking_fraction > 0 && talking_fraction < 1))
    return "talking_fraction = " + std::to_string(talking_fraction) + ": must be in (0, 1)";
  if (!(talk_run_s > 0)) return "talk_run_s = " + std::to_string(talk_run_s) + ": must be > 0";
  if (!(bilabials_per_s >= 0 && bilabials_per_s * bilabial_mean < 1))
    return "bilabials_per_s = " + std::to_string(bilabials_per_s) +
           ": must be in [0, 1 / mean closure duration 0.12 s)";
  if (!(blink_min_s > 0 && blink_max_s >= blink_min_s && blink_max_s <= 2))
    return "blink_min_s, blink_max_s = " + std::to_string(blink_min_s) + ", " +
           std::to_string(blink_max_s) + ": must satisfy 0 < min <= max <= 2";
  if (!(blinks_per_min >= 0 && blinks_per_min / 60 * 0.5 * (blink_min_s + blink_max_s) < 1))
    return "blinks_per_min = " + std::to_string(blinks_per_min) +
           ": must be >= 0 and leave time between blinks";
  if (!(fixation_min_s > 0 && fixation_max_s >= fixation_min_s))
    return "fixation_min_s, fixation_max_s = " + std::to_string(fixation_min_s) + ", " +
           std::to_string(fixation_max_s) + ": must satisfy 0 < min <= max";
  if (!(saccade_s > 0 && saccade_s < fixation_min_s))
    return "saccade_s = " + std::to_string(saccade_s) + ": must be in (0, fixation_min_s)";
  return "";
}

RealisticExpressions::RealisticExpressions(uint64_t seed, const RealisticExpressionOptions& options)
    : rng_(seed), options_(options) {
  if (std::string p = options_.Validate(); !p.empty()) throw UsageError(p);
}

std::vector<float> RealisticExpressions::Next(bool* talking) {
  const RealisticExpressionOptions& o = options_;
  Latents l;
  for (double& z : l.z) z = rng_.Normal();
  for (double& n : l.n) n = rng_.Normal();
  const bool talk = rng_.Uniform() < o.talking_fraction;
  l.talk = talk ? 1.0 : 0.0;
  // Share of talking time inside a closure = rate x mean duration.
  const double bilabial_share = o.bilabials_per_s * 0.5 * (kBilabialMinS + kBilabialMaxS);
  if (talk && rng_.Uniform() < bilabial_share) {
    l.bilabial = BilabialEnvelope(rng_.Uniform());
    l.bilabial_k = rng_.Uniform(kBilabialMinK, kBilabialMaxK);
  }
  const double blink_share = o.blinks_per_min / 60 * 0.5 * (o.blink_min_s + o.blink_max_s);
  if (rng_.Uniform() < blink_share) l.blink = BlinkEnvelope(rng_.Uniform());
  const double h = kGazeSdH * rng_.Normal();
  const double v = kGazeMeanV + kGazeSdV * rng_.Normal();
  const double dh = kDriftSd * rng_.Normal();
  const double dv = kDriftSd * rng_.Normal();
  l.gaze_h = h + dh;
  l.gaze_v = v + dv;
  if (talking) *talking = talk;
  return Compose(l);
}

ExpressionTake RealisticExpressions::Sequence(int frames, double fps) {
  return Generate(frames, fps, false);
}

std::vector<float> RealisticExpressions::Background(int frames, double fps) {
  return Generate(frames, fps, true).weights;
}

ExpressionTake RealisticExpressions::Generate(int frames, double fps, bool background) {
  if (frames < 1) throw UsageError("frames = " + std::to_string(frames) + ": must be >= 1");
  if (!(fps > 0 && std::isfinite(fps)))
    throw UsageError("fps = " + std::to_string(fps) + ": must be > 0");
  const RealisticExpressionOptions& o = options_;
  const double dt = 1.0 / fps;
  ExpressionTake take;
  take.frames = frames;
  take.fps = fps;
  take.weights.reserve(static_cast<size_t>(frames) * kArkitCount);
  take.blink.assign(frames, 0);
  take.saccade.assign(frames, 0);
  take.talking.assign(frames, 0);

  std::vector<SmoothOu> factors;
  for (int k = 0; k < kFactorCount; ++k) {
    if (k == kOpen)
      factors.emplace_back(0.10, 0.03, dt);
    else if (k == kQuietJaw || k == kQuietClose)
      factors.emplace_back(0.8, 0.1, dt);
    else
      factors.emplace_back(1.5, 0.15, dt);
  }
  std::vector<SmoothOu> noise(kArkitCount, SmoothOu(0.4, 0.06, dt));
  SmoothOu drift_h(0.5, 0.05, dt), drift_v(0.5, 0.05, dt);
  for (SmoothOu& f : factors) f.Start(rng_);
  for (SmoothOu& f : noise) f.Start(rng_);
  drift_h.Start(rng_);
  drift_v.Start(rng_);

  // Talking state: exponential runs, mean talk_run_s talking and
  // talk_run_s (1 - f) / f quiet, so the stationary share is f.
  const double quiet_run = o.talk_run_s * (1 - o.talking_fraction) / o.talking_fraction;
  const double p_stop_talk = 1 - std::exp(-dt / o.talk_run_s);
  const double p_start_talk = 1 - std::exp(-dt / quiet_run);
  const double talk_alpha = 1 - std::exp(-dt / 0.08);
  bool talking = background ? false : rng_.Uniform() < o.talking_fraction;
  double talk = talking ? 1.0 : 0.0;

  const double bilabial_mean = 0.5 * (kBilabialMinS + kBilabialMaxS);
  const double blink_mean = 0.5 * (o.blink_min_s + o.blink_max_s);
  const double blink_rate = o.blinks_per_min / 60;
  const double bilabial_hazard = o.bilabials_per_s / (1 - o.bilabials_per_s * bilabial_mean);
  const double blink_hazard = blink_rate / (1 - blink_rate * blink_mean);
  const double p_bilabial = 1 - std::exp(-dt * bilabial_hazard);
  const double p_blink = 1 - std::exp(-dt * blink_hazard);
  EventTrack bilabial, blink;
  // Frame 0 starts inside an event with the event's share of time, at a
  // uniform phase (as Next() draws it).
  if (!background && talking && rng_.Uniform() < o.bilabials_per_s * bilabial_mean) {
    bilabial.active = true;
    bilabial.phase = rng_.Uniform();
    const double d = rng_.Uniform(kBilabialMinS, kBilabialMaxS);
    bilabial.step = dt / d;
    bilabial.k = rng_.Uniform(kBilabialMinK, kBilabialMaxK);
  }
  if (!background && rng_.Uniform() < blink_rate * blink_mean) {
    blink.active = true;
    blink.phase = rng_.Uniform();
    const double d = rng_.Uniform(o.blink_min_s, o.blink_max_s);
    blink.step = dt / d;
  }

  // Gaze: fixation targets, travel between them over `travel` frames.
  const int travel = std::max(1, static_cast<int>(std::lround(o.saccade_s * fps)));
  double from_h = kGazeSdH * rng_.Normal();
  double from_v = kGazeMeanV + kGazeSdV * rng_.Normal();
  double to_h = from_h, to_v = from_v;
  int travel_left = 0;
  double hold = rng_.Uniform(0.0, o.fixation_max_s);  // residual fixation at t = 0

  for (int t = 0; t < frames; ++t) {
    if (t > 0) {
      for (SmoothOu& f : factors) f.Step(rng_);
      for (SmoothOu& f : noise) f.Step(rng_);
      drift_h.Step(rng_);
      drift_v.Step(rng_);
      if (!background) {
        const double u = rng_.Uniform();
        if (talking ? u < p_stop_talk : u < p_start_talk) talking = !talking;
      }
      talk += ((talking ? 1.0 : 0.0) - talk) * talk_alpha;
      // Events advance; a track idle since the last frame may start one (so
      // two events never touch).
      bool idle[2];
      int i = 0;
      for (EventTrack* ev : {&bilabial, &blink}) {
        idle[i++] = !ev->active;
        if (!ev->active) continue;
        ev->phase += ev->step;
        if (ev->phase >= 1) ev->active = false;
      }
      if (!background) {
        if (idle[0] && talking && rng_.Uniform() < p_bilabial) {
          bilabial.active = true;
          bilabial.phase = 0;
          const double d = rng_.Uniform(kBilabialMinS, kBilabialMaxS);
          bilabial.step = dt / d;
          bilabial.k = rng_.Uniform(kBilabialMinK, kBilabialMaxK);
        }
        if (idle[1] && rng_.Uniform() < p_blink) {
          blink.active = true;
          blink.phase = 0;
          const double d = rng_.Uniform(o.blink_min_s, o.blink_max_s);
          blink.step = dt / d;
        }
      }
      hold -= dt;
      if (travel_left > 0) {
        --travel_left;
      } else if (hold <= 0) {
        from_h = to_h;
        from_v = to_v;
        to_h = kGazeSdH * rng_.Normal();
        to_v = kGazeMeanV + kGazeSdV * rng_.Normal();
        travel_left = travel;
        hold = rng_.Uniform(o.fixation_min_s, o.fixation_max_s);
      }
    }
    Latents l;
    for (int k = 0; k < kFactorCount; ++k) l.z[k] = factors[k].value();
    for (int c = 0; c < kArkitCount; ++c) l.n[c] = noise[c].value();
    l.talk = talk;
    if (bilabial.active) {
      l.bilabial = BilabialEnvelope(bilabial.phase);
      l.bilabial_k = bilabial.k;
    }
    if (blink.active) {
      l.blink = BlinkEnvelope(blink.phase);
      take.blink[t] = 1;
    }
    double h = to_h, v = to_v;
    if (travel_left > 0) {
      // Smoothstep from the old fixation to the new one: the k-th travel
      // frame (k = 1..travel) is k / travel of the way, the last arrives.
      const double s = static_cast<double>(travel - travel_left + 1) / travel;
      const double g = s * s * (3 - 2 * s);
      h = from_h + (to_h - from_h) * g;
      v = from_v + (to_v - from_v) * g;
      take.saccade[t] = 1;
    }
    l.gaze = !background;
    l.gaze_h = h + kDriftSd * drift_h.value();
    l.gaze_v = v + kDriftSd * drift_v.value();
    take.talking[t] = talking ? 1 : 0;
    const std::vector<float> w = Compose(l);
    take.weights.insert(take.weights.end(), w.begin(), w.end());
  }
  return take;
}

}  // namespace ae
