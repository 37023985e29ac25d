// Folder comparisons for tests (GoogleTest expectations).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/test_dirs.h"

namespace ae::test {

// Every file of folder `a` has the same bytes in folder `b`, and vice versa;
// `a` holds more than `min_files` files.
inline void ExpectSameFolder(const std::string& a, const std::string& b, int min_files = 5) {
  namespace fs = std::filesystem;
  int n = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    const std::string name = e.path().filename().string();
    ASSERT_TRUE(fs::exists(b + "/" + name)) << b << ": no " << name;
    EXPECT_EQ(ReadWholeFile(e.path().string()), ReadWholeFile(b + "/" + name))
        << a << " vs " << b << ": " << name << " differs";
    ++n;
  }
  for (const auto& e : fs::directory_iterator(b))
    EXPECT_TRUE(fs::exists(a + "/" + e.path().filename().string())) << e.path();
  EXPECT_GT(n, min_files) << a;
}

}  // namespace ae::test
