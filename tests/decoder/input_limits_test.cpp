// decoder/input_limits.h: the limits, their environment overrides, and each
// reader refusing a file that claims more than them before allocating it.
#include "decoder/input_limits.h"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/avatar.h"
#include "decoder/coefficient_file.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "decoder/texture_basis.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

// Sets (or, with nullptr, unsets) an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

std::string Write(const std::string& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// An .npy of the given header dict and no data.
std::string NpyHeaderOnly(const std::string& dict) {
  std::string d = dict;
  while ((10 + d.size() + 1) % 64) d += ' ';
  d += '\n';
  std::string h("\x93NUMPY\x01\x00", 8);
  h += static_cast<char>(d.size() & 0xff);
  h += static_cast<char>(d.size() >> 8);
  return h + d;
}

TEST(InputLimits, DefaultsAndEnvironmentOverrides) {
  ScopedEnv b("AE_MAX_INPUT_BYTES", nullptr), p("AE_MAX_IMAGE_PIXELS", nullptr);
  EXPECT_EQ(CurrentInputLimits().max_bytes, uint64_t{4} << 30);
  EXPECT_EQ(CurrentInputLimits().max_pixels, uint64_t{16384} * 16384);
  {
    ScopedEnv b2("AE_MAX_INPUT_BYTES", "1000"), p2("AE_MAX_IMAGE_PIXELS", "64");
    EXPECT_EQ(CurrentInputLimits().max_bytes, 1000u);
    EXPECT_EQ(CurrentInputLimits().max_pixels, 64u);
    EXPECT_NO_THROW(CheckInputBytes("f", "size", 1000));
    EXPECT_EQ(ErrorOf([] { CheckInputBytes("f.bin", "size", 1001); }),
              "f.bin: size = 1001 bytes: over the input limit of 1000 bytes (raise "
              "AE_MAX_INPUT_BYTES)");
    EXPECT_NE(ErrorOf([] { CheckImageSize("t.exr", "dataWindow", 9, 8, 1); })
                  .find("t.exr: dataWindow 9 x 8: over the input limit of 64 pixels (raise "
                        "AE_MAX_IMAGE_PIXELS)"),
              std::string::npos);
  }
  for (const char* bad : {"-5", "0", "12k", "99999999999999999999999"}) {
    ScopedEnv b3("AE_MAX_INPUT_BYTES", bad);
    try {
      CurrentInputLimits();
      ADD_FAILURE() << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kUsage);
      EXPECT_NE(std::string(e.what()).find("AE_MAX_INPUT_BYTES = '" + std::string(bad) + "'"),
                std::string::npos);
    }
  }
}

TEST(InputLimits, ElementCountsThatOverflowAreOverTheLimit) {
  EXPECT_NE(ErrorOf([] { CheckInputElements("a.npy", "shape", UINT64_MAX / 2, 8); }), "");
  EXPECT_NE(ErrorOf([] { CheckImageSize("a.exr", "w", INT64_MAX, INT64_MAX, 12); }), "");
  EXPECT_NE(ErrorOf([] { CheckImageSize("a.exr", "w", 0, 5, 12); }).find("not a positive size"),
            std::string::npos);
}

TEST(InputLimits, NpyShapeClaimingTerabytesIsRefusedNamingTheShapeAndLimit) {
  const std::string dir = test::FreshTmpDir("input_limits_npy");
  const std::string path = Write(
      dir, "huge.npy",
      NpyHeaderOnly("{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000000, 52), }"));
  const std::string e = ErrorOf([&] { ReadNpy(path); });
  EXPECT_NE(e.find(path + ": shape (1000000000000, 52) '<f4' = 52000000000000 elements of 4 "
                          "bytes: over the input limit of 4294967296 bytes"),
            std::string::npos)
      << e;
  std::vector<size_t> shape;
  EXPECT_NE(ErrorOf([&] { ReadNpyF64(path, &shape); }), "");
  // Within the limit, the same claim is refused as truncated data.
  ScopedEnv b("AE_MAX_INPUT_BYTES", "300000000000000");
  EXPECT_NE(ErrorOf([&] { ReadNpy(path); }).find("(truncated)"), std::string::npos);
}

TEST(InputLimits, NpzMemberClaimingMoreThanTheLimitIsRefused) {
  // A stored zip whose central directory claims a 4 160 749 433-byte
  // member (kept from the fuzzer: it made the reader allocate all of it).
  const std::string path = std::string(AE_TEST_DATA_DIR) + "/fuzz/npz/member_claims_4gb.npz";
  {
    ScopedEnv b("AE_MAX_INPUT_BYTES", "1000000");
    const std::string e = ErrorOf([&] { ReadCoefficientFile(path, {}); });
    EXPECT_NE(e.find(path + ":fps.npy: uncompressed size = 4160749432 bytes: over the input "
                            "limit of 1000000 bytes (raise AE_MAX_INPUT_BYTES)"),
              std::string::npos)
        << e;
  }
  // Under the default limit it is read in chunks and found short.
  EXPECT_NE(ErrorOf([&] { ReadCoefficientFile(path, {}); }), "");
}

