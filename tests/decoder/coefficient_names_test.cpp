#include "decoder/coefficient_names.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "decoder/error.h"

namespace ae {
namespace {

TEST(CoefficientNames, KeysMatchAcrossConventions) {
  for (const char* n : {"eyeBlinkLeft", "EyeBlinkLeft", "eyeBlink_L", "eyeBlink_l", "eye_blink_L",
                        "EYEBLINKLEFT", "eyeBlink.L"})
    EXPECT_EQ(CoefficientNameKey(n), "eyeblinkleft") << n;
  EXPECT_EQ(CoefficientNameKey("mouthSmile_R"), "mouthsmileright");
  EXPECT_EQ(CoefficientNameKey("jawOpen"), "jawopen");
  EXPECT_EQ(CoefficientNameKey("HeadRoll"), "headroll");  // not "head" + "right"
  EXPECT_EQ(CoefficientNameKey("_L"), "l");               // a bare suffix is a name
}

TEST(CoefficientNames, CaptureNamesOntoAnUnderscoreRig) {
  const std::vector<std::string> avatar = {"eyeBlink_L", "eyeBlink_R", "jawOpen", "tongueOut"};
  const CoefficientMapping m =
      MapCoefficientNames({"HeadYaw", "JawOpen", "EyeBlinkRight", "EyeBlinkLeft"}, avatar, "f.csv");
  EXPECT_EQ(m.column_of, (std::vector<int>{3, 2, 1, -1}));
  EXPECT_EQ(m.unknown, (std::vector<std::string>{"HeadYaw"}));
  EXPECT_EQ(m.missing, (std::vector<std::string>{"tongueOut"}));
  EXPECT_EQ(m.file_name[0], "EyeBlinkLeft");
  EXPECT_EQ(m.file_name[3], "");
}

TEST(CoefficientNames, UnderscoreNamesOntoAnArkitRig) {
  const std::vector<std::string> avatar = {"eyeBlinkLeft", "mouthSmileRight", "jawOpen"};
  const CoefficientMapping m =
      MapCoefficientNames({"jawopen", "mouthSmile_R", "eyeBlink_L"}, avatar, "f.json");
  EXPECT_EQ(m.column_of, (std::vector<int>{2, 1, 0}));
  EXPECT_TRUE(m.unknown.empty());
  EXPECT_TRUE(m.missing.empty());
}

TEST(CoefficientNames, DuplicatesAreOneLineErrors) {
  try {
    MapCoefficientNames({"jawOpen", "EyeBlinkLeft", "eyeBlink_L"}, {"eyeBlinkLeft"}, "f.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_STREQ(e.what(),
                 "f.csv: name 2 'eyeBlink_L' duplicates name 1 'EyeBlinkLeft' (names match "
                 "case-insensitively, Left/Right = _L/_R)");
  }
  // An avatar with both spellings: exact names still map, a third spelling is ambiguous.
  const std::vector<std::string> both = {"eyeBlinkLeft", "eyeBlink_L"};
  EXPECT_EQ(MapCoefficientNames({"eyeBlink_L"}, both, "f").column_of, (std::vector<int>{-1, 0}));
  EXPECT_THROW(MapCoefficientNames({"EyeBlinkLeft"}, both, "f"), Error);
}

TEST(CoefficientNames, JoinNamesCapsTheList) {
  EXPECT_EQ(JoinNames({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(JoinNames({"a", "b", "c"}, 2), "a, b, ... (1 more)");
}

}  // namespace
}  // namespace ae
