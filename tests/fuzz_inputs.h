// The inputs the fuzz harnesses (tests/fuzz/) found a bug with, kept under
// tests/data/fuzz/<reader>/ (the harness's reader name) for the
// fuzz_regressions tests of each module.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "decoder/error.h"

namespace ae::test {

// Every file of tests/data/fuzz/<reader>/, sorted.
inline std::vector<std::string> FuzzInputs(const std::string& reader) {
  std::vector<std::string> out;
  const std::filesystem::path dir = std::filesystem::path(AE_TEST_DATA_DIR) / "fuzz" / reader;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Runs `read` on `path`: success or ae::Error pass; any other exception
// fails the test naming the file (a crash ends the test binary, as it should).
// Returns the ae::Error's message ("" on success).
inline std::string ReadRefusingOnlyWithAeError(const std::string& path,
                                               const std::function<void()>& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": threw a non-ae::Error: " << e.what();
  }
  return "";
}

}  // namespace ae::test
