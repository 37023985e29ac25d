// Scratch folders for tests: AE_TEST_TMP_DIR is defined per test target by
// ae_add_test (tests/CMakeLists.txt).
#pragma once

#include <filesystem>
#include <string>

namespace ae::test {

// An empty folder AE_TEST_TMP_DIR/name (removed and recreated).
inline std::string FreshTmpDir(const std::string& name) {
  const std::string d = std::string(AE_TEST_TMP_DIR) + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace ae::test
