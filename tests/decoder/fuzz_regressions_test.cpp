// Inputs the decoder's fuzz harnesses (tests/fuzz/decoder/) found bugs with, fed to
// the same readers: each must be refused with ae::Error, never crash.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "decoder/coefficient_file.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "tests/fuzz_inputs.h"

namespace ae {
namespace {

using test::FuzzInputs;
using test::ReadRefusingOnlyWithAeError;

Avatar LoadQuietly(const std::string& path) {
  std::vector<std::string> warnings;
  LoadOptions o;
  o.warnings = &warnings;
  return LoadAvatar(path, o);
}

TEST(DecoderFuzzRegressions, GlbImageBufferViewPastItsBufferIsRefused) {
  // The image's bufferView ends one byte after buffers[0].byteLength: tinygltf
  // copied it to the image loader reading past the buffer (heap overflow).
  const std::string path = std::string(AE_TEST_DATA_DIR) + "/fuzz/glb/image_view_past_buffer.glb";
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { LoadQuietly(path); });
  EXPECT_EQ(e, path +
                   ": bufferViews[6]: byteOffset 240 + byteLength 120 exceeds "
                   "buffers[0].byteLength 359 (images[0].bufferView)");
}

TEST(DecoderFuzzRegressions, EveryKeptGltfAndGlbIsRefusedWithAnAeError) {
  for (const char* reader : {"gltf", "glb"})
    for (const std::string& path : FuzzInputs(reader))
      EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { LoadQuietly(path); }), "") << path;
}

TEST(DecoderFuzzRegressions, EveryKeptCoefficientFileIsRefusedWithAnAeError) {
  for (const char* reader : {"npz"})
    for (const std::string& path : FuzzInputs(reader)) {
      CoefficientFileOptions o;
      o.format = reader;
      EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { ReadCoefficientFile(path, o); }), "")
          << path;
    }
}

}  // namespace
}  // namespace ae
