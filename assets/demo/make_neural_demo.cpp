// Writes the neural demo (assets/neural/README.md): the demo ground truth in
// the neural demo avatar's code space (amara_conversation [570, 930) encoded
// by the avatar's encoder, committed as codes), its code-space degradations
// (CodeDemoModels) and the manifest the batch tool reads.
//
// Usage: ae_make_neural_demo --codes CODES.npy --avatar REL --out DIR
//   CODES.npy  (T, D) float32 codes at 100 Hz
//   REL        the avatar descriptor, relative to DIR (the manifest's folder)
// Every file is written atomically; the output is deterministic.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "assets/demo/degradations.h"
#include "assets/demo/demo_scripts.h"
#include "assets/demo/demo_sequence.h"
#include "decoder/error.h"
#include "decoder/npy.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kId = "amara_dam_conversation";

void Run(const std::string& codes, const std::string& avatar, const fs::path& out) {
  const ae::NpyArray gt = ae::ReadNpy(codes);
  if (gt.shape.size() != 2 || gt.shape[0] < 2)
    throw ae::InputError(codes + ": expected (T, D) codes with T >= 2");
  for (const ae::demo::DemoModel& m : ae::demo::CodeDemoModels()) {
    std::error_code ec;
    fs::create_directories(out / "predictions" / m.name, ec);
    if (ec) throw ae::IoError((out / "predictions").string() + ": " + ec.message());
  }
  fs::create_directories(out / "gt");
  ae::WriteNpy((out / "gt" / (std::string(kId) + ".npy")).string(), gt.shape, gt.data.data());
  nlohmann::ordered_json manifest;
  manifest["schema"] = "avatar-eval/manifest";
  manifest["version"] = 1;
  manifest["sequences"] = nlohmann::ordered_json::array();
  manifest["sequences"].push_back({{"id", kId},
                                   {"avatar", avatar},
                                   {"subject", "amara"},
                                   {"task", "conversation"},
                                   {"gt", "gt/" + std::string(kId) + ".npy"},
                                   {"fps", ae::demo::kDemoFps}});
  manifest["models"] = nlohmann::ordered_json::array();
  for (const ae::demo::DemoModel& m : ae::demo::CodeDemoModels()) {
    const ae::NpyArray pred = m.apply(gt, 0);
    ae::WriteNpy((out / "predictions" / m.name / (std::string(kId) + ".npy")).string(), pred.shape,
                 pred.data.data());
    manifest["models"].push_back({{"name", m.name}, {"predictions", "predictions/" + m.name}});
  }
  ae::demo::WriteFileAtomic((out / "manifest.json").string(), manifest.dump(2) + "\n");
  std::printf("neural demo in %s: %zu frames x %zu codes, %zu models\n", out.string().c_str(),
              gt.shape[0], gt.shape[1], ae::demo::CodeDemoModels().size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7 || std::strcmp(argv[1], "--codes") != 0 || std::strcmp(argv[3], "--avatar") != 0 ||
      std::strcmp(argv[5], "--out") != 0) {
    std::fprintf(stderr, "usage: %s --codes CODES.npy --avatar REL --out DIR\n", argv[0]);
    return 2;
  }
  try {
    Run(argv[2], argv[4], argv[6]);
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "ae_make_neural_demo: %s\n", e.what());
    return e.kind() == ae::Error::Kind::kIo ? 4 : e.kind() == ae::Error::Kind::kInput ? 3 : 5;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ae_make_neural_demo: %s\n", e.what());
    return 5;
  }
  return 0;
}
