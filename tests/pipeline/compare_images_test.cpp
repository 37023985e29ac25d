// `avatar-eval compare-images`: idiff-style thresholds, mismatches, folder
// mode, the difference image, and the exit codes of the binary.
#include "pipeline/reports/compare_images_job.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "render/image.h"
#include "render/image_io.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;

namespace ae {
namespace {

constexpr int kW = 16, kH = 8;

template <typename T>
void WriteRaw(const std::string& path, int w, int h, int channels, const std::vector<T>& px,
              OIIO::TypeDesc type) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << path;
  OIIO::ImageSpec spec(w, h, channels, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(type, px.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

void WriteU8(const std::string& path, const std::vector<uint8_t>& px, int channels = 3, int w = kW,
             int h = kH) {
  WriteRaw(path, w, h, channels, px, OIIO::TypeDesc::UINT8);
}

void WriteF32(const std::string& path, const std::vector<float>& px, int channels = 3) {
  WriteRaw(path, kW, kH, channels, px, OIIO::TypeDesc::FLOAT);
}

// A smooth 8-bit gradient, `channels` per pixel.
std::vector<uint8_t> Pattern(int channels = 3, int w = kW, int h = kH) {
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        px[(static_cast<size_t>(y) * w + x) * channels + c] =
            static_cast<uint8_t>(40 + 10 * x + 7 * y + 30 * c);
  return px;
}

size_t At(int x, int y, int c, int channels = 3) {
  return (static_cast<size_t>(y) * kW + x) * channels + c;
}

std::vector<float> ReadFloat(const std::string& path, int* channels) {
  OIIO::ImageBuf buf(path);
  EXPECT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << buf.geterror();
  *channels = buf.nchannels();
  std::vector<float> px(static_cast<size_t>(buf.spec().width) * buf.spec().height * *channels);
  EXPECT_TRUE(buf.get_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, px.data()));
  return px;
}

CompareImagesOptions Options(const std::string& ref, const std::string& test) {
  CompareImagesOptions o;
  o.reference = ref;
  o.test = test;
  return o;
}

std::string ErrorOf(const CompareImagesOptions& o, Error::Kind* kind = nullptr) {
  try {
    RunCompareImages(o);
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "";
}

size_t Entries(const std::string& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(CompareImages, IdenticalImagesPassWithZeroError) {
  const std::string d = test::FreshTmpDir("cmp_identical");
  Image img;
  img.width = kW;
  img.height = kH;
  img.rgb.resize(img.pixel_count() * 3);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<float>(i % 97) / 97.0f;
  WritePng(d + "/a.png", img);
  WritePng(d + "/b.png", img);
  const CompareImagesResult r = RunCompareImages(Options(d + "/a.png", d + "/b.png"));
  ASSERT_EQ(r.images.size(), 1u);
  const ImageComparison& c = r.images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kPass);
  EXPECT_TRUE(c.compared);
  EXPECT_EQ(c.max_error, 0.0);
  EXPECT_EQ(c.mean_error, 0.0);
  EXPECT_TRUE(std::isinf(c.psnr));
  EXPECT_EQ(c.failing, 0);
  EXPECT_EQ(c.warning, 0);
  EXPECT_EQ(c.pixels, kW * kH);
  EXPECT_FALSE(r.fail);
  EXPECT_NE(r.report.find("compare-images: PASS: 0 failed, 0 warned, 1 passed"), std::string::npos)
      << r.report;
}

TEST(CompareImages, KnownPerturbationGivesExpectedErrorAndDecisions) {
  const std::string d = test::FreshTmpDir("cmp_perturb");
  const std::vector<uint8_t> ref = Pattern();
  std::vector<uint8_t> big = ref, small = ref;
  big[At(5, 3, 1)] += 10;   // 10/255 = 0.0392 > --fail 0.02
  small[At(9, 6, 2)] += 3;  // 3/255 = 0.0118: > --warn 0.01, < --fail
  WriteU8(d + "/ref.png", ref);
  WriteU8(d + "/big.png", big);
  WriteU8(d + "/small.png", small);

  CompareImagesOptions o = Options(d + "/ref.png", d + "/big.png");
  CompareImagesResult r = RunCompareImages(o);
  ImageComparison c = r.images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kFail);
  EXPECT_NEAR(c.max_error, 10.0 / 255.0, 1e-6);
  EXPECT_EQ(c.max_x, 5);
  EXPECT_EQ(c.max_y, 3);
  EXPECT_EQ(c.max_channel, "G");
  EXPECT_NEAR(c.mean_error, 10.0 / 255.0 / (kW * kH * 3), 1e-9);
  EXPECT_NEAR(c.rms_error, std::sqrt(std::pow(10.0 / 255.0, 2) / (kW * kH * 3)), 1e-9);
  EXPECT_NEAR(c.psnr, 20 * std::log10(1.0 / c.rms_error), 1e-6);
  EXPECT_EQ(c.failing, 1);
  EXPECT_EQ(c.warning, 1);
  EXPECT_TRUE(r.fail);
  EXPECT_NE(c.reason.find("1 pixels"), std::string::npos) << c.reason;
  EXPECT_NE(r.report.find("max 0.0392157 at (5, 3) G"), std::string::npos) << r.report;

  o.fail_percent = 1.0;  // 1% of 128 pixels: one failing pixel is allowed ...
  c = RunCompareImages(o).images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kWarn);  // ... but it still warns
  o.warn_percent = 1.0;
  EXPECT_EQ(RunCompareImages(o).images[0].verdict, ImageVerdict::kPass);
  o.hard_fail = 0.03;  // 0.0392 > 0.03
  c = RunCompareImages(o).images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kFail);
  EXPECT_NE(c.reason.find("--hardfail 0.03"), std::string::npos) << c.reason;

