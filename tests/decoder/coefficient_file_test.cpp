// The coefficient file readers on files NumPy and Python wrote (.npy, .npz,
// Live Link Face CSV, audio-to-face JSON), and their one-line errors.
#include "decoder/coefficient_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "tests/decoder/python_files.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

const std::vector<std::string> kNames = {"jawOpen", "eyeBlink_L", "mouthSmile_R", "browInnerUp"};

NamedSequence Read(const std::string& path, double timecode_fps = 0) {
  CoefficientFileOptions o;
  o.timecode_fps = timecode_fps;
  return ReadCoefficientFile(path, o);
}

// The message of the kInput error reading `path` throws ("" when none).
std::string InputErrorOf(const std::string& path) {
  try {
    Read(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << ": no error";
  return "";
}

void ExpectOneLineWith(const std::string& m, const std::vector<std::string>& needles) {
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  for (const std::string& n : needles) EXPECT_NE(m.find(n), std::string::npos) << n << " in " << m;
}

TEST(CoefficientFile, FormatByExtensionOrOverride) {
  EXPECT_EQ(CoefficientFormatOf("a/b.NPZ", ""), "npz");
  EXPECT_EQ(CoefficientFormatOf("take.csv", ""), "csv");
  EXPECT_EQ(CoefficientFormatOf("x.txt", "json"), "json");
  EXPECT_THROW(CoefficientFormatOf("x.txt", ""), Error);
  EXPECT_THROW(CoefficientFormatOf("x.csv", "xml"), Error);
  EXPECT_THROW(CoefficientFormatOf("dir.v2/noext", ""), Error);
}

TEST(CoefficientFile, NpzFromSavezAndSavezCompressed) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  const NpyArray ref = ReadNpy(dir + "/ref.npy");
  for (const char* f : {"savez.npz", "compressed.npz", "fps.npz"}) {
    const NamedSequence s = Read(dir + "/" + f);
    EXPECT_EQ(s.format, "npz");
    EXPECT_EQ(s.names, kNames) << f;  // '<U12' and '|S12' names
    EXPECT_EQ(s.frames, 5u);
    EXPECT_EQ(s.columns, 4u);
    EXPECT_EQ(s.data, ref.data) << f;  // float32 and float64 weights, exactly
    EXPECT_EQ(s.fps, std::string(f) == "fps.npz" ? 60.0 : 0.0) << f;
    EXPECT_TRUE(s.times.empty());
  }
  const NamedSequence p = Read(dir + "/positional.npz");
  EXPECT_TRUE(p.names.empty());
  EXPECT_EQ(p.data, ref.data);
  ExpectOneLineWith(InputErrorOf(dir + "/intnames.npz"), {"intnames.npz:names.npy", "'<i8'"});
}

TEST(CoefficientFile, AudioToFaceJson) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  const NamedSequence s = Read(dir + "/a2f.json");
  EXPECT_EQ(s.format, "json");
  EXPECT_EQ(s.names, kNames);
  EXPECT_EQ(s.fps, 30.0);
  EXPECT_EQ(s.data, ReadNpy(dir + "/ref.npy").data);
}

TEST(CoefficientFile, LiveLinkFaceCsvAt60) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  const NamedSequence s = Read(dir + "/llf60.csv");
  EXPECT_EQ(s.format, "csv");
  ASSERT_EQ(s.names.size(), 61u);  // 52 shapes + 9 rotations; Timecode, BlendShapeCount skipped
  EXPECT_EQ(s.names[0], "EyeBlinkLeft");
  EXPECT_EQ(s.names[15], "JawRight");
  EXPECT_EQ(s.names[52], "HeadYaw");
  EXPECT_EQ(s.fps, 60.0);  // rate 60 inferred from FF up to 59
  ASSERT_EQ(s.frames, 90u);
  ASSERT_EQ(s.times.size(), 90u);
  for (size_t i = 0; i < 90; ++i) EXPECT_EQ(s.times[i], i / 60.0) << i;
  // Values as the app prints them (8 decimals) against the float32 reference.
  const NpyArray ref = ReadNpy(dir + "/llf_ref.npy");
  EXPECT_NEAR(s.data[3 * 61 + 17], ref.data[3 * 52 + 17], 5e-9);  // JawOpen
  EXPECT_NEAR(s.data[3 * 61 + 15], ref.data[3 * 52 + 16], 5e-9);  // JawRight (ARKit 16)
}

