// Vertex-set sidecars (NAME.vertex_sets.json: lips, face, upper_face)
// through ParseVertexSets, for an avatar of 64 vertices on a grid (so that
// the upper-face rule, which reads positions, has something to split).
#include <cstddef>
#include <cstdint>
#include <string>

#include "decoder/avatar.h"
#include "metrics/geometry.h"
#include "tests/fuzz/only_ae_errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ae::Avatar avatar = [] {
    ae::Avatar a;
    for (int i = 0; i < 64; ++i)
      a.positions.push_back(glm::vec3(0.01f * (i % 8), 0.01f * (i / 8), 0.0f));
    return a;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  ae::fuzz::OnlyAeErrors([&] { ae::ParseVertexSets(text, "input.vertex_sets.json", avatar); });
  return 0;
}
