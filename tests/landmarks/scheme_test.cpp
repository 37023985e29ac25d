// The shipped schemes (avatar-eval-100, ibug-68) and their checks.
#include "landmarks/scheme.h"

#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/gltf_loader.h"

namespace ae {
namespace {

const std::string kScheme = std::string(AE_ASSET_DIR) + "/avatars/landmark_scheme.json";
const std::string kIbug = std::string(AE_ASSET_DIR) + "/schemes/ibug-68.json";

std::string ReadText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseLandmarkScheme(text, "x.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SchemeTest, BuiltInSchemeHasThePaperRegions) {
  const LandmarkScheme s = LoadLandmarkScheme(kScheme);
  EXPECT_EQ(s.size(), 100);
  EXPECT_EQ(s.Indices("jaw").size(), 17u);
  EXPECT_EQ(s.Indices("eyebrows").size(), 18u);
  EXPECT_EQ(s.Indices("eyes").size(), 20u);
  EXPECT_EQ(s.Indices("nose").size(), 13u);
  EXPECT_EQ(s.Indices("mouth").size(), 32u);
  EXPECT_TRUE(s.Indices("ears").empty());
  ASSERT_EQ(s.inner_lip_pairs.size(), 7u);
  for (const auto& [u, l] : s.inner_lip_pairs) {
    EXPECT_NE(s.landmark_names[u].find("inner_upper"), std::string::npos);
    EXPECT_NE(s.landmark_names[l].find("inner_lower"), std::string::npos);
  }
  const std::vector<int> m = s.MirrorMap();
  for (int i = 0; i < s.size(); ++i) EXPECT_EQ(m[m[i]], i);
  EXPECT_EQ(m[0], 16);  // jaw contour ends mirror each other
}

TEST(SchemeTest, ShippedHundredIsTheCommittedScheme) {
  EXPECT_EQ(ReadText(std::string(AE_SOURCE_DIR) + "/assets/schemes/avatar-eval-100.json"),
            ReadText(std::string(AE_SOURCE_DIR) + "/assets/landmark_scheme.json"));
  EXPECT_EQ(ReadText(std::string(AE_ASSET_DIR) + "/schemes/avatar-eval-100.json"),
            ReadText(kScheme));
}

TEST(SchemeTest, IbugSchemeIsThe300WLayout) {
  const LandmarkScheme s = LoadLandmarkScheme(kIbug);
  EXPECT_EQ(s.name, "ibug-68");
  ASSERT_EQ(s.size(), 68);
  const std::vector<std::pair<std::string, std::pair<int, int>>> ranges = {{"jaw", {0, 16}},
                                                                           {"eyebrows", {17, 26}},
                                                                           {"nose", {27, 35}},
                                                                           {"eyes", {36, 47}},
                                                                           {"mouth", {48, 67}}};
  for (const auto& [region, r] : ranges) {
    std::vector<int> want;
    for (int i = r.first; i <= r.second; ++i) want.push_back(i);
    EXPECT_EQ(s.Indices(region), want) << region;
  }
  const std::vector<std::pair<int, int>> lips = {{61, 67}, {62, 66}, {63, 65}};
  EXPECT_EQ(s.inner_lip_pairs, lips);
  const std::vector<int> m = s.MirrorMap();
  for (int i = 0; i < s.size(); ++i) EXPECT_EQ(m[m[i]], i);
  // The dlib / 300-W flip: jaw, brows, nose base, eyes, lips.
  const std::vector<std::pair<int, int>> flips = {
      {0, 16},  {7, 9},   {17, 26}, {21, 22}, {31, 35}, {32, 34}, {36, 45}, {39, 42}, {37, 44},
      {40, 47}, {41, 46}, {48, 54}, {49, 53}, {59, 55}, {60, 64}, {61, 63}, {67, 65}};
  for (const auto& [a, b] : flips) EXPECT_EQ(m[a], b) << a;
  for (int mid : {8, 27, 28, 29, 30, 33, 51, 57, 62, 66}) EXPECT_EQ(m[mid], mid) << mid;
  EXPECT_TRUE(s.region_weights.empty());
}

TEST(SchemeTest, AnyCountWithoutLipPairsAndWithWeights) {
  const std::string text = R"({"name": "tiny", "landmarks": [
      {"name": "j", "region": "jaw"}, {"name": "b", "region": "eyebrows"},
      {"name": "e", "region": "eyes"}, {"name": "n", "region": "nose"},
      {"name": "m", "region": "mouth"}],
      "regionWeights": {"mouth": 2.5, "jaw": 0.5}})";
  const LandmarkScheme s = ParseLandmarkScheme(text, "tiny.json");
  EXPECT_EQ(s.size(), 5);
  EXPECT_TRUE(s.inner_lip_pairs.empty());
  ASSERT_EQ(s.region_weights.size(), 2u);
  EXPECT_EQ(s.region_weights[0], std::make_pair(std::string("jaw"), 0.5));
  EXPECT_EQ(s.region_weights[1], std::make_pair(std::string("mouth"), 2.5));
}

