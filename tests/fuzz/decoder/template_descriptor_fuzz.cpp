// The avatar descriptor beside a template mesh (NAME.avatar.json: units,
// frame, albedo, camera) through LoadTemplateAvatar, on a fixed valid
// tetrahedron OBJ written once at start-up.
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/template_mesh.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

namespace {

std::string mesh_path;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mesh_path = ae::fuzz::WriteScratchFile(
      "head.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ae::fuzz::WriteScratchFile("head.avatar.json", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::LoadTemplateAvatar(mesh_path); });
  return 0;
}
