// ae_make_demo is deterministic: two runs write the same files, byte for
// byte, and leave no temporary files behind.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_dirs.h"

namespace {

namespace fs = std::filesystem;

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    files[fs::relative(e.path(), root).string()] = s.str();
  }
  return files;
}

TEST(DemoGenerator, TwoRunsWriteTheSameBytes) {
  std::map<std::string, std::string> runs[2];
  for (int i = 0; i < 2; ++i) {
    const std::string dir = ae::test::FreshTmpDir("demo_run" + std::to_string(i));
    const std::string cmd =
        std::string(AE_DEMO_GENERATOR) + " --out " + dir + " > " + dir + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    runs[i] = ReadTree(dir);
  }
  ASSERT_EQ(runs[0].size(), 1u + 6u * 3u + 6u * 12u);  // manifest, gt/audio/phonemes, predictions
  for (const auto& [name, bytes] : runs[0]) {
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name << ": temporary file left behind";
    EXPECT_GT(bytes.size(), 0u) << name;
    ASSERT_TRUE(runs[1].count(name)) << name << " missing from the second run";
    EXPECT_TRUE(bytes == runs[1].at(name)) << name << " differs between two runs";
  }
}

TEST(DemoGenerator, UsageError) {
  const std::string cmd = std::string(AE_DEMO_GENERATOR) + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

}  // namespace
