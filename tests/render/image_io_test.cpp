// PNG/EXR writing and reading: exact sRGB encoding, round trips, EXR channel
// layout, and atomic writes (no file left behind on failure).
#include "render/image_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <gtest/gtest.h>

#include <Imath/half.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string TmpDir(const std::string& name) {
  const fs::path dir = fs::path(ae::test::TmpRoot()) / ("image_io_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::vector<std::string> Listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

Image Gradient(int w, int h) {
  Image image;
  image.width = w;
  image.height = h;
  image.rgb.resize(3 * image.pixel_count());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* c = &image.rgb[3 * (static_cast<size_t>(y) * w + x)];
      c[0] = Srgb8ToLinear(static_cast<unsigned char>((x * 7 + y) % 256));
      c[1] = Srgb8ToLinear(static_cast<unsigned char>((y * 13) % 256));
      c[2] = Srgb8ToLinear(static_cast<unsigned char>((x * y) % 256));
    }
  return image;
}

TEST(SrgbTest, KnownValues) {
  EXPECT_EQ(LinearToSrgb8(0.0f), 0);
  EXPECT_EQ(LinearToSrgb8(1.0f), 255);
  EXPECT_EQ(LinearToSrgb8(-0.5f), 0);
  EXPECT_EQ(LinearToSrgb8(7.0f), 255);
  EXPECT_EQ(LinearToSrgb8(std::nanf("")), 0);
  EXPECT_EQ(LinearToSrgb8(0.5f), 188);   // 1.055 * 0.5^(1/2.4) - 0.055 = 0.73536 -> 187.52
  EXPECT_EQ(LinearToSrgb8(0.18f), 118);  // 0.46135 -> 117.64
  EXPECT_EQ(LinearToSrgb8(0.002f), 7);   // linear segment: 12.92 * 0.002 * 255 = 6.59
  EXPECT_FLOAT_EQ(Srgb8ToLinear(0), 0.0f);
  EXPECT_FLOAT_EQ(Srgb8ToLinear(255), 1.0f);
  EXPECT_NEAR(Srgb8ToLinear(10), 10.0 / 255.0 / 12.92, 1e-9);
  EXPECT_NEAR(Srgb8ToLinear(188), std::pow((188 / 255.0 + 0.055) / 1.055, 2.4), 1e-7);
}

TEST(SrgbTest, RoundHalfUpAtTheExactMidpoint) {
  // In the linear segment, 12.92 * l * 255 = k + 0.5 exactly rounds up to k + 1.
  const double l = 2.5 / (12.92 * 255.0);  // encodes to 2.5 (code value)
  EXPECT_EQ(LinearToSrgb8(static_cast<float>(l) * (1.0f + 1e-6f)), 3);
  EXPECT_EQ(LinearToSrgb8(static_cast<float>(l) * (1.0f - 1e-6f)), 2);
}

TEST(SrgbTest, DecodeThenEncodeIsIdentityAndMonotonic) {
  for (int v = 0; v < 256; ++v) {
    EXPECT_EQ(LinearToSrgb8(Srgb8ToLinear(static_cast<unsigned char>(v))), v);
    if (v > 0) {
      EXPECT_LT(Srgb8ToLinear(v - 1), Srgb8ToLinear(v));
    }
  }
}

TEST(PngTest, WriteReadRoundTripIsExact) {
  const std::string dir = TmpDir("png");
  const std::string path = dir + "/gradient.png";
  const Image image = Gradient(37, 21);
  WritePng(path, image);
  EXPECT_EQ(Listing(dir), std::vector<std::string>{"gradient.png"});  // no temp file left
  const Image back = ReadImage(path);
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 21);
  ASSERT_EQ(back.rgb.size(), image.rgb.size());
  for (size_t k = 0; k < image.rgb.size(); ++k) ASSERT_EQ(back.rgb[k], image.rgb[k]) << k;
  EXPECT_TRUE(back.depth.empty());
  // Overwriting an existing file works and replaces it.
  Image black = image;
  std::fill(black.rgb.begin(), black.rgb.end(), 0.0f);
  WritePng(path, black);
  EXPECT_EQ(ReadImage(path).rgb[5], 0.0f);
}

Image WithAovs() {
  Image image = Gradient(9, 5);
  const size_t n = image.pixel_count();
  image.depth.resize(n);
  image.normal.resize(3 * n);
  image.object_id.resize(n);
  image.prim_id.resize(n);
  image.barycentric.resize(2 * n);
  for (size_t p = 0; p < n; ++p) {
    image.depth[p] = p % 4 == 0 ? std::numeric_limits<float>::infinity() : 0.5f + 0.123456f * p;
    image.normal[3 * p] = 0.6f;
    image.normal[3 * p + 1] = -0.8f;
    image.normal[3 * p + 2] = 0.0f;
    image.object_id[p] = p % 4 == 0 ? kNoHit : static_cast<uint32_t>(p % 3);
    image.prim_id[p] = p % 4 == 0 ? kNoHit : static_cast<uint32_t>(100000 + 7 * p);
    image.barycentric[2 * p] = 0.1f + 0.001f * p;
    image.barycentric[2 * p + 1] = 0.3333333f;
  }
  return image;
}

