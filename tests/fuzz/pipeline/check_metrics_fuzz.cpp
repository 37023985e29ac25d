// The `check` parser of results documents (ParseMetricsFile: metrics,
// regions and the comparability facts), on the text in memory.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline/reports/check/check_job.h"
#include "tests/fuzz/only_ae_errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ae::fuzz::OnlyAeErrors([&] { ae::ParseMetricsFile(text, "results.json"); });
  return 0;
}