  r = RunCompareImages(Options(d + "/ref.png", d + "/small.png"));
  c = r.images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kWarn);
  EXPECT_NEAR(c.max_error, 3.0 / 255.0, 1e-6);
  EXPECT_EQ(c.failing, 0);
  EXPECT_EQ(c.warning, 1);
  EXPECT_FALSE(r.fail);
  EXPECT_NE(r.report.find("PASS with warnings"), std::string::npos) << r.report;
}

TEST(CompareImages, FloatImagesAndNonFiniteValues) {
  const std::string d = test::FreshTmpDir("cmp_float");
  std::vector<float> ref(kW * kH * 3, 0.5f);
  ref[At(0, 0, 0)] = std::numeric_limits<float>::infinity();  // e.g. background depth
  std::vector<float> test = ref;
  test[At(2, 1, 2)] = 0.75f;
  WriteF32(d + "/ref.exr", ref);
  WriteF32(d + "/test.exr", test);
  ImageComparison c = RunCompareImages(Options(d + "/ref.exr", d + "/test.exr")).images[0];
  EXPECT_EQ(c.max_error, 0.25);  // exact in float; the matching Infs are ignored
  EXPECT_EQ(c.max_x, 2);
  EXPECT_EQ(c.max_y, 1);
  EXPECT_EQ(c.max_channel, "B");
  EXPECT_EQ(c.verdict, ImageVerdict::kFail);

  test = ref;
  test[At(0, 0, 0)] = 1.0f;  // Inf against a number
  WriteF32(d + "/inf.exr", test);
  c = RunCompareImages(Options(d + "/ref.exr", d + "/inf.exr")).images[0];
  EXPECT_EQ(c.verdict, ImageVerdict::kFail);
  EXPECT_NE(c.reason.find("non-finite mismatch at (0, 0)"), std::string::npos) << c.reason;
}

TEST(CompareImages, SizeAndChannelMismatchFail) {
  const std::string d = test::FreshTmpDir("cmp_mismatch");
  WriteU8(d + "/ref.png", Pattern());
  WriteU8(d + "/narrow.png", Pattern(3, 8, kH), 3, 8, kH);
  WriteU8(d + "/rgba.png", Pattern(4), 4);
  CompareImagesResult r = RunCompareImages(Options(d + "/ref.png", d + "/narrow.png"));
  EXPECT_TRUE(r.fail);
  EXPECT_FALSE(r.images[0].compared);
  EXPECT_EQ(r.images[0].reason, "size mismatch: reference 16x8, test 8x8");
  EXPECT_NE(r.report.find("FAIL  " + d + "/narrow.png: size mismatch"), std::string::npos)
      << r.report;
  r = RunCompareImages(Options(d + "/ref.png", d + "/rgba.png"));
  EXPECT_TRUE(r.fail);
  EXPECT_EQ(r.images[0].reason, "channel mismatch: reference 3 (R,G,B), test 4 (R,G,B,A)");
}

