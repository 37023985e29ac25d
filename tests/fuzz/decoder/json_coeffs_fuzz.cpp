// Audio-to-face JSON coefficient exports through ReadCoefficientFile.
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/coefficient_file.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("input.json", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadCoefficientFile(path, ae::CoefficientFileOptions{}); });
  return 0;
}