TEST(ExrTest, ChannelsTypesAndValues) {
  const std::string dir = TmpDir("exr");
  const std::string path = dir + "/aovs.exr";
  const Image image = WithAovs();
  WriteExr(path, image);
  EXPECT_EQ(Listing(dir), std::vector<std::string>{"aovs.exr"});

  Imf::InputFile file(path.c_str());
  const Imf::ChannelList& channels = file.header().channels();
  const std::pair<const char*, Imf::PixelType> expected[] = {
      {"R", Imf::HALF},      {"G", Imf::HALF},       {"B", Imf::HALF},      {"Z", Imf::FLOAT},
      {"N.X", Imf::HALF},    {"N.Y", Imf::HALF},     {"N.Z", Imf::HALF},    {"objectId", Imf::UINT},
      {"primId", Imf::UINT}, {"bary.u", Imf::FLOAT}, {"bary.v", Imf::FLOAT}};
  int count = 0;
  for (auto it = channels.begin(); it != channels.end(); ++it) ++count;
  EXPECT_EQ(count, 11);
  for (const auto& [name, type] : expected) {
    const Imf::Channel* c = channels.findChannel(name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_EQ(c->type, type) << name;
  }
  const int w = image.width, h = image.height;
  const size_t n = image.pixel_count();
  std::vector<Imath::half> r(n), nx(n);
  std::vector<float> z(n), bu(n);
  std::vector<uint32_t> prim(n), obj(n);
  Imf::FrameBuffer fb;
  fb.insert("R", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(r.data()), 2, 2 * w));
  fb.insert("N.X", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(nx.data()), 2, 2 * w));
  fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), 4, 4 * w));
  fb.insert("bary.u", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(bu.data()), 4, 4 * w));
  fb.insert("primId", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(prim.data()), 4, 4 * w));
  fb.insert("objectId", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(obj.data()), 4, 4 * w));
  file.setFrameBuffer(fb);
  file.readPixels(0, h - 1);
  for (size_t p = 0; p < n; ++p) {
    EXPECT_EQ(static_cast<float>(r[p]), static_cast<float>(Imath::half(image.rgb[3 * p])));
    EXPECT_EQ(static_cast<float>(nx[p]), static_cast<float>(Imath::half(0.6f)));
    EXPECT_EQ(z[p], image.depth[p]);  // float: exact, +inf kept
    EXPECT_EQ(bu[p], image.barycentric[2 * p]);
    EXPECT_EQ(prim[p], image.prim_id[p]);
    EXPECT_EQ(obj[p], image.object_id[p]);
  }

  // ReadImage returns the (half-rounded) linear RGB, no AOVs.
  const Image back = ReadImage(path);
  ASSERT_EQ(back.width, w);
  ASSERT_EQ(back.height, h);
  for (size_t k = 0; k < back.rgb.size(); ++k)
    ASSERT_EQ(back.rgb[k], static_cast<float>(Imath::half(image.rgb[k]))) << k;
  EXPECT_TRUE(back.prim_id.empty());
}

TEST(ExrTest, RgbOnlyImageHasThreeChannels) {
  const std::string dir = TmpDir("exr_rgb");
  const std::string path = dir + "/rgb.exr";
  WriteExr(path, Gradient(4, 3));
  Imf::InputFile file(path.c_str());
  int count = 0;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
    ++count;
  EXPECT_EQ(count, 3);
}

void ExpectIoErrorNamingPath(void (*write)(const std::string&, const Image&),
                             const std::string& path) {
  try {
    write(path, Gradient(4, 4));
    FAIL() << "expected an error for " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

TEST(AtomicWriteTest, MissingDirectoryThrowsAndLeavesNoFile) {
  const std::string dir = TmpDir("missing");
  const std::string missing = dir + "/no/such/dir";
  ExpectIoErrorNamingPath(WritePng, missing + "/a.png");
  ExpectIoErrorNamingPath(WriteExr, missing + "/a.exr");
  EXPECT_FALSE(fs::exists(dir + "/no"));
  EXPECT_TRUE(Listing(dir).empty());
}

TEST(AtomicWriteTest, InvalidImageWritesNothing) {
  const std::string dir = TmpDir("invalid");
  Image bad = Gradient(4, 4);
  bad.rgb.pop_back();
  EXPECT_THROW(WritePng(dir + "/bad.png", bad), Error);
  EXPECT_THROW(WriteExr(dir + "/bad.exr", bad), Error);
  Image aov = WithAovs();
  aov.prim_id.pop_back();
  try {
    WriteExr(dir + "/aov.exr", aov);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("prim_id.size() = 44"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Listing(dir).empty());
}

TEST(ReadImageTest, MissingFileNamesThePath) {
  const std::string path = ae::test::TmpRoot() + "/does_not_exist.png";
  try {
    ReadImage(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ae
