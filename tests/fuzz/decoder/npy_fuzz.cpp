// .npy readers: the float reader behind coefficient sequences, the exact
// typed readers of results arrays, the string reader of .npz names and the
// landmark shape model (an .npy), all on the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "decoder/npy.h"
#include "landmarks/shape_model.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("input.npy", data, size);
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::vector<size_t> shape;
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNpy(path); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadCoefficientSequence(path); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNpyF64(path, &shape); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNpyI64(path, &shape); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNpyU8(path, &shape); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadNpyStringsBytes("input.npy", bytes); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadShapeModel(path); });
  return 0;
}
