// Realistic ARKit-52 expressions: what a phone face-capture app records of a
// person talking and making faces (issue 18), for training and benching the
// landmark detector and as background activation for demo GT.
//
// Captures do not look like ExpressionSampler's sparse actions: about 15
// channels sit above 0.2 in every frame (mouthShrugUpper median 0.48,
// mouthRollLower 0.19, mouthPucker 0.16, eyeSquint, eyeLookDown, the presses
// and dimples ~0.2), mouthUpperUp/mouthLowerDown stay at 0.08-0.09, and the
// jaw alternates between quiet frames (jawOpen 0.02-0.05 with mouthClose
// 0.04-0.11 beside it, so mouthClose > jawOpen there) and speech (jawOpen
// median 0.16 overall), with bilabial closures (mouthClose ~ jawOpen) in it.
//
// Model: every channel c is
//   w_c = clamp(base_c + sum_k load_ck z_k + sd_c n_c, 0, 1)
// with standard-normal latent factors z_k (speech openness, smile, lip press,
// lip roll, shrug, pucker/funnel, brow raise, brow lower, squint, sneer, jaw
// and mouth side shift, quiet jaw, quiet mouthClose) and an idiosyncratic
// standard normal n_c per channel (left/right pairs share loadings, not
// noise). On top: a quiet/talking state (jawOpen and mouthClose take the
// state's terms, blended by a 0..1 talking weight), bilabial closures while
// talking (jawOpen pulled to ~0.07 and mouthClose = k * jawOpen, k in
// [0.8, 1.3], press raised), blinks (eyeBlink -> 1 along a 40% close / 60%
// open sin^2 envelope), and conjugate gaze (eyeLook*: horizontal h > 0 =
// subject's left, left eye Out + right eye In; vertical v > 0 up) that holds
// a fixation and steps (saccades). The constants are in the .cpp with the
// capture numbers they are calibrated to.
//
// Deterministic for a seed on every platform: ExpressionSampler's uniforms
// (std::mt19937_64, top 53 bits) and its Box-Muller normals (std::log,
// std::cos, std::sqrt); no std::*_distribution. Single-threaded; one object
// per stream.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "assets/expression_sampler.h"

namespace ae {

struct RealisticExpressionOptions {
  double talking_fraction = 0.65;  // stationary share of talking frames, (0, 1)
  double talk_run_s = 2.5;         // mean talking run, s (quiet runs follow from the fraction)
  double bilabials_per_s = 1.5;    // bilabial closures per talking second (realised rate)
  double blinks_per_min = 17.0;    // realised blink rate
  double blink_min_s = 0.15, blink_max_s = 0.25;      // blink duration, uniform
  double fixation_min_s = 0.3, fixation_max_s = 1.0;  // time between saccades, uniform
  double saccade_s = 0.04;                            // eye travel of one saccade

  std::string Validate() const;
};

// A temporal take: T frames at `fps`.
struct ExpressionTake {
  int frames = 0;
  double fps = 0;
  std::vector<float> weights;    // T x 52, row-major, assets/arkit.h order, each in [0, 1]
  std::vector<uint8_t> blink;    // T: 1 on frames inside a blink
  std::vector<uint8_t> saccade;  // T: 1 on frames where the gaze travels to a new fixation
  std::vector<uint8_t> talking;  // T: 1 on frames of the talking state
};

class RealisticExpressions {
 public:
  // Throws ae::Error(kUsage) naming the bad option.
  explicit RealisticExpressions(uint64_t seed, const RealisticExpressionOptions& options = {});

  // One frame from the stationary distribution (independent of the previous
  // ones): 52 weights in assets/arkit.h order. `talking` (optional) receives
  // the frame's state.
  std::vector<float> Next(bool* talking = nullptr);

  // A take at `fps` Hz whose every frame has the stationary distribution of
  // Next(): latents are smoothed Ornstein-Uhlenbeck processes (an AR(1) with
  // time constant tau1, then a first-order low-pass with tau2, rescaled to
  // unit variance; speech openness tau1 = 0.10 s / tau2 = 0.03 s, the
  // expression factors 1.5 s / 0.15 s, quiet jaw/close 0.8 s / 0.1 s, channel
  // noise 0.4 s / 0.06 s), the state is a two-state Markov chain with
  // exponential runs whose 0..1 weight is low-passed (tau 0.08 s), bilabials
  // and blinks are events (durations 0.08-0.16 s and blink_min_s..max_s),
  // and the gaze holds fixations of fixation_min_s..max_s joined by
  // smoothstep travels of saccade_s (at least one frame). frames >= 1,
  // fps > 0, else ae::Error(kUsage).
  ExpressionTake Sequence(int frames, double fps);

  // The always-present small activations alone, T x 52 row-major: Sequence
  // held in the quiet state, without blinks (eyeBlink keeps its baseline),
  // with every eyeLook* channel 0 (no gaze). Meant to be added to clean GT
  // curves that carry their own speech, blinks and gaze.
  std::vector<float> Background(int frames, double fps);

 private:
  ExpressionTake Generate(int frames, double fps, bool background);

  ExpressionSampler rng_;
  RealisticExpressionOptions options_;
};

}  // namespace ae