TEST(InputLimits, GltfBufferByteLengthOverTheLimitIsRefused) {
  const std::string dir = test::FreshTmpDir("input_limits_gltf");
  nlohmann::json doc = nlohmann::json::parse(test::ReadWholeFile(
      std::string(AE_SOURCE_DIR) + "/tests/fuzz/corpus/gltf/quad_data_uris.gltf"));
  doc["buffers"][0]["byteLength"] = 1000000000000000ull;
  const std::string path = Write(dir, "huge.gltf", doc.dump());
  const std::string e = ErrorOf([&] { LoadAvatar(path); });
  EXPECT_NE(e.find(path + ": buffers[0].byteLength = 1000000000000000 bytes: over the input "
                          "limit of 4294967296 bytes (raise AE_MAX_INPUT_BYTES)"),
            std::string::npos)
      << e;
}

// The seed basis EXR (4 x 4, parts jawOpen and mouthClose) with every
// box2i attribute (data and display windows) set to (0, 0)..(max, max).
std::string ExrWithWindow(int max) {
  std::string b = test::ReadWholeFile(std::string(AE_SOURCE_DIR) +
                                      "/tests/fuzz/corpus/texture_basis/basis_4x4.exr");
  const std::string type("box2i\0", 6);
  for (size_t at = b.find(type); at != std::string::npos; at = b.find(type, at + 1)) {
    const int32_t box[4] = {0, 0, max, max};
    std::memcpy(&b[at + type.size() + 4], box, sizeof(box));  // after the 4-byte size
  }
  return b;
}

TEST(InputLimits, TextureBasisWindowOverTheLimitIsRefused) {
  const std::string dir = test::FreshTmpDir("input_limits_exr");
  Avatar a;
  a.coefficient_names = {"jawOpen", "mouthClose"};
  a.textures.resize(1);
  a.textures[0].name = "skin";
  const std::string ok = Write(dir, "ok.exr", ExrWithWindow(3));
  EXPECT_EQ(ReadTextureBasis(ok, a, 0).size(), 2u);
  const std::string path = Write(dir, "huge.exr", ExrWithWindow(999999));
  const std::string e = ErrorOf([&] { ReadTextureBasis(path, a, 0); });
  // Refused from the header, before OpenEXR sizes its offset table by it.
  EXPECT_NE(e.find(path + ": EXR header 0: dataWindow (0, 0)..(999999, 999999) 1000000 x "
                          "1000000: over the input limit of 268435456 pixels (raise "
                          "AE_MAX_IMAGE_PIXELS)"),
            std::string::npos)
      << e;
}

TEST(InputLimits, DevicesAndFoldersAreRefusedBeforeTheyAreRead) {
  // /dev/zero never ends: read to its end it would fill memory.
  EXPECT_EQ(ErrorOf([] { CheckInputFile("/dev/zero"); }),
            "/dev/zero: a character device, not a file");
  CoefficientFileOptions o;
  o.format = "npy";
  EXPECT_EQ(ErrorOf([&] { ReadCoefficientFile("/dev/zero", o); }),
            "/dev/zero: a character device, not a file");
  const std::string dir = test::FreshTmpDir("input_limits_kinds");
  const std::string link = dir + "/zero.gltf";  // followed to the device
  ASSERT_EQ(::symlink("/dev/zero", link.c_str()), 0) << std::strerror(errno);
  EXPECT_EQ(ErrorOf([&] { LoadAvatar(link); }), link + ": a character device, not a file");
  EXPECT_EQ(ErrorOf([&] { ReadNpy(dir); }), dir + ": a folder, not a file");
  // A missing path is left to the reader's own open, which names it.
  EXPECT_EQ(ErrorOf([&] { CheckInputFile(dir + "/missing.npy"); }), "");
}

TEST(InputLimits, AFileOverTheByteLimitIsRefusedByItsSize) {
  const std::string dir = test::FreshTmpDir("input_limits_file_size");
  const std::string path = Write(dir, "a.csv", std::string(2000, 'x'));
  ScopedEnv limit("AE_MAX_INPUT_BYTES", "1000");
  EXPECT_EQ(ErrorOf([&] { CheckInputFile(path); }),
            path +
                ": file size = 2000 bytes: over the input limit of 1000 bytes (raise "
                "AE_MAX_INPUT_BYTES)");
}

TEST(InputLimits, APipeIsReadLikeAFile) {
  // `--gt <(python make_gt.py)` hands the reader a pipe.
  const std::string dir = test::FreshTmpDir("input_limits_pipe");
  const std::string fifo = dir + "/gt.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  std::thread writer([&] { std::ofstream(fifo) << "jawOpen,mouthClose\n0.5,0.25\n0.75,0\n"; });
  CoefficientFileOptions o;
  o.format = "csv";
  std::string e;
  NamedSequence f;
  try {
    f = ReadCoefficientFile(fifo, o);
  } catch (const Error& x) {
    e = x.what();
  }
  writer.join();
  EXPECT_EQ(e, "");
  EXPECT_EQ(f.frames, 2u);
}

}  // namespace
}  // namespace ae
