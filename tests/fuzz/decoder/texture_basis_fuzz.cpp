// Texture-basis EXR files through ReadTextureBasis, for an avatar with the
// ARKit coefficient names whose texture 0 is not loaded (the file's display
// window is the texture size) and whose texture 1 is 16 x 16.
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/texture_basis.h"
#include "tests/fuzz/decoder/texture_basis_avatar.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ae::Avatar avatar = ae::fuzz::TextureBasisAvatar();
  const std::string path = ae::fuzz::WriteScratchFile("basis.exr", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadTextureBasis(path, avatar, 0); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadTextureBasis(path, avatar, 1); });
  return 0;
}
