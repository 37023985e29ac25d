#include "assets/demo/demo_sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "assets/arkit.h"
#include "assets/demo/curve_util.h"
#include "assets/demo/demo_rng.h"
#include "assets/demo/face_behaviours.h"
#include "assets/demo/speech_curves.h"
#include "assets/realistic_expressions.h"
#include "decoder/error.h"

namespace ae::demo {
namespace {

constexpr int kCount = ae::assets::kArkitCount;
constexpr int kSamplesPerFrame = kDemoAudioRate / kDemoFps;
// Mixed into the script seed for the background activation stream.
constexpr uint64_t kBackgroundSeed = 0x6261636b67726e64ULL;  // "backgrnd"

struct PlacedUtterance {
  std::string text;
  int start_ms = 0, end_ms = 0;
  std::vector<TimedPhoneme> phonemes;  // sequence time
  std::vector<float> audio;            // 16 kHz
};

struct PlacedBeat {
  const Beat* beat;
  int start_frame, end_frame;
};

// [a, b) frame ranges of the frames where `mask` is set.
nlohmann::json Ranges(const std::vector<float>& mask) {
  nlohmann::json out = nlohmann::json::array();
  const int n = static_cast<int>(mask.size());
  for (int f = 0; f < n;) {
    if (mask[f] < 1.0f) {
      ++f;
      continue;
    }
    int g = f;
    while (g < n && mask[g] >= 1.0f) ++g;
    out.push_back({f, g});
    f = g;
  }
  return out;
}

}  // namespace

DemoSequence BuildDemoSequence(const Script& script, EspeakSynthesizer& synth) {
  DemoRng rng(script.seed);
  // Layout.
  std::vector<PlacedUtterance> utts;
  std::vector<PlacedBeat> placed;
  int cursor = 0;  // frames
  for (const Beat& beat : script.beats) {
    int len = 0;
    if (beat.kind == Beat::Kind::kSpeak) {
      const Utterance u = synth.Speak(beat.text, script.voice, script.rate_wpm);
      PlacedUtterance p;
      p.text = beat.text;
      p.audio = Resample(u.samples, u.sample_rate, kDemoAudioRate);
      const int audio_ms = static_cast<int>(
          (static_cast<int64_t>(p.audio.size()) * 1000 + kDemoAudioRate - 1) / kDemoAudioRate);
      len = (std::max(u.end_ms, audio_ms) + 9) / 10;
      p.start_ms = cursor * 10;
      p.end_ms = p.start_ms + u.end_ms;
      int prev = 0;
      for (size_t i = 0; i < u.events.size(); ++i) {
        const int s = std::max(prev, u.events[i].start_ms);
        const int e =
            i + 1 < u.events.size() ? std::max(s, u.events[i + 1].start_ms) : std::max(s, u.end_ms);
        p.phonemes.push_back({u.events[i].phoneme, p.start_ms + s, p.start_ms + e});
        prev = s;
      }
      utts.push_back(std::move(p));
    } else {
      len = static_cast<int>(std::lround(beat.seconds * kDemoFps));
    }
    placed.push_back({&beat, cursor, cursor + len});
    cursor += len;
  }
  const int frames = std::max(kMinFrames, cursor + 40);
  if (frames > kMaxFrames)
    throw InternalError("demo script " + script.id() + ": " + std::to_string(cursor) +
                        " frames of content, more than " + std::to_string(kMaxFrames - 40) +
                        ": shorten it");

  // Audio: the utterances, then laughter.
  std::vector<float> audio(static_cast<size_t>(frames) * kSamplesPerFrame, 0.0f);
  float speech_peak = 0.0f;
  for (const PlacedUtterance& u : utts) {
    const size_t at = static_cast<size_t>(u.start_ms) * kDemoAudioRate / 1000;
    for (size_t i = 0; i < u.audio.size() && at + i < audio.size(); ++i) {
      audio[at + i] += u.audio[i];
      speech_peak = std::max(speech_peak, std::abs(u.audio[i]));
    }
  }
  std::vector<float> layer(static_cast<size_t>(frames) * kCount, 0.0f);
  std::vector<BehaviourEvent> events;
  std::vector<float> smile(static_cast<size_t>(frames), 0.0f);
  std::vector<BehaviourEvent> smile_events;  // contiguous smiling beats merged
  for (const PlacedBeat& p : placed) {
    const Beat& b = *p.beat;
    for (int f = p.start_frame; f < p.end_frame; ++f) smile[f] = b.smile;
    if (b.smile > 0.0f) {
      if (!smile_events.empty() && smile_events.back().end_frame == p.start_frame)
        smile_events.back().end_frame = p.end_frame;
      else
        smile_events.push_back({"smile", p.start_frame, p.end_frame});
    }
    if (b.brow > 0.0f) {
      const int start = p.start_frame + static_cast<int>(rng.Uniform(0.0, 15.0));
      const int end = AddBrowRaise(rng, start, b.brow, frames, layer);
      events.push_back({"brow_raise", start, end});
    }
    if (b.kind == Beat::Kind::kLaugh) {
      AddLaugh(rng, p.start_frame, p.end_frame, layer, audio, kDemoAudioRate, 0.6f * speech_peak);
      events.push_back({"laugh", p.start_frame, p.end_frame});
    } else if (b.kind == Beat::Kind::kSilentMouth) {
      AddSilentMouth(rng, b.mouth, p.start_frame, p.end_frame, layer);
      events.push_back(
          {std::string("silent_") + SilentMouthName(b.mouth), p.start_frame, p.end_frame});
    }
  }
  AddSmile(smile, layer);
  events.insert(events.end(), smile_events.begin(), smile_events.end());
  AddBlinks(rng, frames, layer, events);
  AddGaze(rng, script.task == "descriptive" ? GazeStyle::kReading : GazeStyle::kConversation,
          frames, layer);

  // Speech curves from the phonemes and the loudness.
  std::vector<std::vector<TimedPhoneme>> phonemes;
  for (const PlacedUtterance& u : utts) phonemes.push_back(u.phonemes);
  const SpeechCurves speech =
      MakeSpeechCurves(phonemes, RmsEnvelope(audio, kDemoAudioRate, frames, kDemoFps), frames);

  DemoSequence seq;
  seq.id = script.id();
  seq.avatar = script.avatar;
  seq.task = script.task;
  seq.frames = frames;
  // The small activations real captures always carry (issue 18: ~15
  // channels above 0.2, shrug/roll/pucker, quiet jaw with mouthClose beside
  // it), from their own stream so the behaviours above keep their draws.
  RealisticExpressions capture_like(script.seed ^ kBackgroundSeed);
  const std::vector<float> background = capture_like.Background(frames, kDemoFps);
  // In speech the speech curves own the jaw: the background's quiet jawOpen
  // and mouthClose are added outside utterances only.
  seq.gt.resize(layer.size());
  for (size_t i = 0; i < layer.size(); ++i) {
    const int c = static_cast<int>(i % kCount);
    const bool jaw = c == ae::assets::kJawOpen || c == ae::assets::kMouthClose;
    const float b = jaw && speech.speech[i / kCount] != 0 ? 0.0f : background[i];
    seq.gt[i] = std::clamp(speech.coeffs[i] + layer[i] + b, 0.0f, 1.0f);
  }
  ApplyClosure(speech.closure, seq.gt);
  seq.audio = std::move(audio);
  for (int f = 0; f < frames; ++f) {
    seq.closure_frames += speech.closure[f] >= 1.0f;
    seq.speech_frames += speech.speech[f] != 0;
  }

  // The record.
  nlohmann::json j;
  j["id"] = seq.id;
  j["avatar"] = seq.avatar;
  j["task"] = seq.task;
  j["voice"] = script.voice;
  j["rate_wpm"] = script.rate_wpm;
  j["fps"] = kDemoFps;
  j["frames"] = frames;
  j["audio_sample_rate"] = kDemoAudioRate;
  j["frame_time"] = "frame f stands for (f + 0.5) * 10 ms";
  nlohmann::json ju = nlohmann::json::array(), jp = nlohmann::json::array();
  std::vector<std::string> unmapped;
  for (size_t i = 0; i < utts.size(); ++i) {
    ju.push_back(
        {{"text", utts[i].text}, {"start_ms", utts[i].start_ms}, {"end_ms", utts[i].end_ms}});
    for (const TimedPhoneme& p : utts[i].phonemes) {
      nlohmann::json e = {
          {"phoneme", p.phoneme}, {"start_ms", p.start_ms}, {"end_ms", p.end_ms}, {"utterance", i}};
      if (IsPausePhoneme(p.phoneme)) {
        e["viseme"] = "pause";
      } else if (IsModifierPhoneme(p.phoneme)) {
        e["viseme"] = "modifier";
      } else {
        bool mapped = true;
        nlohmann::json v = nlohmann::json::array();
        for (Viseme x : VisemesOf(p.phoneme, &mapped)) v.push_back(VisemeName(x));
        e["viseme"] = v.size() == 1 ? v[0] : v;
        if (!mapped && std::find(unmapped.begin(), unmapped.end(), p.phoneme) == unmapped.end())
          unmapped.push_back(p.phoneme);
      }
      jp.push_back(e);
    }
  }
  j["utterances"] = ju;
  j["phonemes"] = jp;
  j["unmapped_phonemes"] = unmapped;
  j["closures"] = {
      {"description",
       "intended bilabial (p, b, m) lip closures: [first, last + 1) frame ranges; long "
       "silences and silent press/pucker also show closed lips"},
      {"frames", Ranges(speech.closure)},
      {"closure_frames", seq.closure_frames},
      {"speech_frames", seq.speech_frames},
      {"fraction_of_speech",
       seq.speech_frames > 0 ? static_cast<double>(seq.closure_frames) / seq.speech_frames : 0.0}};
  std::stable_sort(events.begin(), events.end(),
                   [](const BehaviourEvent& a, const BehaviourEvent& b) {
                     return a.start_frame < b.start_frame;
                   });
  nlohmann::json jb = nlohmann::json::array();
  for (const BehaviourEvent& e : events)
    jb.push_back({{"type", e.type}, {"start_frame", e.start_frame}, {"end_frame", e.end_frame}});
  j["behaviours"] = jb;
  seq.phonemes_json = j.dump(1) + "\n";
  return seq;
}

}  // namespace ae::demo
