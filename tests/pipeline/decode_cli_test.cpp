// `avatar-eval decode`: vertices and texels of decoded frames as .npy files,
// equal to what the Decoder gives in-process.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

const std::string kAmara = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";
const std::string kGt = std::string(AE_ASSET_DIR) + "/demo/gt/amara_descriptive.npy";

TEST(DecodeCli, VerticesAndTexelsAreTheDecodersBytes) {
  const std::string dir = test::FreshTmpDir("decode_cli");
  const std::vector<int64_t> list = {10, 5, 84234};
  WriteNpyI64(dir + "/list.npy", {3}, list.data());
  const test::CliRun run = test::RunCli(
      "decode --avatar amara --coeffs " + kGt + " --frames 600:604 --vertex-list " + dir +
      "/list.npy --texture-rect 580,330,8,6 --texture-scale 2 --out " + dir + "/out");
  ASSERT_EQ(run.code, 0) << run.err;
  const NpyArray v = ReadNpy(dir + "/out/vertices.npy");
  const NpyArray t = ReadNpy(dir + "/out/texture.npy");
  ASSERT_EQ(v.shape, (std::vector<size_t>{4, 3, 3}));
  ASSERT_EQ(t.shape, (std::vector<size_t>{4, 3, 4, 3}));
  const Avatar a = LoadAvatar(kAmara);
  const Decoder d(a);
  const NpyArray gt = ReadNpy(kGt);
  for (int f = 0; f < 4; ++f) {
    const std::vector<float> w(gt.data.begin() + (600 + f) * gt.cols(),
                               gt.data.begin() + (601 + f) * gt.cols());
    const Frame fr = d.Decode(w);
    for (size_t k = 0; k < list.size(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(v.data[(f * 3 + k) * 3 + c], fr.positions[list[k]][c]);
    const Texture& tex = FrameTexture(a, fr, 0);
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 4; ++x)
        for (int c = 0; c < 3; ++c) {
          double sum = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              sum +=
                  tex.data[((330 + 2 * y + dy) * tex.width + 580 + 2 * x + dx) * tex.channels + c];
          ASSERT_EQ(t.data[((f * 3 + y) * 4 + x) * 3 + c], static_cast<float>(sum / 4));
        }
  }
}

TEST(DecodeCli, TexelsFollowTheTextureBasis) {
  const std::string dir = test::FreshTmpDir("decode_cli_basis");
  // The GT's most closed left eye against its most open one: eyeBlinkLeft's
  // basis layer (144x71 at (582, 331)) darkens the lid.
  const Avatar a = LoadAvatar(kAmara);
  const NpyArray gt = ReadNpy(kGt);
  const int blink = a.coefficient_index("eyeBlinkLeft");
  size_t lo = 0, hi = 0;
  for (size_t f = 0; f < gt.rows(); ++f) {
    if (gt.data[f * gt.cols() + blink] < gt.data[lo * gt.cols() + blink]) lo = f;
    if (gt.data[f * gt.cols() + blink] > gt.data[hi * gt.cols() + blink]) hi = f;
  }
  ASSERT_GT(gt.data[hi * gt.cols() + blink], 0.5f);
  float mean[2];
  for (int i = 0; i < 2; ++i) {
    const size_t f = i ? hi : lo;
    const test::CliRun run =
        test::RunCli("decode --avatar amara --coeffs " + kGt + " --frames " + std::to_string(f) +
                     ":" + std::to_string(f + 1) + " --texture-rect 582,331,144,71 --out " + dir +
                     "/" + std::to_string(i));
    ASSERT_EQ(run.code, 0) << run.err;
    const NpyArray t = ReadNpy(dir + "/" + std::to_string(i) + "/texture.npy");
    double sum = 0;
    for (float x : t.data) sum += x;
    mean[i] = static_cast<float>(sum / t.data.size());
  }
  EXPECT_NE(mean[0], mean[1]);
}

TEST(DecodeCli, BadOptionsAreOneLineErrorsAndWriteNothing) {
  const std::string dir = test::FreshTmpDir("decode_cli_errors");
  for (const std::string& bad : {std::string(" --texture-rect 1,2,3"),
                                 std::string(" --texture-rect 0,0,5,4 --texture-scale 2"),
                                 std::string(" --texture-rect 1000,0,100,4"),
                                 std::string(" --vertex-list ") + dir + "/list.npy"}) {
    const std::vector<int64_t> list = {-1};
    WriteNpyI64(dir + "/list.npy", {1}, list.data());
    const test::CliRun run = test::RunCli("decode --avatar amara --coeffs " + kGt +
                                          " --frames 0:2" + bad + " --out " + dir + "/out");
    EXPECT_NE(run.code, 0) << bad;
    EXPECT_EQ(test::CountLines(run.err), 1) << bad << ": " << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/vertices.npy")) << bad;
  }
}

}  // namespace
}  // namespace ae
