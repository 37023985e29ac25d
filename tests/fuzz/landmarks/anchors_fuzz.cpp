// Anchors sidecars through ParseAnchorsFile, against a 12 x 12 vertex grid
// avatar (242 triangles) and the shipped schemes (assets/schemes; a sidecar
// may also name a scheme file relative to itself, in the scratch folder).
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/avatar.h"
#include "landmarks/anchors.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ae::Avatar avatar = [] {
    ae::Avatar a;
    const int n = 12;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        a.positions.emplace_back(0.01f * x, 0.01f * y, 0.0f);
        a.normals.emplace_back(0.0f, 0.0f, 1.0f);
        a.uvs.emplace_back(x / (n - 1.0f), y / (n - 1.0f));
      }
    for (int y = 0; y + 1 < n; ++y)
      for (int x = 0; x + 1 < n; ++x) {
        const uint32_t v = static_cast<uint32_t>(y * n + x);
        for (uint32_t i : {v, v + 1, v + n, v + 1, v + n + 1, v + n}) a.indices.push_back(i);
        a.triangle_material.insert(a.triangle_material.end(), 2, 0);
        a.triangle_object.insert(a.triangle_object.end(), 2, 0);
      }
    a.materials.emplace_back();
    return a;
  }();
  static const std::string scheme_dir = std::string(AE_SOURCE_DIR) + "/assets/schemes";
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = ae::fuzz::ScratchDir() + "/avatar.anchors.json";
  ae::fuzz::OnlyAeErrors([&] { ae::ParseAnchorsFile(text, source, avatar, scheme_dir); });
  return 0;
}
