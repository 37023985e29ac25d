#include "decoder/npy.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <dirent.h>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

std::string TmpDir() {
  const std::string dir = ae::test::TmpRoot() + "/npy";
  std::filesystem::create_directories(ae::test::TmpRoot());
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

// Writes an .npy file byte by byte, the way np.save lays it out.
std::string WriteRaw(const std::string& name, const std::string& dict,
                     const std::vector<unsigned char>& payload, int major = 1) {
  std::string header = dict;
  const size_t prefix = major == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64) header += ' ';
  header += '\n';
  std::string bytes("\x93NUMPY", 6);
  bytes += static_cast<char>(major);
  bytes += '\0';
  const uint32_t len = static_cast<uint32_t>(header.size());
  for (size_t b = 0; b < (major == 1 ? 2u : 4u); ++b)
    bytes += static_cast<char>((len >> (8 * b)) & 0xff);
  bytes += header;
  bytes.append(payload.begin(), payload.end());
  const std::string path = TmpDir() + "/" + name;
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

template <typename T>
std::vector<unsigned char> Bytes(const std::vector<T>& v, bool big_endian = false) {
  std::vector<unsigned char> out(v.size() * sizeof(T));
  std::memcpy(out.data(), v.data(), out.size());
  if (big_endian) {
    for (size_t i = 0; i < v.size(); ++i)
      std::reverse(out.begin() + i * sizeof(T), out.begin() + (i + 1) * sizeof(T));
  }
  return out;
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadCoefficientSequence(path);
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

TEST(Npy, ReadsLittleEndianFloat32COrder) {
  const std::string path =
      WriteRaw("c_f4.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
               Bytes(std::vector<float>{1, 2, 3, 4, 5, 6.5f}));
  const NpyArray a = ReadCoefficientSequence(path);
  ASSERT_EQ(a.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(a.rows(), 2u);
  EXPECT_EQ(a.cols(), 3u);
  EXPECT_EQ(a.data, (std::vector<float>{1, 2, 3, 4, 5, 6.5f}));
}

TEST(Npy, ReadsFloat64FortranOrderAsCOrder) {
  // The (2, 3) matrix [[1, 2, 3], [4, 5, 6]] stored column by column.
  const std::string path =
      WriteRaw("f_f8.npy", "{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }",
               Bytes(std::vector<double>{1, 4, 2, 5, 3, 6}));
  const NpyArray a = ReadNpy(path);
  EXPECT_EQ(a.data, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, ReadsFortranOrderRank3) {
  // shape (2, 2, 2), element [i][j][k] = 100i + 10j + k, first index fastest.
  std::vector<float> f;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) f.push_back(100.0f * i + 10.0f * j + k);
  const NpyArray a = ReadNpy(WriteRaw(
      "f3.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2, 2), }", Bytes(f)));
  EXPECT_EQ(a.data, (std::vector<float>{0, 1, 10, 11, 100, 101, 110, 111}));
}

TEST(Npy, ReadsBigEndianFloat32AndFloat64) {
  const NpyArray a =
      ReadNpy(WriteRaw("be4.npy", "{'descr': '>f4', 'fortran_order': False, 'shape': (1, 3), }",
                       Bytes(std::vector<float>{0.25f, -2, 1e10f}, true)));
  EXPECT_EQ(a.data, (std::vector<float>{0.25f, -2, 1e10f}));
  const NpyArray b =
      ReadNpy(WriteRaw("be8.npy", "{'descr': '>f8', 'fortran_order': False, 'shape': (3, 1), }",
                       Bytes(std::vector<double>{0.5, 3, -7}, true)));
  EXPECT_EQ(b.data, (std::vector<float>{0.5f, 3, -7}));
}

TEST(Npy, ReadsVersion2And3Headers) {
  const auto payload = Bytes(std::vector<float>{7, 8});
  for (int major : {2, 3}) {
    const NpyArray a = ReadNpy(
        WriteRaw("v" + std::to_string(major) + ".npy",
                 "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2), }", payload, major));
    EXPECT_EQ(a.data, (std::vector<float>{7, 8})) << major;
  }
}

TEST(Npy, ReadsAnyRank) {
  const NpyArray a =
      ReadNpy(WriteRaw("r1.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }",
                       Bytes(std::vector<float>{1, 2, 3})));
  EXPECT_EQ(a.shape, (std::vector<size_t>{3}));
  const NpyArray s =
      ReadNpy(WriteRaw("r0.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (), }",
                       Bytes(std::vector<float>{9})));
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.data, (std::vector<float>{9}));
}

TEST(Npy, TruncatedDataNamesFileAndSizes) {
  const std::string path =
      WriteRaw("trunc.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
               Bytes(std::vector<float>{1, 2, 3, 4, 5}));
  const std::string msg = ErrorOf(path);
  EXPECT_NE(msg.find("trunc.npy"), std::string::npos) << msg;
  EXPECT_NE(msg.find("20 bytes, expected 24"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(Npy, TruncatedHeaderIsAnError) {
  const std::string path = TmpDir() + "/trunc_header.npy";
  std::ofstream(path, std::ios::binary) << std::string("\x93NUMPY\x01\x00\x76\x00{'descr'", 19);
  const std::string msg = ErrorOf(path);
  EXPECT_NE(msg.find("trunc_header.npy: header"), std::string::npos) << msg;
}

TEST(Npy, OtherDtypesAreErrorsNamingDescr) {
  for (const std::string d : {"<i4", "|b1", "|O", "<f2"}) {
    const std::string path =
        WriteRaw("dtype.npy", "{'descr': '" + d + "', 'fortran_order': False, 'shape': (1, 1), }",
                 std::vector<unsigned char>(8, 0));
    const std::string msg = ErrorOf(path);
    EXPECT_NE(msg.find("dtype.npy: header field 'descr' = '" + d + "'"), std::string::npos) << msg;
  }
  // A structured dtype is a list, not a string.
  const std::string msg = ErrorOf(
      WriteRaw("struct.npy", "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (1,), }",
               std::vector<unsigned char>(4, 0)));
  EXPECT_NE(msg.find("'descr'"), std::string::npos) << msg;
}

TEST(Npy, BadMagicIsAnError) {
  const std::string path = TmpDir() + "/magic.npy";
  std::ofstream(path, std::ios::binary) << "PK\x03\x04 this is a zip, not an npy";
  const std::string msg = ErrorOf(path);
  EXPECT_NE(msg.find("magic.npy: magic"), std::string::npos) << msg;
}

TEST(Npy, MissingFileIsIoError) {
  try {
    ReadNpy(TmpDir() + "/does_not_exist.npy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find("does_not_exist.npy"), std::string::npos);
  }
}

TEST(Npy, CoefficientSequenceRejectsRank1WithReshapeHint) {
  const std::string path =
      WriteRaw("rank1.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (52,), }",
               std::vector<unsigned char>(52 * 4, 0));
  const std::string msg = ErrorOf(path);
  EXPECT_NE(msg.find("rank1.npy: shape (52,)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(1, 52)"), std::string::npos) << msg;
}

TEST(Npy, Float64OutsideFloat32RangeIsAnError) {
  const std::string msg =
      ErrorOf(WriteRaw("big.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }",
                       Bytes(std::vector<double>{1.0, 1e300})));
  EXPECT_NE(msg.find("big.npy: data[1]"), std::string::npos) << msg;
}

TEST(Npy, WriteThenReadRoundTripsAndLeavesNoTemporary) {
  const std::string dir = TmpDir() + "/write";
  ::mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/out.npy";
  const std::vector<float> v = {1.5f, -2, 3.25f, 0, 1e-8f, 7};
  WriteNpy(path, {3, 2}, v.data());
  const NpyArray a = ReadCoefficientSequence(path);
  EXPECT_EQ(a.shape, (std::vector<size_t>{3, 2}));
  EXPECT_EQ(a.data, v);
  // The header is 64-byte aligned, like np.save's.
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ((bytes.size() - v.size() * 4) % 64, 0u);
  const std::vector<unsigned char> mask = {1, 0, 1};
  WriteNpyU8(dir + "/mask.npy", {3}, mask.data());
  std::ifstream m(dir + "/mask.npy", std::ios::binary);
  std::string mb((std::istreambuf_iterator<char>(m)), std::istreambuf_iterator<char>());
  EXPECT_NE(mb.find("'descr': '|u1'"), std::string::npos);
  EXPECT_EQ(mb.substr(mb.size() - 3), std::string("\x01\x00\x01", 3));
  int entries = 0;
  DIR* d = ::opendir(dir.c_str());
  while (dirent* e = ::readdir(d)) entries += e->d_name[0] != '.';
  ::closedir(d);
  EXPECT_EQ(entries, 2);  // out.npy and mask.npy, no temporaries
}

TEST(Npy, TypedArraysRoundTripExactly) {
  const std::string dir = TmpDir();
  const std::vector<double> d = {0.1, -1e300, 5e-324, 3.0, 1.0 / 3.0, -0.0};
  const std::vector<int64_t> i = {0, -1, INT64_MAX, INT64_MIN, 42, 7};
  const std::vector<unsigned char> u = {0, 1, 255, 7, 8, 9};
  WriteNpyF64(dir + "/d.npy", {2, 3}, d.data());
  WriteNpyI64(dir + "/i.npy", {3, 2}, i.data());
  WriteNpyU8(dir + "/u.npy", {6}, u.data());
  std::vector<size_t> shape;
  const std::vector<double> d2 = ReadNpyF64(dir + "/d.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{2, 3}));
  ASSERT_EQ(d2.size(), d.size());
  EXPECT_EQ(std::memcmp(d2.data(), d.data(), d.size() * sizeof(double)), 0);
  EXPECT_EQ(ReadNpyI64(dir + "/i.npy", &shape), i);
  EXPECT_EQ(shape, (std::vector<size_t>{3, 2}));
  EXPECT_EQ(ReadNpyU8(dir + "/u.npy", &shape), u);
  // Big-endian int64 as NumPy writes '>i8'.
  const std::string be =
      WriteRaw("be_i8.npy", "{'descr': '>i8', 'fortran_order': False, 'shape': (2,), }",
               Bytes(std::vector<int64_t>{1, -2}, true));
  EXPECT_EQ(ReadNpyI64(be, &shape), (std::vector<int64_t>{1, -2}));
}

TEST(Npy, TypedReaderRejectsOtherDtypeAndTruncation) {
  const std::string dir = TmpDir();
  const std::vector<double> d = {1, 2, 3};
  WriteNpyF64(dir + "/f8.npy", {3}, d.data());
  std::vector<size_t> shape;
  try {
    ReadNpyI64(dir + "/f8.npy", &shape);
    FAIL() << "read f8 as i8";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'descr' = '<f8'"), std::string::npos) << e.what();
  }
  const std::string cut =
      WriteRaw("cut_f8.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }",
               Bytes(std::vector<double>{1, 2, 3}));
  try {
    ReadNpyF64(cut, &shape);
    FAIL() << "read a truncated file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ae
