#include "assets/demo/face_behaviours.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "assets/arkit.h"
#include "assets/demo/curve_util.h"

namespace ae::demo {

using namespace ae::assets;  // NOLINT: the ARKit indices

namespace {

constexpr int kCount = kArkitCount;

int Frames(const std::vector<float>& coeffs) { return static_cast<int>(coeffs.size() / kCount); }

void Add(std::vector<float>& coeffs, int f, int k, double v) {
  coeffs[static_cast<size_t>(f) * kCount + k] += static_cast<float>(v);
}

double BlinkProfile(double tau_ms) {
  if (tau_ms < 0.0 || tau_ms >= 150.0) return 0.0;
  if (tau_ms < 50.0) return Smoothstep(tau_ms / 50.0);
  if (tau_ms < 70.0) return 1.0;
  return 1.0 - Smoothstep((tau_ms - 70.0) / 80.0);
}

struct Fixation {
  double start_ms, yaw, pitch;
};

}  // namespace

void AddBlinks(DemoRng& rng, int frames, std::vector<float>& coeffs,
               std::vector<BehaviourEvent>& events) {
  const double end_ms = frames * 10.0;
  for (double t = rng.Uniform(500.0, 3000.0); t + 150.0 < end_ms;
       t += rng.Uniform(2000.0, 6000.0)) {
    const int f0 = std::max(0, FirstFrameAtOrAfter(t));
    const int f1 = std::min(frames, FirstFrameAtOrAfter(t + 150.0));
    for (int f = f0; f < f1; ++f) {
      const double v = BlinkProfile(FrameCentreMs(f) - t);
      Add(coeffs, f, kEyeBlinkLeft, v);
      Add(coeffs, f, kEyeBlinkRight, v);
    }
    events.push_back({"blink", f0, f1});
  }
}

void AddGaze(DemoRng& rng, GazeStyle style, int frames, std::vector<float>& coeffs) {
  const double end_ms = frames * 10.0;
  std::vector<Fixation> fix;
  double t = 0.0;
  if (style == GazeStyle::kReading) {
    int line = 0;
    while (t < end_ms) {
      if (line > 0 && line % 3 == 0) {  // a glance up at the camera
        fix.push_back({t, rng.Uniform(-0.04, 0.04), rng.Uniform(-0.03, 0.03)});
        t += rng.Uniform(600.0, 1200.0);
      }
      const double pitch = rng.Uniform(-0.22, -0.12);
      const int n = 4 + static_cast<int>(rng.Uniform() * 3.0);
      for (int i = 0; i < n; ++i) {
        const double yaw = -0.28 + 0.56 * i / (n - 1) + rng.Uniform(-0.03, 0.03);
        const double p = pitch + rng.Uniform(-0.02, 0.02);
        fix.push_back({t, yaw, p});
        t += rng.Uniform(200.0, 350.0);
      }
      ++line;
    }
  } else {
    while (t < end_ms) {
      if (rng.Uniform() < 0.75) {
        const double yaw = rng.Uniform(-0.06, 0.06);
        const double pitch = rng.Uniform(-0.05, 0.05);
        fix.push_back({t, yaw, pitch});
      } else {
        const double side = rng.Uniform() < 0.5 ? -1.0 : 1.0;
        const double yaw = side * rng.Uniform(0.15, 0.4);
        const double pitch = rng.Uniform(-0.2, 0.25);
        fix.push_back({t, yaw, pitch});
      }
      t += rng.Uniform(500.0, 2500.0);
    }
  }
  size_t i = 0;
  for (int f = 0; f < frames; ++f) {
    const double tf = FrameCentreMs(f);
    while (i + 1 < fix.size() && fix[i + 1].start_ms <= tf) ++i;
    double yaw = fix[i].yaw, pitch = fix[i].pitch;
    if (i > 0) {  // 40 ms saccade from the previous fixation
      const double s = Smoothstep((tf - fix[i].start_ms) / 40.0);
      yaw = fix[i - 1].yaw + s * (fix[i].yaw - fix[i - 1].yaw);
      pitch = fix[i - 1].pitch + s * (fix[i].pitch - fix[i - 1].pitch);
    }
    if (yaw > 0.0) {
      Add(coeffs, f, kEyeLookOutLeft, yaw);
      Add(coeffs, f, kEyeLookInRight, yaw);
    } else {
      Add(coeffs, f, kEyeLookInLeft, -yaw);
      Add(coeffs, f, kEyeLookOutRight, -yaw);
    }
    if (pitch > 0.0) {
      Add(coeffs, f, kEyeLookUpLeft, pitch);
      Add(coeffs, f, kEyeLookUpRight, pitch);
    } else {
      Add(coeffs, f, kEyeLookDownLeft, -pitch);
      Add(coeffs, f, kEyeLookDownRight, -pitch);
    }
  }
}

void AddSmile(const std::vector<float>& level, std::vector<float>& coeffs) {
  const std::vector<float> s = GaussianSmooth(level, 12.0);
  const int frames = std::min(Frames(coeffs), static_cast<int>(s.size()));
  for (int f = 0; f < frames; ++f) {
    const double v = s[f];
    Add(coeffs, f, kMouthSmileLeft, 1.05 * v);
    Add(coeffs, f, kMouthSmileRight, 0.95 * v);
    Add(coeffs, f, kCheekSquintLeft, 0.45 * v);
    Add(coeffs, f, kCheekSquintRight, 0.45 * v);
    Add(coeffs, f, kEyeSquintLeft, 0.25 * v);
    Add(coeffs, f, kEyeSquintRight, 0.25 * v);
    Add(coeffs, f, kMouthDimpleLeft, 0.15 * v);
    Add(coeffs, f, kMouthDimpleRight, 0.15 * v);
  }
}

double AddLaugh(DemoRng& rng, int start, int end, std::vector<float>& coeffs,
                std::vector<float>& audio, int sample_rate, float peak) {
  const double rate_hz = rng.Uniform(4.0, 5.5);
  const double dur_ms = (end - start) * 10.0;
  auto envelope = [&](double tau) {
    if (tau < 0.0 || tau >= dur_ms) return 0.0;
    return Smoothstep(tau / 100.0) * Smoothstep((dur_ms - tau) / 150.0) *
           (1.0 - 0.6 * tau / dur_ms);
  };
  auto pulse = [&](double tau) {
    const double s = std::sin(M_PI * rate_hz * tau / 1000.0);
    return s * s;
  };
  for (int f = std::max(0, start); f < std::min(end, Frames(coeffs)); ++f) {
    const double tau = FrameCentreMs(f) - start * 10.0;
    const double a = envelope(tau), p = pulse(tau);
    Add(coeffs, f, kJawOpen, a * (0.10 + 0.20 * p));
    Add(coeffs, f, kMouthSmileLeft, 0.85 * a);
    Add(coeffs, f, kMouthSmileRight, 0.85 * a);
    Add(coeffs, f, kCheekSquintLeft, 0.6 * a);
    Add(coeffs, f, kCheekSquintRight, 0.6 * a);
    Add(coeffs, f, kEyeSquintLeft, 0.45 * a);
    Add(coeffs, f, kEyeSquintRight, 0.45 * a);
    Add(coeffs, f, kMouthUpperUpLeft, 0.1 * a * p);
    Add(coeffs, f, kMouthUpperUpRight, 0.1 * a * p);
  }
  // Breathy bursts: white noise band-passed by one-pole filters (high-pass
  // ~400 Hz, low-pass ~2.5 kHz), normalised to unit RMS, gated by the pulses.
  const int64_t s0 = static_cast<int64_t>(start) * sample_rate / 100;
  const int64_t s1 = std::min<int64_t>(static_cast<int64_t>(end) * sample_rate / 100,
                                       static_cast<int64_t>(audio.size()));
  if (s1 <= s0) return rate_hz;
  std::vector<double> noise(static_cast<size_t>(s1 - s0));
  const double a_lp = 1.0 - std::exp(-2.0 * M_PI * 2500.0 / sample_rate);
  const double a_hp = 1.0 - std::exp(-2.0 * M_PI * 400.0 / sample_rate);
  double lp = 0.0, hp_state = 0.0, sum2 = 0.0;
  for (double& n : noise) {
    lp += a_lp * (rng.Normal() - lp);
    hp_state += a_hp * (lp - hp_state);
    n = lp - hp_state;
    sum2 += n * n;
  }
  const double rms = std::sqrt(sum2 / noise.size());
  for (int64_t i = s0; i < s1; ++i) {
    const double tau = (i - s0) * 1000.0 / sample_rate;
    const double p = pulse(tau);
    audio[static_cast<size_t>(i)] +=
        static_cast<float>(peak / 3.0 * envelope(tau) * p * p * noise[i - s0] / rms);
  }
  return rate_hz;
}

int AddBrowRaise(DemoRng& rng, int start, float amp, int frames, std::vector<float>& coeffs) {
  const double hold = rng.Uniform(350.0, 700.0);
  const double dur = 120.0 + hold + 300.0;
  const int end = std::min(frames, start + static_cast<int>(std::ceil(dur / 10.0)));
  for (int f = std::max(0, start); f < end; ++f) {
    const double tau = FrameCentreMs(f) - start * 10.0;
    const double v = amp * (tau < 120.0 ? Smoothstep(tau / 120.0)
                                        : 1.0 - Smoothstep((tau - 120.0 - hold) / 300.0));
    Add(coeffs, f, kBrowInnerUp, v);
    Add(coeffs, f, kBrowOuterUpLeft, 0.8 * v);
    Add(coeffs, f, kBrowOuterUpRight, 0.8 * v);
    Add(coeffs, f, kEyeWideLeft, 0.15 * v);
    Add(coeffs, f, kEyeWideRight, 0.15 * v);
  }
  return end;
}

const char* SilentMouthName(SilentMouth m) {
  switch (m) {
    case SilentMouth::kPucker:
      return "pucker";
    case SilentMouth::kFunnel:
      return "funnel";
    case SilentMouth::kPress:
      return "press";
  }
  return "?";
}

void AddSilentMouth(DemoRng& rng, SilentMouth kind, int start, int end,
                    std::vector<float>& coeffs) {
  const double amp = rng.Uniform(0.85, 1.0);
  const double phase = rng.Uniform(0.0, 2.0 * M_PI);
  const double drift_phase = rng.Uniform(0.0, 2.0 * M_PI);
  const double dur = (end - start) * 10.0;
  for (int f = std::max(0, start); f < std::min(end, Frames(coeffs)); ++f) {
    const double tau = FrameCentreMs(f) - start * 10.0;
    const double v = amp * Smoothstep(tau / 150.0) * Smoothstep((dur - tau) / 200.0) *
                     (1.0 + 0.1 * std::sin(2.0 * M_PI * 1.2 * tau / 1000.0 + phase));
    switch (kind) {
      case SilentMouth::kPucker: {
        Add(coeffs, f, kMouthPucker, 0.7 * v);
        const double d = 0.15 * v * std::sin(2.0 * M_PI * 0.7 * tau / 1000.0 + drift_phase);
        Add(coeffs, f, d > 0.0 ? kMouthLeft : kMouthRight, std::abs(d));
        break;
      }
      case SilentMouth::kFunnel:
        Add(coeffs, f, kMouthFunnel, 0.45 * v);
        Add(coeffs, f, kJawOpen, 0.08 * v);
        break;
      case SilentMouth::kPress:
        Add(coeffs, f, kMouthPressLeft, 0.6 * v);
        Add(coeffs, f, kMouthPressRight, 0.6 * v);
        Add(coeffs, f, kMouthRollLower, 0.25 * v);
        Add(coeffs, f, kMouthRollUpper, 0.15 * v);
        Add(coeffs, f, kBrowDownLeft, 0.2 * v);
        Add(coeffs, f, kBrowDownRight, 0.2 * v);
        break;
    }
  }
}

}  // namespace ae::demo
