// Template meshes (VOCASET/FLAME- and BIWI-style OBJ and PLY) through
// LoadTemplateAvatar: the same bytes as input.obj and as input.ply, so each
// reader (decoder/obj_reader.h, decoder/ply_reader.h) and the avatar built
// from what it read (fanned faces, normals, framing camera) see every input.
// No descriptor is beside them (template_descriptor_fuzz fuzzes that).
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/template_mesh.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (const char* name : {"input.obj", "input.ply"}) {
    const std::string path = ae::fuzz::WriteScratchFile(name, data, size);
    ae::fuzz::OnlyAeErrors([&] { ae::LoadTemplateAvatar(path); });
  }
  return 0;
}
