// Speech audio and speech curves of the demo data (assets/demo/speech_*.h).
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/demo/speech_audio.h"
#include "assets/demo/speech_curves.h"
#include "tests/test_dirs.h"

namespace ae::demo {
namespace {

using namespace ae::assets;  // NOLINT: the ARKit indices

std::vector<float> Tone(double hz, int rate, int n, double amp = 10000.0) {
  std::vector<float> x(n);
  for (int i = 0; i < n; ++i) x[i] = static_cast<float>(amp * std::sin(2.0 * M_PI * hz * i / rate));
  return x;
}

// RMS over the middle half (away from the zero-padded edges).
double MidRms(const std::vector<float>& x) {
  double s = 0.0;
  const size_t a = x.size() / 4, b = 3 * x.size() / 4;
  for (size_t i = a; i < b; ++i) s += double(x[i]) * x[i];
  return std::sqrt(s / (b - a));
}

TEST(Resample, LengthAndPassBand) {
  const std::vector<float> in = Tone(1000.0, 22050, 22050);
  const std::vector<float> out = Resample(in, 22050, 16000);
  EXPECT_EQ(out.size(), 16000u);
  const std::vector<float> ref = Tone(1000.0, 16000, 16000);
  double err = 0.0;
  for (size_t i = 4000; i < 12000; ++i) err = std::max(err, double(std::abs(out[i] - ref[i])));
  EXPECT_LT(err, 10000.0 * 1e-3) << "a 1 kHz tone keeps its amplitude and phase";
  EXPECT_NEAR(MidRms(Resample(Tone(6000.0, 22050, 22050), 22050, 16000)) / MidRms(in), 1.0, 0.02)
      << "6 kHz is in the pass band";
}

TEST(Resample, StopBandDoesNotAlias) {
  // 9 and 10 kHz are above the 8 kHz output Nyquist rate: without the
  // low-pass they would fold to 7 and 6 kHz at full amplitude.
  const std::vector<float> in9 = Tone(9000.0, 22050, 22050), in10 = Tone(10000.0, 22050, 22050);
  EXPECT_LT(MidRms(Resample(in9, 22050, 16000)) / MidRms(in9), 1e-3);  // < -60 dB
  EXPECT_LT(MidRms(Resample(in10, 22050, 16000)) / MidRms(in10), 1e-3);
}

TEST(Wav, HeaderAndSamples) {
  const std::string dir = ae::test::FreshTmpDir("demo_wav");
  WriteWav16(dir + "/a.wav", {0.0f, 1.4f, -2.6f, 40000.0f, -40000.0f}, 16000);
  std::ifstream f(dir + "/a.wav", std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string b = ss.str();
  ASSERT_EQ(b.size(), 44u + 10u);
  auto u16 = [&](size_t o) { return uint16_t(uint8_t(b[o]) | uint8_t(b[o + 1]) << 8); };
  auto u32 = [&](size_t o) { return uint32_t(u16(o)) | uint32_t(u16(o + 2)) << 16; };
  EXPECT_EQ(b.substr(0, 4), "RIFF");
  EXPECT_EQ(u32(4), 36u + 10u);
  EXPECT_EQ(b.substr(8, 8), "WAVEfmt ");
  EXPECT_EQ(u16(20), 1);  // PCM
  EXPECT_EQ(u16(22), 1);  // mono
  EXPECT_EQ(u32(24), 16000u);
  EXPECT_EQ(u16(34), 16);
  EXPECT_EQ(b.substr(36, 4), "data");
  EXPECT_EQ(u32(40), 10u);
  const std::vector<int16_t> want = {0, 1, -3, 32767, -32768};
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(int16_t(u16(44 + 2 * i)), want[i]) << i;
}

TEST(Visemes, EnglishPhonemes) {
  for (const char* p : {"p", "b", "m"}) {
    bool mapped = false;
    EXPECT_EQ(VisemesOf(p, &mapped), std::vector<Viseme>{Viseme::kBilabial}) << p;
    EXPECT_TRUE(mapped);
  }
  EXPECT_EQ(VisemesOf("f"), std::vector<Viseme>{Viseme::kLabiodental});
  EXPECT_EQ(VisemesOf("aI"), (std::vector<Viseme>{Viseme::kOpen, Viseme::kCloseFront}));
  bool mapped = true;
  EXPECT_EQ(VisemesOf("u9", &mapped), std::vector<Viseme>{Viseme::kRoundedClose});
  EXPECT_FALSE(mapped);
  EXPECT_TRUE(IsPausePhoneme("_:"));
  EXPECT_TRUE(IsModifierPhoneme(";"));
  EXPECT_FALSE(IsModifierPhoneme("@"));
}

// "_ m a p a _" with a long silence after: closures on m and p only.
TEST(SpeechCurves, ClosuresVowelsAndRest) {
  const int frames = 200;
  const std::vector<std::vector<TimedPhoneme>> utts = {{{"_", 0, 100},
                                                        {"m", 100, 160},
                                                        {"a", 160, 300},
                                                        {"p", 300, 380},
                                                        {"a", 380, 560},
                                                        {"_", 560, 600}}};
  const std::vector<float> loudness(frames, 1.0f);
  SpeechCurves sc = MakeSpeechCurves(utts, loudness, frames);
  ASSERT_EQ(sc.coeffs.size(), size_t(frames) * kArkitCount);
  auto at = [&](int f, int k) { return sc.coeffs[size_t(f) * kArkitCount + k]; };
  for (int f = 0; f < frames; ++f) {
    const double t = f * 10 + 5;
    const bool bilabial = (t >= 100 && t < 160) || (t >= 300 && t < 380);
    EXPECT_EQ(sc.closure[f], bilabial ? 1.0f : 0.0f) << f;
    EXPECT_EQ(sc.speech[f] != 0, t >= 100 && t < 560) << f;
  }
  EXPECT_GT(at(22, kJawOpen), 0.2f) << "open vowel";
  EXPECT_LT(at(13, kJawOpen), at(22, kJawOpen));
  EXPECT_LT(at(150, kJawOpen), 1e-3f) << "long silence: the neutral face";
  ApplyClosure(sc.closure, sc.coeffs);
  for (int f : {10, 11, 12, 13, 14, 15, 30, 33, 37}) {
    EXPECT_EQ(at(f, kMouthClose), at(f, kJawOpen)) << f;
    for (int k : {kMouthLowerDownLeft, kMouthUpperUpRight, kMouthFunnel, kTongueOut})
      EXPECT_EQ(at(f, k), 0.0f) << f;
  }
  EXPECT_EQ(at(22, kMouthClose), 0.0f);
}

TEST(Espeak, SpeaksWithPhonemeEvents) {
  EspeakSynthesizer synth;
  EXPECT_EQ(synth.sample_rate(), 22050);
  const Utterance a = synth.Speak("Bob made a map.", "en-us", 150);
  ASSERT_GT(a.samples.size(), 22050u / 2);
  // espeak-ng carries synthesis state from call to call (speech_audio.h): a
  // repeat has the same phonemes and nearly the same length, not the same
  // samples. Whole runs are compared byte for byte by demo_generator_test.
  const Utterance b = synth.Speak("Bob made a map.", "en-us", 150);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) EXPECT_EQ(a.events[i].phoneme, b.events[i].phoneme);
  EXPECT_NEAR(double(b.samples.size()), double(a.samples.size()), 0.01 * a.samples.size());
  int bilabials = 0, last = -1;
  for (const PhonemeEvent& e : a.events) {
    bilabials += e.phoneme == "b" || e.phoneme == "m" || e.phoneme == "p";
    EXPECT_GE(e.start_ms, last);
    last = e.start_ms;
  }
  EXPECT_EQ(bilabials, 5) << "b, b, m, m, p";
  EXPECT_LE(last, a.end_ms);
  EXPECT_THROW(synth.Speak("x", "no-such-voice", 150), std::exception);
}

}  // namespace
}  // namespace ae::demo
