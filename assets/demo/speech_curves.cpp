#include "assets/demo/speech_curves.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <utility>

#include "assets/arkit.h"
#include "assets/demo/curve_util.h"
#include "decoder/error.h"

namespace ae::demo {

using namespace ae::assets;  // NOLINT: the ARKit indices

namespace {

constexpr int kCount = kArkitCount;
constexpr double kThetaAnticipation = 1.0 / 30.0;  // per ms
constexpr double kThetaCarryOver = 1.0 / 22.0;     // per ms
constexpr double kReachMs = 400.0;                 // dominance beyond this is < 1e-5
constexpr int kLongSilenceMs = 600;
// Inside utterances the lips stay open except on the bilabials, also where
// an utterance-final consonant blends into the closed neutral. The built-in
// avatars' lip contact (decoder/lip_contact.h: seal below 2.5 mm, identity
// above 5 mm) seals raw openings under ~3.1 mm; jawOpen 0.15 alone opens the
// lips ~3.4 mm raw, ~1.1 mm (~3.8 px) after the contact step.
constexpr float kMinSpeechJaw = 0.15f;

struct VisemeSpec {
  Viseme viseme;
  const char* name;
  float jaw;
  float alpha_jaw;
  float alpha_lips;
  std::vector<std::pair<int, float>> lips;  // symmetric shapes list both sides
};

std::vector<std::pair<int, float>> Both(int left, int right, float v) {
  return {{left, v}, {right, v}};
}

std::vector<std::pair<int, float>> Join(
    std::initializer_list<std::vector<std::pair<int, float>>> l) {
  std::vector<std::pair<int, float>> out;
  for (const auto& v : l) out.insert(out.end(), v.begin(), v.end());
  return out;
}

const std::vector<VisemeSpec>& Specs() {
  static const std::vector<VisemeSpec> specs = [] {
    const auto lower = [](float v) { return Both(kMouthLowerDownLeft, kMouthLowerDownRight, v); };
    const auto upper = [](float v) { return Both(kMouthUpperUpLeft, kMouthUpperUpRight, v); };
    const auto smile = [](float v) { return Both(kMouthSmileLeft, kMouthSmileRight, v); };
    const auto stretch = [](float v) { return Both(kMouthStretchLeft, kMouthStretchRight, v); };
    const auto press = [](float v) { return Both(kMouthPressLeft, kMouthPressRight, v); };
    const auto one = [](int k, float v) { return std::vector<std::pair<int, float>>{{k, v}}; };
    // Targets in ARKit weights, set on the built-in avatars with the oracle
    // landmarks: every non-bilabial target keeps the inner lips > 2 px apart
    // at the lowest loudness gain.
    return std::vector<VisemeSpec>{
        {Viseme::kRest, "rest", 0.09f, 0.25f, 0.25f, {}},
        {Viseme::kNeutral, "neutral", 0.0f, 0.5f, 0.5f, {}},
        {Viseme::kBilabial, "bilabial", 0.05f, 0.8f, 1.0f,
         Join({press(0.2f), one(kMouthRollLower, 0.1f), one(kMouthRollUpper, 0.05f)})},
        {Viseme::kLabiodental, "labiodental", 0.06f, 0.7f, 0.95f,
         Join({one(kMouthRollLower, 0.45f), upper(0.22f)})},
        {Viseme::kDental, "dental", 0.10f, 0.6f, 0.5f,
         Join({one(kTongueOut, 0.22f), lower(0.08f)})},
        {Viseme::kAlveolar, "alveolar", 0.10f, 0.45f, 0.2f, lower(0.06f)},
        {Viseme::kLateral, "lateral", 0.14f, 0.4f, 0.2f, lower(0.08f)},
        {Viseme::kSibilant, "sibilant", 0.06f, 0.9f, 0.5f,
         Join({stretch(0.18f), smile(0.08f), lower(0.14f), upper(0.10f)})},
        {Viseme::kPostalveolar, "postalveolar", 0.07f, 0.8f, 0.85f,
         Join({one(kMouthFunnel, 0.4f), one(kMouthPucker, 0.3f), upper(0.10f), lower(0.06f)})},
        {Viseme::kVelar, "velar", 0.13f, 0.35f, 0.1f, {}},
        {Viseme::kGlottal, "glottal", 0.15f, 0.1f, 0.05f, {}},
        {Viseme::kApproxR, "r", 0.09f, 0.5f, 0.7f,
         Join({one(kMouthPucker, 0.35f), one(kMouthFunnel, 0.25f)})},
        {Viseme::kApproxW, "w", 0.05f, 0.6f, 0.95f,
         Join({one(kMouthPucker, 0.75f), one(kMouthFunnel, 0.3f)})},
        {Viseme::kApproxJ, "j", 0.07f, 0.4f, 0.4f,
         Join({stretch(0.22f), smile(0.10f), lower(0.04f)})},
        {Viseme::kOpen, "open", 0.32f, 0.8f, 0.5f, Join({lower(0.16f), upper(0.05f)})},
        {Viseme::kOpenBack, "open_back", 0.30f, 0.8f, 0.5f,
         Join({lower(0.12f), one(kMouthFunnel, 0.12f)})},
        {Viseme::kMid, "mid", 0.19f, 0.65f, 0.4f, Join({lower(0.10f), stretch(0.08f)})},
        {Viseme::kSchwa, "schwa", 0.13f, 0.35f, 0.2f, lower(0.05f)},
        {Viseme::kCloseFront, "close_front", 0.09f, 0.6f, 0.6f,
         Join({stretch(0.28f), smile(0.14f), lower(0.06f)})},
        {Viseme::kRoundedMid, "rounded_mid", 0.20f, 0.7f, 0.8f,
         Join({one(kMouthFunnel, 0.45f), one(kMouthPucker, 0.3f)})},
        {Viseme::kRoundedClose, "rounded_close", 0.10f, 0.6f, 0.85f,
         Join({one(kMouthPucker, 0.6f), one(kMouthFunnel, 0.35f)})},
        {Viseme::kRhotic, "rhotic", 0.13f, 0.55f, 0.6f,
         Join({one(kMouthFunnel, 0.28f), one(kMouthPucker, 0.18f)})},
    };
  }();
  return specs;
}

const VisemeSpec& Spec(Viseme v) {
  for (const VisemeSpec& s : Specs())
    if (s.viseme == v) return s;
  throw InternalError("speech curves: no spec for viseme " + std::to_string(static_cast<int>(v)));
}

// espeak-ng's English phoneme mnemonics (phsource/ph_english*, en and en-us).
const std::map<std::string, std::vector<Viseme>>& PhonemeTable() {
  using V = Viseme;
  static const std::map<std::string, std::vector<Viseme>> table = {
      {"p", {V::kBilabial}},
      {"b", {V::kBilabial}},
      {"m", {V::kBilabial}},
      {"m-", {V::kBilabial}},
      {"f", {V::kLabiodental}},
      {"v", {V::kLabiodental}},
      {"T", {V::kDental}},
      {"D", {V::kDental}},
      {"t", {V::kAlveolar}},
      {"d", {V::kAlveolar}},
      {"t#", {V::kAlveolar}},
      {"d#", {V::kAlveolar}},
      {"t2", {V::kAlveolar}},
      {"d2", {V::kAlveolar}},
      {"n", {V::kAlveolar}},
      {"n-", {V::kAlveolar}},
      {"l", {V::kLateral}},
      {"l/", {V::kLateral}},
      {"l-", {V::kLateral}},
      {"@L", {V::kSchwa, V::kLateral}},
      {"s", {V::kSibilant}},
      {"z", {V::kSibilant}},
      {"s#", {V::kSibilant}},
      {"z#", {V::kSibilant}},
      {"S", {V::kPostalveolar}},
      {"Z", {V::kPostalveolar}},
      {"tS", {V::kPostalveolar}},
      {"dZ", {V::kPostalveolar}},
      {"k", {V::kVelar}},
      {"g", {V::kVelar}},
      {"N", {V::kVelar}},
      {"x", {V::kVelar}},
      {"h", {V::kGlottal}},
      {"?", {V::kGlottal}},
      {"r", {V::kApproxR}},
      {"r-", {V::kApproxR}},
      {"r/", {V::kApproxR}},
      {"w", {V::kApproxW}},
      {"W", {V::kApproxW}},
      {"j", {V::kApproxJ}},
      {"a", {V::kOpen}},
      {"a#", {V::kOpen}},
      {"aa", {V::kOpen}},
      {"A:", {V::kOpen}},
      {"A#", {V::kOpen}},
      {"V", {V::kOpen}},
      {"0", {V::kOpenBack}},
      {"0#", {V::kOpenBack}},
      {"O2", {V::kOpenBack}},
      {"E", {V::kMid}},
      {"e", {V::kMid}},
      {"E2", {V::kMid}},
      {"E3", {V::kMid}},
      {"@", {V::kSchwa}},
      {"@2", {V::kSchwa}},
      {"@5", {V::kSchwa}},
      {"@-", {V::kSchwa}},
      {"3", {V::kRhotic}},
      {"3:", {V::kRhotic}},
      {"i", {V::kCloseFront}},
      {"i:", {V::kCloseFront}},
      {"I", {V::kCloseFront}},
      {"I2", {V::kCloseFront}},
      {"I#", {V::kCloseFront}},
      {"O", {V::kRoundedMid}},
      {"O:", {V::kRoundedMid}},
      {"U", {V::kRoundedClose}},
      {"u:", {V::kRoundedClose}},
      {"u@", {V::kRoundedClose, V::kSchwa}},
      {"aI", {V::kOpen, V::kCloseFront}},
      {"aI@", {V::kOpen, V::kCloseFront, V::kSchwa}},
      {"aI3", {V::kOpen, V::kCloseFront, V::kRhotic}},
      {"aU", {V::kOpen, V::kRoundedClose}},
      {"aU@", {V::kOpen, V::kRoundedClose, V::kSchwa}},
      {"eI", {V::kMid, V::kCloseFront}},
      {"oU", {V::kRoundedMid, V::kRoundedClose}},
      {"oU#", {V::kRoundedMid, V::kRoundedClose}},
      {"OI", {V::kRoundedMid, V::kCloseFront}},
      {"i@", {V::kCloseFront, V::kSchwa}},
      {"i@3", {V::kCloseFront, V::kRhotic}},
      {"e@", {V::kMid, V::kSchwa}},
      {"U@", {V::kRoundedClose, V::kSchwa}},
      {"A@", {V::kOpen, V::kRhotic}},
      {"O@", {V::kRoundedMid, V::kRhotic}},
      {"o@", {V::kRoundedMid, V::kRhotic}},
      {"0@", {V::kOpenBack, V::kRhotic}},
      {"IR", {V::kCloseFront, V::kRhotic}},
      {"VR", {V::kOpen, V::kRhotic}},
  };
  return table;
}

struct Segment {
  double start_ms, end_ms;
  Viseme viseme;
};

// Splits [s, e) among a diphthong's parts: 55/45 or 40/35/25.
void PushPhone(double s, double e, const std::vector<Viseme>& parts, std::vector<Segment>& out) {
  static const std::vector<std::vector<double>> kShares = {{1.0}, {0.55, 0.45}, {0.4, 0.35, 0.25}};
  const std::vector<double>& share = kShares[std::min<size_t>(parts.size(), 3) - 1];
  double t = s;
  for (size_t i = 0; i < parts.size() && i < 3; ++i) {
    const double next = i + 1 == parts.size() ? e : t + share[i] * (e - s);
    out.push_back({t, next, parts[i]});
    t = next;
  }
}

}  // namespace

const char* VisemeName(Viseme v) { return Spec(v).name; }

bool IsPausePhoneme(const std::string& p) { return !p.empty() && p[0] == '_'; }

bool IsModifierPhoneme(const std::string& p) {
  if (p.empty()) return true;
  const unsigned char c = static_cast<unsigned char>(p[0]);
  return !std::isalnum(c) && c != '@' && c != '_' && c != '?';
}

std::vector<Viseme> VisemesOf(const std::string& phoneme, bool* mapped) {
  const auto& table = PhonemeTable();
  const auto it = table.find(phoneme);
  if (mapped != nullptr) *mapped = it != table.end();
  if (it != table.end()) return it->second;
  switch (phoneme.empty() ? ' ' : phoneme[0]) {
    case 'a':
    case 'A':
    case 'V':
      return {Viseme::kOpen};
    case '0':
      return {Viseme::kOpenBack};
    case 'e':
    case 'E':
      return {Viseme::kMid};
    case '@':
    case '3':
      return {Viseme::kSchwa};
    case 'i':
    case 'I':
      return {Viseme::kCloseFront};
    case 'o':
    case 'O':
      return {Viseme::kRoundedMid};
    case 'u':
    case 'U':
      return {Viseme::kRoundedClose};
    default:
      return {Viseme::kVelar};
  }
}

SpeechCurves MakeSpeechCurves(const std::vector<std::vector<TimedPhoneme>>& utterances,
                              const std::vector<float>& loudness, int frames) {
  if (static_cast<int>(loudness.size()) != frames)
    throw InternalError("speech curves: " + std::to_string(loudness.size()) +
                        " loudness values for " + std::to_string(frames) + " frames");
  SpeechCurves out;
  out.frames = frames;
  out.coeffs.assign(static_cast<size_t>(frames) * kCount, 0.0f);
  out.closure.assign(static_cast<size_t>(frames), 0.0f);
  out.speech.assign(static_cast<size_t>(frames), 0);
  const double end_ms = frames * 10.0;

  // Segments on the whole timeline; pauses and gaps merge into silences.
  std::vector<Segment> segs;
  double silence_from = 0.0;
  auto flush_silence = [&](double until) {
    if (until <= silence_from) return;
    const Viseme v = until - silence_from < kLongSilenceMs ? Viseme::kRest : Viseme::kNeutral;
    segs.push_back({silence_from, until, v});
    silence_from = until;
  };
  for (const std::vector<TimedPhoneme>& utt : utterances) {
    // Modifiers lend their time to the phoneme before them.
    std::vector<TimedPhoneme> phones;
    for (const TimedPhoneme& p : utt) {
      if (IsModifierPhoneme(p.phoneme) && !phones.empty())
        phones.back().end_ms = std::max(phones.back().end_ms, p.end_ms);
      else if (!IsModifierPhoneme(p.phoneme))
        phones.push_back(p);
    }
    int first = -1, last = -1;
    for (const TimedPhoneme& p : phones) {
      if (p.end_ms <= p.start_ms) continue;
      if (p.start_ms < silence_from - 1e-9)
        throw InternalError("speech curves: phoneme " + p.phoneme + " at " +
                            std::to_string(p.start_ms) + " ms overlaps the previous one");
      if (IsPausePhoneme(p.phoneme)) continue;  // part of the running silence
      flush_silence(p.start_ms);
      PushPhone(p.start_ms, p.end_ms, VisemesOf(p.phoneme), segs);
      silence_from = p.end_ms;
      if (first < 0) first = p.start_ms;
      last = p.end_ms;
    }
    if (first >= 0)
      for (int f = std::max(0, FirstFrameAtOrAfter(first));
           f < std::min(frames, FirstFrameAtOrAfter(last)); ++f)
        out.speech[f] = 1;
  }
  flush_silence(end_ms);

  // Loudness -> jaw gain.
  std::vector<float> speech_rms;
  for (int f = 0; f < frames; ++f)
    if (out.speech[f]) speech_rms.push_back(loudness[f]);
  double ref = 0.0;
  if (!speech_rms.empty()) {
    const size_t k = std::min(speech_rms.size() - 1, speech_rms.size() * 95 / 100);
    std::nth_element(speech_rms.begin(), speech_rms.begin() + static_cast<long>(k),
                     speech_rms.end());
    ref = speech_rms[k];
  }
  std::vector<float> e(static_cast<size_t>(frames), 0.0f);
  if (ref > 0.0)
    for (int f = 0; f < frames; ++f)
      e[f] = static_cast<float>(std::clamp(loudness[f] / ref, 0.0, 1.0));
  e = GaussianSmooth(e, 2.0);

  // Which coefficients the lip group blends.
  std::array<float, kCount> dense{};
  std::vector<std::array<float, kCount>> targets;
  std::array<bool, kCount> lip_coeff{};
  for (const Segment& s : segs) {
    dense.fill(0.0f);
    for (const auto& [k, v] : Spec(s.viseme).lips) {
      dense[k] = v;
      lip_coeff[k] = true;
    }
    targets.push_back(dense);
  }
  size_t lo = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = FrameCentreMs(f);
    while (lo < segs.size() && segs[lo].end_ms < t - kReachMs) ++lo;
    double jaw_num = 0.0, jaw_den = 0.0, lip_den = 0.0;
    std::array<double, kCount> lip_num{};
    for (size_t i = lo; i < segs.size() && segs[i].start_ms <= t + kReachMs; ++i) {
      const Segment& s = segs[i];
      const VisemeSpec& spec = Spec(s.viseme);
      const double tau = t < s.start_ms ? (s.start_ms - t) * kThetaAnticipation
                         : t > s.end_ms ? (t - s.end_ms) * kThetaCarryOver
                                        : 0.0;
      const double d = std::exp(-tau);
      jaw_num += spec.alpha_jaw * d * spec.jaw;
      jaw_den += spec.alpha_jaw * d;
      lip_den += spec.alpha_lips * d;
      for (int k = 0; k < kCount; ++k)
        if (lip_coeff[k]) lip_num[k] += spec.alpha_lips * d * targets[i][k];
      if (s.viseme == Viseme::kBilabial && t >= s.start_ms && t < s.end_ms) out.closure[f] = 1.0f;
    }
    float* row = &out.coeffs[static_cast<size_t>(f) * kCount];
    const double gain = 0.55 + 0.75 * e[f];
    if (jaw_den > 0.0) row[kJawOpen] = static_cast<float>(gain * jaw_num / jaw_den);
    if (out.speech[f] && out.closure[f] == 0.0f)
      row[kJawOpen] = std::max(row[kJawOpen], kMinSpeechJaw);
    if (lip_den > 0.0)
      for (int k = 0; k < kCount; ++k)
        if (lip_coeff[k]) row[k] = static_cast<float>(lip_num[k] / lip_den);
  }
  return out;
}

void ApplyClosure(const std::vector<float>& closure, std::vector<float>& coeffs) {
  if (coeffs.size() != closure.size() * kCount)
    throw InternalError("ApplyClosure: " + std::to_string(closure.size()) + " weights for " +
                        std::to_string(coeffs.size() / kCount) + " frames");
  static constexpr int kOpeners[] = {
      kMouthLowerDownLeft, kMouthLowerDownRight, kMouthUpperUpLeft, kMouthUpperUpRight,
      kMouthFunnel,        kTongueOut,           kJawLeft,          kJawRight,
      kJawForward};
  for (size_t f = 0; f < closure.size(); ++f) {
    const float w = std::clamp(closure[f], 0.0f, 1.0f);
    if (w <= 0.0f) continue;
    float* row = &coeffs[f * kCount];
    for (int k : kOpeners) row[k] *= 1.0f - w;
    row[kMouthClose] = w * row[kJawOpen];
  }
}

}  // namespace ae::demo
