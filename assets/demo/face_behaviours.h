// Non-speech facial behaviour for the demo sequences, each added onto a
// (frames x 52) ARKit coefficient buffer at 100 Hz (values may exceed 1
// until the caller clamps). All randomness comes from the DemoRng passed in.
#pragma once

#include <string>
#include <vector>

#include "assets/demo/demo_rng.h"

namespace ae::demo {

// A behaviour placed on the timeline, [start_frame, end_frame), for the
// sequence's phonemes JSON.
struct BehaviourEvent {
  std::string type;
  int start_frame = 0;
  int end_frame = 0;
};

// Blinks on both eyes: onsets 2-6 s apart (uniform), the first 0.5-3 s in;
// each 150 ms: 50 ms closing (smoothstep) to eyeBlink = 1, held 20 ms, 80 ms
// opening.
void AddBlinks(DemoRng& rng, int frames, std::vector<float>& coeffs,
               std::vector<BehaviourEvent>& events);

enum class GazeStyle {
  kReading,       // lines of 4-6 left-to-right fixations (200-350 ms) below
                  // the camera, with a return sweep per line
  kConversation,  // fixations 0.5-2.5 s, 75 % near the camera, 25 % aversions
};

// Conjugate gaze on the eyeLook* coefficients: fixations joined by saccades,
// 40 ms smoothstep transitions. Yaw > 0 looks to the subject's left
// (eyeLookOutLeft + eyeLookInRight), pitch > 0 up (eyeLookUp*).
void AddGaze(DemoRng& rng, GazeStyle style, int frames, std::vector<float>& coeffs);

// Smile: `level` is a per-frame target in [0, 1] (piecewise constant as
// scripted), Gaussian-smoothed (sigma 120 ms) into mouthSmile* (a 5 %
// left/right asymmetry), cheekSquint* 0.45, eyeSquint* 0.25 and mouthDimple*
// 0.15 of it.
void AddSmile(const std::vector<float>& level, std::vector<float>& coeffs);

// Laughter over [start, end): "ha" pulses at 4-5.5 Hz, jawOpen 0.10-0.30
// oscillating with mouthSmile* ~0.85, cheekSquint* 0.6, eyeSquint* 0.45 and
// a little mouthUpperUp*, under a 100 ms attack and a decay to 40 % by the
// end. Adds the matching breathy "h" noise bursts to `audio` (16 kHz, int16
// scale, peak `peak`) and returns the pulse rate in Hz.
double AddLaugh(DemoRng& rng, int start, int end, std::vector<float>& coeffs,
                std::vector<float>& audio, int sample_rate, float peak);

// Brow raise from `start`: 120 ms attack, 350-700 ms hold, 300 ms release;
// browInnerUp = amp, browOuterUp* = 0.8 amp, eyeWide* = 0.15 amp. Returns
// the end frame.
int AddBrowRaise(DemoRng& rng, int start, float amp, int frames, std::vector<float>& coeffs);

enum class SilentMouth {
  kPucker,  // mouthPucker ~0.7 with a slow mouthLeft/Right drift: lips closed
  kFunnel,  // mouthFunnel ~0.45, jawOpen 0.08: lips open in an "o"
  kPress,   // mouthPress* ~0.6, mouthRollLower 0.25, mouthRollUpper 0.15,
            // browDown* 0.2 (a thinking press): lips closed
};

const char* SilentMouthName(SilentMouth m);

// A mouth movement without sound over [start, end): 150 ms ease in, 200 ms
// ease out, a +-10 % 1.2 Hz modulation while held.
void AddSilentMouth(DemoRng& rng, SilentMouth kind, int start, int end, std::vector<float>& coeffs);

}  // namespace ae::demo
