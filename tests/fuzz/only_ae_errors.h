// The one outcome a harness accepts besides success: the reader refusing the
// input with ae::Error. Anything else it throws propagates out of
// LLVMFuzzerTestOneInput, which libFuzzer reports as a crash (an uncaught
// exception aborts), so a reader leaking std::out_of_range,
// nlohmann::json::type_error or std::bad_alloc is found like a segfault.
#pragma once

#include "decoder/error.h"

namespace ae::fuzz {

template <typename F>
void OnlyAeErrors(F&& read) {
  try {
    read();
  } catch (const ae::Error&) {
  }
}

}  // namespace ae::fuzz
