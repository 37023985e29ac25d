// The scoring commands through the binary: exit codes (pipeline/cli/exit_codes.h),
// one-line errors, and no output left behind on failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "decoder/npy.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using test::RunCli;

std::string Sweep() { return std::string(AE_ASSET_DIR) + "/demo/expression_sweep.npy"; }

TEST(ScoreCli, ScoresPrintsTheTableAndWritesResults) {
  const std::string dir = test::FreshTmpDir("cli_ok");
  const auto r = RunCli("score --detector oracle --gt " + Sweep() + " --pred " + Sweep() +
                        " --frames 0:8 --cache " + dir + "/cache --out " + dir + "/res");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| expression_sweep | 0 | 0 | 0 | 0 | 0 | 1 |"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/res/results.json"));
  const auto t = RunCli("table --format csv " + dir + "/res/results.json");
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("expression_sweep"), std::string::npos) << t.out;
  const auto m = RunCli("merge --out " + dir + "/merged " + dir + "/res/results.json");
  EXPECT_EQ(m.code, 0) << m.err;
  const auto c = RunCli("compare " + dir + "/res/results.json " + dir + "/merged/results.json");
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("| mouth.mse_px2 | px^2 | 0 | 0 | 0 |"), std::string::npos) << c.out;
}

TEST(ScoreCli, ExitCodesAndOneLineErrors) {
  const std::string dir = test::FreshTmpDir("cli_err");
  NpyArray a = ReadNpy(Sweep());
  WriteNpy(dir + "/short.npy", {10, a.cols()}, a.data.data());
  struct Case {
    std::string args;
    int code;
    std::string needle;
  };
  const std::string base =
      "score --detector oracle --cache " + dir + "/cache --out " + dir + "/out ";
  const Case cases[] = {
      {base + "--gt " + Sweep() + " --pred " + Sweep() + " --bogus", 2, "bogus"},
      {base + "--gt " + Sweep() + " --pred " + Sweep() + " --spp 3", 2, "spp = 3"},
      {base + "--gt " + Sweep() + " --pred " + Sweep() + " --frames 9:3", 2, "9:3"},
      {base + "--gt " + Sweep() + " --pred " + dir + "/short.npy", 3, "short.npy: 10 frames"},
      {base + "--gt " + dir + "/none.npy --pred " + Sweep(), 4, "none.npy"},
      {"table " + dir + "/none.json", 4, "none.json"},
      {"merge --out " + dir + "/m " + dir + "/short.npy", 3, "short.npy"},
  };
  for (const Case& c : cases) {
    const auto r = RunCli(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
    EXPECT_EQ(test::CountLines(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/out/results.json"));
  EXPECT_FALSE(fs::exists(dir + "/m/results.json"));
}

}  // namespace
}  // namespace ae
