// The six demo sequences as scripts: for each identity a "descriptive" task
// (neutral read speech) and a "conversation" task (speech interleaved with
// smiles, laughter, brow raises and silent mouth movements). The texts are
// committed constants; everything else follows from them and the seeds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "assets/demo/face_behaviours.h"

namespace ae::demo {

struct Beat {
  enum class Kind { kSpeak, kPause, kLaugh, kSilentMouth };
  Kind kind = Kind::kPause;
  std::string text;      // kSpeak
  double seconds = 0.0;  // kPause, kLaugh, kSilentMouth
  SilentMouth mouth = SilentMouth::kPucker;
  float smile = 0.0f;  // smile level held through the beat
  float brow = 0.0f;   // brow raise amplitude at the beat's start (0: none)
};

struct Script {
  std::string avatar;
  std::string task;   // "descriptive" or "conversation"
  std::string voice;  // espeak-ng voice name + variant
  int rate_wpm = 160;
  uint64_t seed = 0;  // blinks, gaze, behaviour jitter
  std::vector<Beat> beats;
  std::string id() const { return avatar + "_" + task; }
};

// amara, kenji, lukas x descriptive, conversation, in that order.
const std::vector<Script>& DemoScripts();

}  // namespace ae::demo
