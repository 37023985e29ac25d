// Inputs the decoder's fuzz harnesses (tests/fuzz/decoder/) found bugs with, fed to
// the same readers: each must be refused with ae::Error, never crash.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "decoder/coefficient_file.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/template_mesh.h"
#include "decoder/texture_basis.h"
#include "tests/fuzz/decoder/texture_basis_avatar.h"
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

using fuzz::TextureBasisAvatar;

TEST(DecoderFuzzRegressions, ChannelListLongerThanItsDeclaredSizeIsRefused) {
  // The channels attribute declares 55 bytes but its list runs on past them
  // (no empty name where the size ends). OpenEXR reads channels up to the
  // empty name, so it read the rest of the header from the wrong byte and
  // allocated a 2 GB attribute there (8 s per file under the fuzzer).
  const std::string path =
      std::string(AE_TEST_DATA_DIR) + "/fuzz/texture_basis/chlist_list_past_its_size.exr";
  const Avatar a = TextureBasisAvatar();
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { ReadTextureBasis(path, a, 0); });
  EXPECT_EQ(e, path +
                   ": EXR header 0: attribute 'channels' (chlist) size 55: its channel list "
                   "does not end with the attribute's last byte");
}

TEST(DecoderFuzzRegressions, EveryKeptTextureBasisIsRefusedWithAnAeError) {
  const Avatar a = TextureBasisAvatar();
  for (const std::string& path : FuzzInputs("texture_basis"))
    for (int texture : {0, 1})
      EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { ReadTextureBasis(path, a, texture); }), "")
          << path << " texture " << texture;
}

TEST(DecoderFuzzRegressions, PlyListCountsAndIndicesThatAreNoWholeNumbersAreRefused) {
  // An ASCII face count of 5.67e116 was cast to size_t (undefined
  // behaviour, UBSan); NaN counts and indices passed the range checks.
  const std::string path =
      std::string(AE_TEST_DATA_DIR) + "/fuzz/template_mesh/ascii_list_count_beyond_size_t.ply";
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { LoadTemplateAvatar(path); });
  EXPECT_NE(e.find(path + ": element face row 0, property vertex_indicesent: list count "
                          "5.6666666666666668e+116: expected a whole number of items the file "
                          "can hold"),
            std::string::npos)
      << e;
}

TEST(DecoderFuzzRegressions, PlyElementCountTheFileCannotHoldIsRefusedBeforeAllocating) {
  // "element vertex 2777777777" in a file of a few hundred bytes: 66 GB of
  // positions were allocated before a row was read (out of memory).
  const std::string path =
      std::string(AE_TEST_DATA_DIR) + "/fuzz/template_mesh/element_count_beyond_the_file.ply";
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { LoadTemplateAvatar(path); });
  EXPECT_NE(e.find(path + ": element vertex 2777777777: 3 values per row, and the file has "),
            std::string::npos)
      << e;
}

TEST(DecoderFuzzRegressions, EveryKeptTemplateMeshIsRefusedWithAnAeError) {
  for (const std::string& path : FuzzInputs("template_mesh"))
    EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { LoadTemplateAvatar(path); }), "") << path;
}

}  // namespace
}  // namespace ae
