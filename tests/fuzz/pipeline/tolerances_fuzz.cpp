// `check` tolerance files (ParseTolerances), then a lookup through the
// parsed globs, on the text in memory.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline/reports/check/check_job.h"
#include "tests/fuzz/only_ae_errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ae::fuzz::OnlyAeErrors([&] {
    const ae::ToleranceSet t = ae::ParseTolerances(text, "tolerances.json");
    t.For("mouth.mse_px2");
    t.For("task=descriptive/lip_closure.f1");
  });
  return 0;
}