TEST(CompareImages, FolderModeFailsOnAFileMissingOnEitherSide) {
  const std::string d = test::FreshTmpDir("cmp_folders");
  fs::create_directories(d + "/ref");
  fs::create_directories(d + "/test");
  WriteU8(d + "/ref/a.png", Pattern());
  WriteU8(d + "/test/a.png", Pattern());
  WriteU8(d + "/ref/b.png", Pattern());
  WriteU8(d + "/test/c.png", Pattern());
  std::ofstream(d + "/ref/notes.txt") << "not an image";
  const CompareImagesResult r = RunCompareImages(Options(d + "/ref", d + "/test"));
  EXPECT_TRUE(r.folders);
  ASSERT_EQ(r.images.size(), 3u);  // notes.txt is not an image
  EXPECT_EQ(r.images[0].name, "a.png");
  EXPECT_EQ(r.images[0].verdict, ImageVerdict::kPass);
  EXPECT_EQ(r.images[1].name, "b.png");
  EXPECT_EQ(r.images[1].verdict, ImageVerdict::kFail);
  EXPECT_EQ(r.images[1].reason, "missing in the test folder " + d + "/test");
  EXPECT_EQ(r.images[2].reason, "missing in the reference folder " + d + "/ref");
  EXPECT_EQ(r.failed, 2);
  EXPECT_EQ(r.passed, 1);
  EXPECT_TRUE(r.fail);
}

TEST(CompareImages, WritesTheDifferenceImageScaledToItsMax) {
  const std::string d = test::FreshTmpDir("cmp_diff");
  std::vector<uint8_t> ref = Pattern(), test = ref;
  test[At(5, 3, 1)] += 10;
  test[At(1, 1, 0)] += 5;
  WriteU8(d + "/ref.png", ref);
  WriteU8(d + "/test.png", test);
  CompareImagesOptions o = Options(d + "/ref.png", d + "/test.png");
  o.diff = d + "/out/diff.png";
  const CompareImagesResult r = RunCompareImages(o);
  EXPECT_TRUE(r.fail);  // written on failure too
  EXPECT_EQ(r.images[0].diff_path, o.diff);
  int channels = 0;
  const std::vector<float> px = ReadFloat(o.diff, &channels);
  ASSERT_EQ(channels, 3);
  ASSERT_EQ(px.size(), ref.size());
  for (size_t i = 0; i < px.size(); ++i) {
    const float expected = i == At(5, 3, 1) ? 1.0f : i == At(1, 1, 0) ? 128 / 255.0f : 0.0f;
    EXPECT_NEAR(px[i], expected, 0.5 / 255) << i;  // 5/10 of the max, 8-bit rounded
  }
  EXPECT_EQ(Entries(d + "/out"), 1u);  // no staging folder left behind

  // Folder mode: one difference image per compared pair, named like the inputs.
  fs::create_directories(d + "/r");
  fs::create_directories(d + "/t");
  WriteU8(d + "/r/f1.png", ref);
  WriteU8(d + "/t/f1.png", ref);
  WriteU8(d + "/r/f2.png", ref);
  WriteU8(d + "/t/f2.png", test);
  WriteU8(d + "/r/only.png", ref);
  o = Options(d + "/r", d + "/t");
  o.diff = d + "/diffs";
  RunCompareImages(o);
  EXPECT_TRUE(fs::exists(d + "/diffs/f1.png"));
  EXPECT_TRUE(fs::exists(d + "/diffs/f2.png"));
  EXPECT_EQ(Entries(d + "/diffs"), 2u);
  const std::vector<float> zero = ReadFloat(d + "/diffs/f1.png", &channels);
  for (float v : zero) ASSERT_EQ(v, 0.0f);
}

