// The generator is deterministic: a fresh run writes exactly the bytes the
// build wrote, and the landmark scheme it writes is the committed one.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/test_dirs.h"

namespace {

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  EXPECT_TRUE(f.good()) << p;
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Generator, SameGeneratorSameBytes) {
  namespace fs = std::filesystem;
  const fs::path out = fs::path(ae::test::TmpRoot()) / "generator_determinism";
  fs::remove_all(out);
  const std::string cmd = std::string(AE_GENERATOR) + " --out " + out.string() +
                          " --only kenji > " +
                          (out.parent_path() / "generator_determinism.log").string();
  fs::create_directories(out.parent_path());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const fs::path built = fs::path(AE_ASSET_DIR) / "avatars";
  for (const char* f : {"kenji.gltf", "kenji.bin", "kenji_albedo.png", "kenji_basis.exr"}) {
    const std::string a = Slurp(out / "avatars" / "kenji" / f);
    const std::string b = Slurp(built / "kenji" / f);
    EXPECT_GT(a.size(), 0u) << f;
    EXPECT_TRUE(a == b) << f << " differs between two generator runs";
  }
  EXPECT_EQ(Slurp(out / "avatars" / "landmark_scheme.json"),
            Slurp(fs::path(AE_SOURCE_DIR) / "assets" / "landmark_scheme.json"))
      << "assets/landmark_scheme.json is out of date: copy the generated one";
  // No partial output is left behind.
  for (const auto& e : fs::directory_iterator(out / "avatars"))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
}

TEST(Generator, RejectsAnUnknownIdentity) {
  const std::string out = ae::test::TmpRoot() + "/generator_bad";
  const std::string cmd =
      std::string(AE_GENERATOR) + " --out " + out + " --only nobody 2> " + out + ".err";
  const int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  std::ifstream f(out + ".err");
  std::string line;
  std::getline(f, line);
  EXPECT_NE(line.find("nobody"), std::string::npos) << line;
  EXPECT_NE(line.find("amara, kenji, lukas"), std::string::npos) << line;
}

}  // namespace
