// Neural avatar descriptors (decoder/neural/neural_model.h) through
// ReadNeuralModel, beside a copy of the committed test decoder
// (tests/data/neural/torch_decoder.onnx, as decoder.onnx) and the tetrahedron
// template (head.obj), so a descriptor naming them gets through to the
// checks of its inputs and outputs against the file's declarations.
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/neural/neural_model.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ae::fuzz::WriteScratchFile("decoder.onnx",
                             ae::fuzz::ReadSourceFile("tests/data/neural/torch_decoder.onnx"));
  ae::fuzz::WriteScratchFile(
      "head.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("head.neural.json", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNeuralModel(path); });
  return 0;
}