TEST(CompareImages, BadInputIsAnError) {
  const std::string d = test::FreshTmpDir("cmp_errors");
  WriteU8(d + "/ok.png", Pattern());
  std::ofstream(d + "/broken.png") << "this is not a PNG";
  fs::create_directories(d + "/empty1");
  fs::create_directories(d + "/empty2");
  Error::Kind kind;
  std::string e = ErrorOf(Options(d + "/ok.png", d + "/missing.png"), &kind);
  EXPECT_EQ(kind, Error::Kind::kIo);
  EXPECT_NE(e.find(d + "/missing.png"), std::string::npos) << e;
  e = ErrorOf(Options(d + "/ok.png", d + "/broken.png"));
  EXPECT_NE(e.find(d + "/broken.png: cannot read image"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(Options(d + "/ok.png", d + "/empty1")).find("both be files or both be folders"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Options(d + "/empty1", d + "/empty2")).find("no image files"),
            std::string::npos);
  CompareImagesOptions o = Options(d + "/ok.png", d + "/ok.png");
  o.diff = d + "/diff.unknownext";
  EXPECT_NE(ErrorOf(o).find("--diff = " + o.diff), std::string::npos);
  EXPECT_FALSE(fs::exists(o.diff));
}

TEST(CompareImages, ValidateNamesTheFlag) {
  CompareImagesOptions o = Options("a.png", "b.png");
  EXPECT_EQ(o.Validate(), "");
  o.fail = -1;
  EXPECT_EQ(o.Validate(), "--fail = -1: must be >= 0");
  o.fail = 0.02;
  o.warn_percent = 150;
  EXPECT_EQ(o.Validate(), "--warnpercent = 150: must be in [0, 100]");
  o.warn_percent = 0;
  o.hard_fail = std::nan("");
  EXPECT_EQ(o.Validate(), "--hardfail = nan: must be >= 0");
  o.hard_fail = std::numeric_limits<double>::infinity();
  o.diff = "b.png";
  EXPECT_NE(o.Validate().find("--diff = b.png"), std::string::npos);
  EXPECT_EQ(Options("", "b.png").Validate(), "--reference: required");
}

TEST(CompareImagesCli, ExitCodes) {
  const std::string d = test::FreshTmpDir("cmp_cli");
  std::vector<uint8_t> ref = Pattern(), test = ref, warn = ref;
  test[At(5, 3, 1)] += 10;
  warn[At(5, 3, 1)] += 3;
  WriteU8(d + "/ref.png", ref);
  WriteU8(d + "/same.png", ref);
  WriteU8(d + "/test.png", test);
  WriteU8(d + "/warn.png", warn);
  WriteU8(d + "/narrow.png", Pattern(3, 8, kH), 3, 8, kH);
  std::ofstream(d + "/broken.png") << "garbage";
  const std::string ref_arg = "compare-images --reference " + d + "/ref.png --test ";

  test::CliRun r = test::RunCli(ref_arg + d + "/same.png --hardfail inf");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("PASS"), std::string::npos);
  r = test::RunCli(ref_arg + d + "/warn.png");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("PASS with warnings"), std::string::npos) << r.out;
  r = test::RunCli(ref_arg + d + "/test.png --diff " + d + "/diff.png");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(fs::exists(d + "/diff.png"));
  EXPECT_EQ(test::RunCli(ref_arg + d + "/test.png --failpercent 1 --warnpercent 1").code, 0);
  r = test::RunCli(ref_arg + d + "/narrow.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("size mismatch"), std::string::npos) << r.out;
  r = test::RunCli(ref_arg + d + "/broken.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(d + "/broken.png"), std::string::npos) << r.err;
  EXPECT_EQ(test::RunCli(ref_arg + d + "/nonexistent.png").code, 2);
  r = test::RunCli(ref_arg + d + "/same.png --fail -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--fail = -1"), std::string::npos) << r.err;
  EXPECT_EQ(test::RunCli(ref_arg + d + "/same.png --frobnicate").code, 2);
  EXPECT_EQ(test::RunCli("compare-images --help").code, 0);
}

}  // namespace
}  // namespace ae