TEST(SchemeTest, MismatchedAnchorNamesTheLandmark) {
  const LandmarkScheme s = LoadLandmarkScheme(kScheme);
  Avatar a;
  a.source = "a.gltf";
  a.positions.assign(3, glm::vec3(0));
  a.indices = {0, 1, 2};
  for (int i = 0; i < s.size(); ++i)
    a.landmarks.push_back({0, {1, 0, 0}, s.landmark_regions[i], s.landmark_names[i]});
  EXPECT_NO_THROW(CheckAvatarAgainstScheme(a, s));
  a.landmarks[70].region = "nose";
  try {
    CheckAvatarAgainstScheme(a, s);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("landmarks[70].region = 'nose'"), std::string::npos)
        << e.what();
  }
  a.landmarks.pop_back();
  EXPECT_THROW(CheckAvatarAgainstScheme(a, s), Error);
}

TEST(SchemeTest, BrokenSchemesAreOneLineErrors) {
  nlohmann::json j = nlohmann::json::parse(ReadText(kScheme));
  nlohmann::json bad = j;
  bad["landmarks"][3]["region"] = "ears";
  std::string e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("x.json: landmarks[3].region = 'ears': only the regions jaw, eyebrows, eyes, "
                   "nose, mouth are supported"),
            std::string::npos)
      << e;
  bad = j;
  for (int i = 0; i < 17; ++i) bad["landmarks"][i]["region"] = "mouth";
  bad["mirrorPairs"] = nlohmann::json::array();
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("landmarks: region jaw has no landmarks"), std::string::npos) << e;
  bad = j;
  bad["innerLipPairs"].erase(0);
  EXPECT_EQ(ErrorOf(bad.dump()), "");  // any number of pairs
  bad["innerLipPairs"].push_back({85, 98});
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("innerLipPairs[6] = [85,98]: a landmark appears in two inner-lip pairs"),
            std::string::npos)
      << e;
  bad = j;
  bad["landmarks"][4]["name"] = "jaw_0";
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("landmarks[4].name = 'jaw_0': also landmarks[0]"), std::string::npos) << e;
  bad = j;
  bad.erase("name");
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("x.json: name = missing"), std::string::npos) << e;
  bad = j;
  bad["regionWeights"] = {{"mouth", -1}};
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("regionWeights.mouth = -1: must be a finite number > 0"), std::string::npos)
      << e;
  bad["regionWeights"] = {{"cheeks", 1}};
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("regionWeights.cheeks: only the regions"), std::string::npos) << e;
  bad = j;
  bad["innerLipPairs"][0] = {0, 99};
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("mouth region"), std::string::npos) << e;
  bad = j;
  bad["mirrorPairs"][0] = {0, 20};
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("different regions"), std::string::npos) << e;
  bad = j;
  bad["landmarks"][5]["index"] = 7;
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("landmarks[5].index = 7"), std::string::npos) << e;
  e = ErrorOf("{not json");
  EXPECT_NE(e.find("x.json: JSON parse error"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_THROW(LoadLandmarkScheme("/nonexistent/scheme.json"), Error);
}

}  // namespace
}  // namespace ae
