// glTF (.gltf JSON) avatars through LoadAvatar, images and texture basis
// included. The scratch folder holds the companions of the seed
// quad_external.gltf (tests/fuzz/companions/gltf: buffer.bin, texture.png,
// basis.exr), so inputs can reach external buffers, images and the basis;
// data: URIs work as always.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "decoder/gltf_loader.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const char* name : {"buffer.bin", "texture.png", "basis.exr"})
    ae::fuzz::WriteScratchFile(
        name, ae::fuzz::ReadSourceFile(std::string("tests/fuzz/companions/gltf/") + name));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("avatar.gltf", data, size);
  std::vector<std::string> warnings;
  ae::LoadOptions options;
  options.warnings = &warnings;
  ae::fuzz::OnlyAeErrors([&] { ae::LoadAvatar(path, options); });
  return 0;
}
