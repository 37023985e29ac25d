// Batch manifests through ReadManifest, and each model's prediction lookup.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline/batch/manifest.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("manifest.json", data, size);
  ae::fuzz::OnlyAeErrors([&] {
    const ae::Manifest m = ae::ReadManifest(path);
    for (const ae::ManifestModel& model : m.models)
      for (const ae::ManifestSequence& s : m.sequences) model.PredictionFor(s);
  });
  return 0;
}
