// `score --items` files through ReadScoreItems.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline/scoring/score_items.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("items.json", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadScoreItems(path); });
  return 0;
}
