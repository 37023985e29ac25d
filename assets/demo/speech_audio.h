// Speech audio for the demo sequences: libespeak-ng synthesis with phoneme
// timings, a windowed-sinc resampler, an RMS loudness envelope and a 16-bit
// PCM WAV writer.
#pragma once

#include <string>
#include <vector>

namespace ae::demo {

// One phoneme as espeak-ng reports it: its mnemonic (e.g. "b", "aI", "_:")
// and the time it starts, in ms from the start of the utterance's audio.
struct PhonemeEvent {
  std::string phoneme;
  int start_ms = 0;
};

struct Utterance {
  int sample_rate = 0;
  std::vector<float> samples;  // int16 scale (full scale = 32767)
  std::vector<PhonemeEvent> events;
  int end_ms = 0;  // the audio's length
};

// libespeak-ng in synchronous mode (no audio device) with phoneme events,
// the default data path and a fixed voice and rate. espeak-ng keeps global
// state: at most one instance may exist at a time, used from one thread.
// The constructor sets PULSE_SERVER to a socket that does not exist, so
// libespeak-ng's audio client never reaches a sound server and leaves no
// files behind, and every Speak() re-seeds rand(), espeak-ng's noise source
// (speech_audio.cpp says why). espeak-ng still carries synthesis state from
// one call to the next (measured: the same text spoken twice differs in its
// samples), and it cannot be re-initialised in-process, so the output is
// deterministic for a fixed sequence of calls in a fresh process and a given
// espeak-ng build, whatever the environment, not per call.
class EspeakSynthesizer {
 public:
  EspeakSynthesizer();
  ~EspeakSynthesizer();
  EspeakSynthesizer(const EspeakSynthesizer&) = delete;
  EspeakSynthesizer& operator=(const EspeakSynthesizer&) = delete;

  int sample_rate() const { return sample_rate_; }  // 22050 for espeak-ng

  // `voice` is an espeak-ng voice name with an optional variant
  // ("en-us+f3"), `rate_wpm` words per minute. Throws ae::Error naming the
  // voice or the text when espeak-ng fails.
  Utterance Speak(const std::string& text, const std::string& voice, int rate_wpm);

 private:
  int sample_rate_ = 0;
};

// Band-limited resampling between integer rates with a polyphase
// Kaiser-windowed sinc low-pass (beta 8.6, about -85 dB stop band; 98 input
// taps per output sample at 22050 -> 16000 Hz; cut-off at 45.6 % of the lower
// rate, so the transition band ends below its Nyquist frequency and nothing
// audible aliases). Hand-written because no resampling library is among the
// project's dependencies. Each phase's taps are normalised to unit DC gain. Output sample
// n is at input time n * in_rate / out_rate; input outside the signal is 0.
// Length = ceil(size * out_rate / in_rate).
std::vector<float> Resample(const std::vector<float>& in, int in_rate, int out_rate);

// Per-frame RMS of `samples` (rate `sample_rate`) for `frames` frames at
// `fps`: a 25 ms Hann window centred on each frame's centre ((f + 0.5) / fps
// seconds).
std::vector<float> RmsEnvelope(const std::vector<float>& samples, int sample_rate, int frames,
                               int fps);

// Writes mono 16-bit PCM WAV (samples rounded and clamped to int16)
// atomically: temporary file in the same folder, then rename.
void WriteWav16(const std::string& path, const std::vector<float>& samples, int sample_rate);

// Writes `text` atomically (temporary file, then rename). Throws ae::Error
// (kIo) naming the path.
void WriteFileAtomic(const std::string& path, const std::string& text);

}  // namespace ae::demo
