#include "assets/demo/speech_audio.h"

#include <espeak-ng/speak_lib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>

#include "decoder/error.h"

namespace ae::demo {
namespace {

// espeak-ng's callback has no user pointer for the audio; Speak() points
// this at its result for the duration of one synthesis.
Utterance* g_collecting = nullptr;

int CollectSynthOutput(short* wav, int count, espeak_EVENT* events) {
  if (g_collecting == nullptr) return 1;  // abort: nobody is listening
  if (wav != nullptr)
    for (int i = 0; i < count; ++i) g_collecting->samples.push_back(static_cast<float>(wav[i]));
  for (espeak_EVENT* e = events; e != nullptr && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    if (e->type == espeakEVENT_PHONEME) {
      char name[9] = {};
      std::memcpy(name, e->id.string, 8);  // not terminated when all 8 bytes are used
      g_collecting->events.push_back({name, e->audio_position});
    } else if (e->type == espeakEVENT_MSG_TERMINATED) {
      g_collecting->end_ms = e->audio_position;
    }
  }
  return 0;
}

double BesselI0(double x) {
  // Power series; converges quickly for the arguments a Kaiser window uses.
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 64; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

// espeak-ng's only source of randomness is the C library's rand() (breath
// and frication noise, used by the female variants such as "+f2"), and
// Debian's libespeak-ng opens a PulseAudio client in espeak_Initialize even in
// synchronous mode. libpulse then calls rand() while creating its runtime
// folder, a different number of times depending on whether
// $HOME/.config/pulse and /tmp/pulse-* exist yet, which shifted the noise of
// every later utterance: the first run on a fresh machine (or with a new
// HOME) wrote other audio than later runs. Two measures, each sufficient for
// the audio: no sound server is ever contacted (PULSE_SERVER names a socket
// that does not exist, so libpulse neither creates folders nor calls rand()),
// and rand() is re-seeded before every utterance.
constexpr unsigned kUtteranceRandSeed = 0x5eed;
constexpr const char* kNoSoundServer = "unix:/nonexistent/avatar-eval-no-sound-server";

EspeakSynthesizer::EspeakSynthesizer() {
  ::setenv("PULSE_SERVER", kNoSoundServer, 1);
  sample_rate_ = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                   espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
  if (sample_rate_ <= 0)
    throw InternalError("espeak-ng: espeak_Initialize failed (" + std::to_string(sample_rate_) +
                        "): is espeak-ng-data installed?");
  espeak_SetSynthCallback(CollectSynthOutput);
}

EspeakSynthesizer::~EspeakSynthesizer() { espeak_Terminate(); }

Utterance EspeakSynthesizer::Speak(const std::string& text, const std::string& voice,
                                   int rate_wpm) {
  if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
    throw InternalError("espeak-ng: voice \"" + voice + "\" is not available");
  if (espeak_SetParameter(espeakRATE, rate_wpm, 0) != EE_OK)
    throw InternalError("espeak-ng: rate " + std::to_string(rate_wpm) + " rejected");
  Utterance u;
  u.sample_rate = sample_rate_;
  u.end_ms = -1;
  g_collecting = &u;
  std::srand(kUtteranceRandSeed);
  const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                        espeakCHARS_UTF8, nullptr, nullptr);
  espeak_Synchronize();
  g_collecting = nullptr;
  if (err != EE_OK) throw InternalError("espeak-ng: synthesis failed for \"" + text + "\"");
  const int audio_ms = static_cast<int>(u.samples.size() * 1000 / sample_rate_);
  if (u.end_ms < 0) u.end_ms = audio_ms;
  u.end_ms = std::max(u.end_ms, audio_ms);
  if (u.events.empty()) throw InternalError("espeak-ng: no phoneme events for \"" + text + "\"");
  return u;
}

std::vector<float> Resample(const std::vector<float>& in, int in_rate, int out_rate) {
  if (in_rate <= 0 || out_rate <= 0)
    throw InternalError("Resample: rates must be positive, got " + std::to_string(in_rate) +
                        " -> " + std::to_string(out_rate));
  const int g = std::gcd(in_rate, out_rate);
  const int64_t up = out_rate / g, down = in_rate / g;  // output n <-> input n * down / up
  // Kaiser beta 8.6 gives ~86 dB attenuation; with 2 * half taps the
  // transition band is ~(86 - 8) / (2.285 * 2 * half) rad/sample wide. 35
  // taps either side at unit ratio, widened by 1 / ratio when decimating (49
  // at 22050 -> 16000: 6.7-7.9 kHz transition, stop band below 8 kHz).
  constexpr double kBeta = 8.6;
  const double ratio = std::min(1.0, static_cast<double>(out_rate) / in_rate);
  const double cutoff = 0.45625 * ratio;  // cycles per input sample
  const int half = static_cast<int>(std::ceil(35.0 / ratio));
  const double i0_beta = BesselI0(kBeta);
  // One normalised tap set per fractional phase p / up.
  std::vector<double> taps(static_cast<size_t>(up) * 2 * half);
  for (int64_t p = 0; p < up; ++p) {
    const double frac = static_cast<double>(p) / static_cast<double>(up);
    double* t = &taps[static_cast<size_t>(p) * 2 * half];
    double sum = 0.0;
    for (int k = -half + 1; k <= half; ++k) {
      const double u = k - frac;  // in (-half, half]
      const double x = 2.0 * cutoff * u;
      const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
      const double r = u / half;
      const double w =
          std::abs(r) >= 1.0 ? 0.0 : BesselI0(kBeta * std::sqrt(1.0 - r * r)) / i0_beta;
      t[k + half - 1] = 2.0 * cutoff * sinc * w;
      sum += t[k + half - 1];
    }
    for (int k = 0; k < 2 * half; ++k) t[k] /= sum;
  }
  const int64_t n_in = static_cast<int64_t>(in.size());
  const int64_t n_out = (n_in * up + down - 1) / down;
  std::vector<float> out(static_cast<size_t>(n_out));
  for (int64_t n = 0; n < n_out; ++n) {
    const int64_t base = n * down / up, phase = n * down % up;
    const double* t = &taps[static_cast<size_t>(phase) * 2 * half];
    double acc = 0.0;
    for (int k = -half + 1; k <= half; ++k) {
      const int64_t i = base + k;
      if (i >= 0 && i < n_in) acc += t[k + half - 1] * in[static_cast<size_t>(i)];
    }
    out[static_cast<size_t>(n)] = static_cast<float>(acc);
  }
  return out;
}

std::vector<float> RmsEnvelope(const std::vector<float>& samples, int sample_rate, int frames,
                               int fps) {
  std::vector<float> rms(static_cast<size_t>(std::max(frames, 0)), 0.0f);
  const int half = sample_rate * 25 / 2000;  // 12.5 ms
  const int64_t n = static_cast<int64_t>(samples.size());
  for (int f = 0; f < frames; ++f) {
    const int64_t centre = (2 * static_cast<int64_t>(f) + 1) * sample_rate / (2 * fps);
    double sw = 0.0, swx = 0.0;
    for (int k = -half; k <= half; ++k) {
      const double w = 0.5 + 0.5 * std::cos(M_PI * k / (half + 1));
      const int64_t i = centre + k;
      const double x = i >= 0 && i < n ? samples[static_cast<size_t>(i)] : 0.0;
      sw += w;
      swx += w * x * x;
    }
    rms[static_cast<size_t>(f)] = static_cast<float>(std::sqrt(swx / sw));
  }
  return rms;
}

void WriteFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(tmp + ": cannot open for writing: " + ErrnoText());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw IoError(tmp + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = ErrnoText();
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot rename temporary file into place: " + reason);
  }
}

void WriteWav16(const std::string& path, const std::vector<float>& samples, int sample_rate) {
  std::string bytes;
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&](uint16_t v) {
    bytes.push_back(static_cast<char>(v & 0xff));
    bytes.push_back(static_cast<char>(v >> 8));
  };
  const uint32_t data_bytes = static_cast<uint32_t>(samples.size() * 2);
  bytes += "RIFF";
  u32(36 + data_bytes);
  bytes += "WAVEfmt ";
  u32(16);  // PCM fmt chunk size
  u16(1);   // PCM
  u16(1);   // mono
  u32(static_cast<uint32_t>(sample_rate));
  u32(static_cast<uint32_t>(sample_rate) * 2);  // byte rate
  u16(2);                                       // block align
  u16(16);                                      // bits per sample
  bytes += "data";
  u32(data_bytes);
  for (float s : samples) {
    const float r = std::nearbyint(std::clamp(s, -32768.0f, 32767.0f));
    u16(static_cast<uint16_t>(static_cast<int16_t>(r)));
  }
  WriteFileAtomic(path, bytes);
}

}  // namespace ae::demo
