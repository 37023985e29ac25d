// Texture-basis EXR files through ReadTextureBasis, for an avatar with the
// ARKit coefficient names whose texture 0 is not loaded (the file's display
// window is the texture size) and whose texture 1 is 16 x 16.
#include <cstddef>
#include <cstdint>
#include <string>

#include "assets/arkit.h"
#include "decoder/avatar.h"
#include "decoder/texture_basis.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ae::Avatar avatar = [] {
    ae::Avatar a;
    a.coefficient_names = ae::assets::ArkitNames();
    a.textures.resize(2);
    a.textures[0].name = "unloaded";
    a.textures[1].name = "loaded";
    a.textures[1].width = a.textures[1].height = 16;
    a.textures[1].data.assign(16 * 16 * 3, 0.5f);
    return a;
  }();
  const std::string path = ae::fuzz::WriteScratchFile("basis.exr", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadTextureBasis(path, avatar, 0); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadTextureBasis(path, avatar, 1); });
  return 0;
}
