// Scratch folders for tests: AE_TEST_TMP_DIR is defined per test target by
// ae_add_test (tests/CMakeLists.txt).
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ae::test {

// This process's scratch root: AE_TEST_TMP_DIR/<gtest filter>. ctest runs each
// discovered test as its own process with --gtest_filter=Suite.Name, several at
// once (-j), so a folder named only by the test file would be removed by one
// test while another writes into it. The filter is set before any test or
// SetUpTestSuite runs; a hand run of the whole binary uses "all". The folder
// exists on return.
inline std::string TmpRoot() {
  std::string f = GTEST_FLAG_GET(filter);
  if (f.empty() || f == "*") f = "all";
  for (char& c : f)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  if (f.size() > 120) f.resize(120);
  const std::string root = std::string(AE_TEST_TMP_DIR) + "/" + f;
  std::filesystem::create_directories(root);
  return root;
}

// An empty folder TmpRoot()/name (removed and recreated).
inline std::string FreshTmpDir(const std::string& name) {
  const std::string d = TmpRoot() + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The bytes of a file ("" when it cannot be read).
inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace ae::test
