// .npz coefficient captures through ReadCoefficientFile, as every
// --gt / --pred / --coeffs reads them (named columns, and vertex positions).
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/coefficient_file.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("input.npz", data, size);
  ae::CoefficientFileOptions options;
  ae::fuzz::OnlyAeErrors([&] { ae::ReadCoefficientFile(path, options); });
  options.vertex_positions = true;
  options.positional_names = {"jawOpen", "mouthClose"};
  ae::fuzz::OnlyAeErrors([&] { ae::ReadCoefficientFile(path, options); });
  return 0;
}
