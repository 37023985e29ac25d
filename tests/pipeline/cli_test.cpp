// Runs the avatar-eval binary as a user would: exit codes, one-line errors,
// and outputs that appear only on success.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "decoder/npy.h"
#include "render/image_io.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;

namespace {

using ae::test::CliRun;

CliRun Cli(const std::string& args) { return ae::test::RunCli(args); }

std::string Tmp(const std::string& name) {
  const fs::path p = fs::path(ae::test::TmpRoot()) / name;
  fs::remove_all(p);
  return p.string();
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kSweep = std::string(AE_ASSET_DIR) + "/demo/expression_sweep.npy";

TEST(Cli, HelpAndVersionSucceed) {
  EXPECT_EQ(Cli("--help").code, 0);
  EXPECT_EQ(Cli("--version").code, 0);
  CliRun r = Cli("render --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--coeffs"), std::string::npos);
  EXPECT_EQ(Cli("info --help").code, 0);
}

TEST(Cli, UnknownFlagIsAOneLineUsageError) {
  CliRun r = Cli("render --bogus 1 --out " + Tmp("bogus"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  EXPECT_EQ(Cli("frobnicate").code, 2);
  EXPECT_EQ(Cli("").code, 2);  // a subcommand is required
}

TEST(Cli, BadOptionValuesAreUsageErrors) {
  CliRun r = Cli("render --set jawOpen=1 --spp 3 --out " + Tmp("spp3"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("spp = 3"), std::string::npos) << r.err;
  r = Cli("render --set noSuchShape=1 --out " + Tmp("noshape"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("noSuchShape"), std::string::npos) << r.err;
  EXPECT_EQ(Cli("render --set jawOpen=1 --format tiff --out " + Tmp("tiff")).code, 2);
  EXPECT_EQ(Cli("info --avatar nobody").code, 3);
}

TEST(Cli, MissingFileIsAnIoErrorNamingIt) {
  const std::string out = Tmp("missing");
  CliRun r = Cli("render --coeffs /nonexistent/seq.npy --out " + out);
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.err.find("/nonexistent/seq.npy"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, WrongShapeAndNaNAreBadInputAndLeaveNoOutput) {
  const std::string seq = Tmp("d51.npy");
  std::vector<float> zeros(2 * 51, 0.0f);
  ae::WriteNpy(seq, {2, 51}, zeros.data());
  const std::string out = Tmp("d51_out");
  CliRun r = Cli("render --coeffs " + seq + " --out " + out);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("51 columns"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("52 coefficients"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  std::vector<float> data(3 * 52, 0.0f);
  data[2 * 52 + 17] = std::numeric_limits<float>::infinity();
  const std::string nan_seq = Tmp("inf.npy");
  ae::WriteNpy(nan_seq, {3, 52}, data.data());
  r = Cli("render --coeffs " + nan_seq + " --out " + out);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("frame 2, column 17 (jawOpen)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, RendersNamedCoefficientsToOnePng) {
  const std::string out = Tmp("set_out");
  CliRun r = Cli("render --set jawOpen=1 --set mouthSmileLeft=0.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out + "/frame_000000.png"));
  size_t n = 0;
  for (auto it = fs::directory_iterator(out); it != fs::directory_iterator(); ++it) ++n;
  EXPECT_EQ(n, 1u);  // no staging folder left behind
}

TEST(Cli, SequenceRenderIsIdenticalAtAnyThreadCount) {
  const std::string a = Tmp("t1"), b = Tmp("t2");
  ASSERT_EQ(Cli("render --coeffs " + kSweep + " --frames 20:22 --threads 1 --out " + a).code, 0);
  ASSERT_EQ(Cli("render --coeffs " + kSweep + " --frames 20:22 --threads 2 --out " + b).code, 0);
  for (const char* f : {"/frame_000020.png", "/frame_000021.png"}) {
    const std::string x = ReadFile(a + f), y = ReadFile(b + f);
    ASSERT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f;
  }
  EXPECT_FALSE(fs::exists(a + "/frame_000022.png"));
}

TEST(Cli, InfoDescribesTheDefaultAvatar) {
  CliRun r = Cli("info");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("coefficients 52"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("landmarks    100"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("jawOpen"), std::string::npos);
  EXPECT_NE(r.out.find("camera       position"), std::string::npos);
}

// Anchors from a sidecar are the ones info reports (the neural demo avatar's
// template has no extras), with the scheme and the file.
TEST(Cli, InfoReportsTheAnchorsScoreUses) {
  CliRun r = Cli("info --avatar amara_dam");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("landmarks    100 (scheme avatar-eval-100, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("amara_dam.anchors.json)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  mouth  32\n"), std::string::npos) << r.out;
  r = Cli("info");
  EXPECT_NE(r.out.find("landmarks    100 (scheme avatar-eval-100, glTF extras)"), std::string::npos)
      << r.out;
}

TEST(Cli, ContactSheetHasOneCellPerAvatarAndExpression) {
  const std::string out = Tmp("sheet.png");
  CliRun r = Cli("contact-sheet --avatar kenji --avatar lukas --downscale 8 --spp 1 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const ae::Image sheet = ae::ReadImage(out);
  // 7 default columns of 960/8 px after a 110 px name band; 2 rows of 640/8 px + 28 px labels.
  EXPECT_EQ(sheet.width, 110 + 7 * 120);
  EXPECT_EQ(sheet.height, 2 * (28 + 80));
  EXPECT_EQ(Cli("contact-sheet --downscale 0 --out " + out).code, 2);
}

}  // namespace
