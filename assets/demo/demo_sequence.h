// Builds one demo sequence from its script: speech audio, ARKit-52 ground
// truth at 100 Hz and the phoneme/closure record.
#pragma once

#include <string>
#include <vector>

#include "assets/demo/demo_scripts.h"
#include "assets/demo/speech_audio.h"

namespace ae::demo {

constexpr int kDemoFps = 100;
constexpr int kDemoAudioRate = 16000;
// Every sequence is at least this long; a script that needs more than
// kMaxFrames throws.
constexpr int kMinFrames = 3050;
constexpr int kMaxFrames = 3200;

struct DemoSequence {
  std::string id, avatar, task;
  int frames = 0;
  std::vector<float> gt;     // frames x 52, in [0, 1]
  std::vector<float> audio;  // frames * 160 samples at 16 kHz, int16 scale
  std::string phonemes_json;
  int closure_frames = 0;  // intended bilabial closures
  int speech_frames = 0;   // frames inside utterances
};

// Lays the beats out back to back from t = 0 (speech beats last as long as
// their audio, rounded up to 10 ms), pads with silence to
// max(kMinFrames, end + 0.4 s), and layers: speech curves (speech_curves.h),
// smiles, laughter, brow raises, silent mouth movements, blinks and gaze
// (face_behaviours.h) and the capture-like background activation
// (RealisticExpressions::Background, seeded from the script), clamped to
// [0, 1], then the bilabial closures.
DemoSequence BuildDemoSequence(const Script& script, EspeakSynthesizer& synth);

}  // namespace ae::demo
