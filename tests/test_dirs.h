// Scratch folders for tests: AE_TEST_TMP_DIR is defined per test target by
// ae_add_test (tests/CMakeLists.txt).
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ae::test {

// An empty folder AE_TEST_TMP_DIR/name (removed and recreated).
inline std::string FreshTmpDir(const std::string& name) {
  const std::string d = std::string(AE_TEST_TMP_DIR) + "/" + name;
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
