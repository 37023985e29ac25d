// The demo audio does not depend on what ran in the process before the
// synthesis, nor on the state of $HOME (assets/demo/speech_audio.cpp): each
// case speaks in a child process forked from this one, which never starts
// espeak-ng itself (espeak-ng cannot be re-initialised in a process).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "assets/demo/speech_audio.h"

namespace ae::demo {
namespace {

namespace fs = std::filesystem;

// FNV-1a of the samples and phoneme times of one utterance of a voice with
// breath noise ("+f2", amara's voice), spoken in a fresh child process after
// `rand_calls` calls of rand() (libpulse made a varying number of them in
// espeak_Initialize) with HOME = `home`. 0 when the child failed.
uint64_t SpeakInChild(int rand_calls, const std::string& home) {
  int fd[2];
  if (::pipe(fd) != 0) return 0;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fd[0]);
    ::setenv("HOME", home.c_str(), 1);
    ::unsetenv("PULSE_SERVER");
    uint64_t h = 1469598103934665603ull;
    try {
      EspeakSynthesizer synth;
      for (int i = 0; i < rand_calls; ++i) (void)std::rand();
      const Utterance u = synth.Speak("Bakers pile warm bread beside baskets.", "en-us+f2", 150);
      for (float s : u.samples)
        h = (h ^ static_cast<uint64_t>(static_cast<int64_t>(s))) * 1099511628211ull;
      for (const PhonemeEvent& e : u.events)
        h = (h ^ static_cast<uint64_t>(e.start_ms)) * 1099511628211ull;
    } catch (...) {
      h = 0;
    }
    const bool ok = ::write(fd[1], &h, sizeof h) == static_cast<ssize_t>(sizeof h);
    ::_exit(ok ? 0 : 1);
  }
  ::close(fd[1]);
  uint64_t h = 0;
  if (::read(fd[0], &h, sizeof h) != static_cast<ssize_t>(sizeof h)) h = 0;
  ::close(fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? h : 0;
}

fs::path FreshDir(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("ae_speech_rand_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(EspeakIsolation, AudioDoesNotDependOnEarlierRandCalls) {
  const std::string home = FreshDir("home").string();
  const uint64_t a = SpeakInChild(0, home);
  ASSERT_NE(a, 0u);
  EXPECT_EQ(SpeakInChild(408, home), a);
  EXPECT_EQ(SpeakInChild(1, home), a);
}

TEST(EspeakIsolation, FreshHomeGivesTheSameAudioAndStaysUntouched) {
  const fs::path h1 = FreshDir("h1"), h2 = FreshDir("h2");
  const uint64_t a = SpeakInChild(0, h1.string());
  ASSERT_NE(a, 0u);
  EXPECT_EQ(SpeakInChild(0, h2.string()), a);
  EXPECT_EQ(SpeakInChild(0, h1.string()), a) << "a second run with the same HOME";
  // No sound server was contacted: nothing was created under HOME.
  EXPECT_TRUE(fs::is_empty(h1)) << fs::directory_iterator(h1)->path();
  EXPECT_TRUE(fs::is_empty(h2));
}

}  // namespace
}  // namespace ae::demo
