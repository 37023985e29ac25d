// ONNX files through ReadOnnxInfo (the ONNX project's protobuf classes):
// what `info` prints and what a neural descriptor is checked against.
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/neural/onnx_info.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("input.onnx", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadOnnxInfo(path); });
  return 0;
}
