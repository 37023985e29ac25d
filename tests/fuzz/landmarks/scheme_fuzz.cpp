// Landmark scheme JSON through ParseLandmarkScheme, and the scheme's own
// derived views (indices per region, the mirror map).
#include <cstddef>
#include <cstdint>
#include <string>

#include "landmarks/scheme.h"
#include "tests/fuzz/only_ae_errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ae::fuzz::OnlyAeErrors([&] {
    const ae::LandmarkScheme s = ae::ParseLandmarkScheme(text, "scheme.json");
    for (const std::string& r : s.regions) s.Indices(r);
    s.MirrorMap();
  });
  return 0;
}
