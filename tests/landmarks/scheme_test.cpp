// The committed 100-point scheme and its checks.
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

TEST(SchemeTest, BuiltInAvatarsMatchTheScheme) {
  const LandmarkScheme s = LoadLandmarkScheme(kScheme);
  for (const char* name : {"amara", "kenji", "lukas"}) {
    const std::string path = std::string(AE_ASSET_DIR) + "/avatars/" + name + "/" + name + ".gltf";
    EXPECT_EQ(SchemePathForAvatar(path), kScheme);
    LoadOptions lo;
    lo.load_images = false;
    lo.load_texture_basis = false;
    const Avatar a = LoadAvatar(path, lo);
    EXPECT_NO_THROW(CheckAvatarAgainstScheme(a, s)) << name;
  }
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
  bad["landmarks"][3]["region"] = "mouth";  // jaw 16, mouth 33
  std::string e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("region jaw has 16 landmarks"), std::string::npos) << e;
  bad = j;
  bad["innerLipPairs"].erase(0);
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("innerLipPairs: 6 pairs"), std::string::npos) << e;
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
