// Speech-driven ARKit-52 mouth and jaw curves from phoneme timings.
//
// Each espeak-ng phoneme maps to one viseme (two or three in sequence for
// diphthongs); each viseme is a target for the jaw (jawOpen) and for the lip
// and tongue coefficients, with a dominance per group. Coarticulation is
// Cohen-Massaro dominance blending (Cohen & Massaro 1993): at time t every
// coefficient is the dominance-weighted mean of the nearby targets,
//   D_i(t) = alpha_i * exp(-theta * tau_i(t)),
// tau_i = distance (ms) from t to segment i's interval (0 inside it, so a long
// vowel holds its target), theta = 1/30 ms^-1 before the segment
// (anticipation) and 1/22 ms^-1 after it (carry-over). Strong segments
// (bilabials, labiodentals, rounded vowels' lips) impose their shape on weak
// neighbours (velars, /h/, schwa). The jaw is then scaled by loudness,
// gain = 0.55 + 0.75 * e(t), e = the audio's RMS envelope over its 95th
// percentile in speech frames, clamped to [0, 1] and smoothed (Gaussian,
// sigma 2 frames).
//
// Silences: pause phonemes and gaps between utterances shorter than 600 ms
// are a rest with the jaw slightly dropped (jawOpen 0.09; the built-in
// avatars' lip contact keeps such small openings sealed); longer silences are
// the neutral face, lips closed. Inside an utterance (first to last phone)
// jawOpen is at least 0.15 (about 1.1 mm, 3.8 px, of opening after the lip
// contact step) except on bilabial closures, so the lips are closed in speech
// on the intended closures.
//
// Bilabial closures (p, b, m): the frames whose centre lies in a bilabial
// segment have closure weight 1 and get mouthClose = jawOpen with every
// lip-opening coefficient (mouthLowerDown*, mouthUpperUp*, mouthFunnel,
// tongueOut, jawLeft/Right/Forward) at 0: measured on all three avatars,
// that leaves 0.00 px between every inner-lip pair (closure needs <= 2 px),
// whatever the jaw, smile, press, pucker or roll. Other frames have weight 0:
// the dominance blending already brings jaw and lips to the bilabial target
// around it, so the lips meet in one 10 ms step from a few px apart.
#pragma once

#include <string>
#include <vector>

namespace ae::demo {

enum class Viseme {
  kRest,          // short pause: lips slightly parted
  kNeutral,       // long silence: the neutral face
  kBilabial,      // p b m
  kLabiodental,   // f v
  kDental,        // T D (th)
  kAlveolar,      // t d n
  kLateral,       // l
  kSibilant,      // s z
  kPostalveolar,  // S Z tS dZ
  kVelar,         // k g N x
  kGlottal,       // h ?
  kApproxR,       // r
  kApproxW,       // w
  kApproxJ,       // j
  kOpen,          // a a# aa V A:
  kOpenBack,      // 0 (lot), the first part of O@ in en
  kMid,           // E e eI(1) 3
  kSchwa,         // @ @2 @5 @-
  kCloseFront,    // i i: I I2
  kRoundedMid,    // O: oU(1) OI(1)
  kRoundedClose,  // u: U
  kRhotic,        // 3: VR IR and r-coloured vowel ends
};

const char* VisemeName(Viseme v);

// The visemes of one espeak-ng English phoneme mnemonic, in time order.
// Mnemonics missing from the table fall back by their first character (a
// vowel letter -> an open, mid, front or rounded vowel; anything else -> a
// velar-like consonant that takes its lip shape from its neighbours) and set
// *mapped = false.
std::vector<Viseme> VisemesOf(const std::string& phoneme, bool* mapped = nullptr);

// Pauses ("_", "_:", "_!", ...).
bool IsPausePhoneme(const std::string& phoneme);
// Events that are not phones of their own (e.g. ";", a linking mark): their
// time is merged into the preceding phoneme.
bool IsModifierPhoneme(const std::string& phoneme);

// A phoneme on the sequence timeline, [start_ms, end_ms).
struct TimedPhoneme {
  std::string phoneme;
  int start_ms = 0;
  int end_ms = 0;
};

// Per-frame output of MakeSpeechCurves.
struct SpeechCurves {
  int frames = 0;
  std::vector<float> coeffs;   // frames x 52: jaw and mouth coefficients only
  std::vector<float> closure;  // per frame: 1 on intended bilabial closures, else 0
  std::vector<char> speech;    // per frame: inside an utterance (first to last phone)
};

// Frame f stands for time (f + 0.5) * 10 ms (100 Hz). `utterances` are the
// phonemes of each utterance in sequence time (sorted, non-overlapping, pauses
// and modifiers included); `loudness` is the per-frame RMS of the sequence's
// audio (any scale; see above). The result has mouthClose = 0 everywhere:
// ApplyClosure sets it.
SpeechCurves MakeSpeechCurves(const std::vector<std::vector<TimedPhoneme>>& utterances,
                              const std::vector<float>& loudness, int frames);

// Enforces closure on `coeffs` (frames x 52) with the per-frame weight `closure`
// in [0, 1]: mouthClose = w * jawOpen, lip openers scaled by (1 - w). Run it
// after every other layer has been added, so nothing reopens a closure.
void ApplyClosure(const std::vector<float>& closure, std::vector<float>& coeffs);

}  // namespace ae::demo
