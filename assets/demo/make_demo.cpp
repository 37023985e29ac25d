// Writes the demo data set: for amara, kenji and lukas a descriptive and a
// conversation sequence (ground truth ARKit-52 at 100 Hz, 16 kHz speech,
// phoneme record), twelve degraded "model" predictions of each, and the
// manifest the batch tool reads (assets/README.md, "Demo data").
//
// Usage: ae_make_demo --out DIR
// Every file is written atomically (temporary name, then rename); the output
// is deterministic.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "assets/arkit.h"
#include "assets/demo/degradations.h"
#include "assets/demo/demo_scripts.h"
#include "assets/demo/demo_sequence.h"
#include "assets/demo/speech_audio.h"
#include "decoder/error.h"
#include "decoder/npy.h"

namespace {

namespace fs = std::filesystem;
using ae::demo::DemoModels;

void MakeDirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw ae::IoError(p.string() + ": cannot create folder: " + ec.message());
}

void Run(const fs::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  MakeDirs(out / "gt");
  MakeDirs(out / "audio");
  MakeDirs(out / "phonemes");
  for (const ae::demo::DemoModel& m : DemoModels()) MakeDirs(out / "predictions" / m.name);

  nlohmann::ordered_json manifest;
  manifest["schema"] = "avatar-eval/manifest";
  manifest["version"] = 1;
  manifest["sequences"] = nlohmann::ordered_json::array();
  ae::demo::EspeakSynthesizer synth;
  const std::vector<ae::demo::Script>& scripts = ae::demo::DemoScripts();
  for (size_t i = 0; i < scripts.size(); ++i) {
    const auto ts = std::chrono::steady_clock::now();
    const ae::demo::DemoSequence seq = ae::demo::BuildDemoSequence(scripts[i], synth);
    ae::NpyArray gt;
    gt.shape = {static_cast<size_t>(seq.frames), static_cast<size_t>(ae::assets::kArkitCount)};
    gt.data = seq.gt;
    ae::WriteNpy((out / "gt" / (seq.id + ".npy")).string(), gt.shape, gt.data.data());
    ae::demo::WriteWav16((out / "audio" / (seq.id + ".wav")).string(), seq.audio,
                         ae::demo::kDemoAudioRate);
    ae::demo::WriteFileAtomic((out / "phonemes" / (seq.id + ".json")).string(), seq.phonemes_json);
    for (const ae::demo::DemoModel& m : DemoModels()) {
      const ae::NpyArray pred = m.apply(gt, static_cast<int>(i));
      ae::WriteNpy((out / "predictions" / m.name / (seq.id + ".npy")).string(), pred.shape,
                   pred.data.data());
    }
    manifest["sequences"].push_back({{"id", seq.id},
                                     {"avatar", seq.avatar},
                                     {"subject", seq.avatar},
                                     {"task", seq.task},
                                     {"gt", "gt/" + seq.id + ".npy"},
                                     {"audio", "audio/" + seq.id + ".wav"},
                                     {"fps", ae::demo::kDemoFps}});
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    std::printf("%-20s %d frames (%.2f s), closures %d / %d speech frames (%.1f %%), %.2f s\n",
                seq.id.c_str(), seq.frames, seq.frames / 100.0, seq.closure_frames,
                seq.speech_frames, 100.0 * seq.closure_frames / std::max(seq.speech_frames, 1),
                secs);
  }
  manifest["models"] = nlohmann::ordered_json::array();
  for (const ae::demo::DemoModel& m : DemoModels())
    manifest["models"].push_back({{"name", m.name}, {"predictions", "predictions/" + m.name}});
  ae::demo::WriteFileAtomic((out / "manifest.json").string(), manifest.dump(2) + "\n");
  std::printf("demo data in %s, %.2f s\n", out.string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || std::strcmp(argv[1], "--out") != 0) {
    std::fprintf(stderr, "usage: %s --out DIR\n", argv[0]);
    return 2;
  }
  try {
    Run(argv[2]);
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "ae_make_demo: %s\n", e.what());
    return e.kind() == ae::Error::Kind::kIo ? 4 : e.kind() == ae::Error::Kind::kInput ? 3 : 5;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ae_make_demo: %s\n", e.what());
    return 5;
  }
  return 0;
}