TEST(CoefficientFile, ThirtyFpsTimecodeWithHalfFrameRows) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  const NamedSequence s = Read(dir + "/llf30x2.csv");
  EXPECT_EQ(s.fps, 60.0);  // timecode rate 30, rows every 0.5 timecode frames
  ASSERT_EQ(s.frames, 90u);
  EXPECT_EQ(s.times[1], 0.5 / 30);
  EXPECT_EQ(s.times[89], 44.5 / 30);
}

TEST(CoefficientFile, ShortCsvNeedsTheTimecodeRate) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  ExpectOneLineWith(InputErrorOf(dir + "/short.csv"), {"short.csv", "--timecode-fps"});
  const NamedSequence s = Read(dir + "/short.csv", 60);
  EXPECT_EQ(s.fps, 60.0);
  EXPECT_EQ(s.times[9], 9 / 60.0);
}

TEST(CoefficientFile, CsvErrorsNameRowColumnAndValue) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  // Rows count the header as row 1; frame = row - 2.
  ExpectOneLineWith(InputErrorOf(dir + "/nan.csv"),
                    {"nan.csv: row 6 (frame 4), column 20 'JawOpen'", "nan", "not finite"});
  ExpectOneLineWith(InputErrorOf(dir + "/inf.csv"),
                    {"inf.csv: row 9 (frame 7), column 4 'EyeLookDownLeft'", "inf"});
  ExpectOneLineWith(InputErrorOf(dir + "/text.csv"),
                    {"text.csv: row 8 (frame 6), column 22", "'0.5x' is not a number"});
  ExpectOneLineWith(InputErrorOf(dir + "/ragged.csv"),
                    {"ragged.csv: row 5 (frame 3)", "61 fields", "header has 63", "ragged"});
  ExpectOneLineWith(InputErrorOf(dir + "/nonmonotonic.csv"),
                    {"nonmonotonic.csv: row 8 (frame 6)", "'10:20:30:55.000'", "non-monotonic"});
  ExpectOneLineWith(InputErrorOf(dir + "/gap.csv"),
                    {"gap.csv: row 31 (frame 29)", "'10:20:31:22.000'", "gap"});
}

TEST(CoefficientFile, EmptyAndMissingFiles) {
  const std::string dir = ae::test::TmpRoot();
  std::ofstream(dir + "/empty.csv").close();
  ExpectOneLineWith(InputErrorOf(dir + "/empty.csv"), {"empty.csv: row 1", "empty file"});
  std::ofstream(dir + "/header_only.csv") << "jawOpen,mouthClose\n";
  ExpectOneLineWith(InputErrorOf(dir + "/header_only.csv"), {"no frames"});
  std::ofstream(dir + "/bad.json") << "{\"facsNames\": [\"a\"], \"weightMat\": [[NaN]]}";
  ExpectOneLineWith(InputErrorOf(dir + "/bad.json"), {"bad.json", "not valid JSON"});
  std::ofstream(dir + "/rows.json")
      << "{\"facsNames\": [\"a\", \"b\"], \"numFrames\": 2, \"weightMat\": [[0, 1], [0.5]]}";
  ExpectOneLineWith(InputErrorOf(dir + "/rows.json"), {"weightMat[1]", "1 values, expected 2"});
  std::ofstream(dir + "/text.json")
      << "{\"facsNames\": [\"a\", \"b\"], \"weightMat\": [[0, \"x\"]]}";
  ExpectOneLineWith(InputErrorOf(dir + "/text.json"),
                    {"weightMat[0][1] (frame 0, 'b') = \"x\"", "expected a number"});
  std::ofstream(dir + "/notzip.npz") << "not a zip";
  ExpectOneLineWith(InputErrorOf(dir + "/notzip.npz"), {"notzip.npz", "zip"});
  try {
    Read(dir + "/none.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
}

}  // namespace
}  // namespace ae
