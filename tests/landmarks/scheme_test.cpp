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
  // The file's descriptive "regions" (jaw first) leaves the paper's report order.
  const std::vector<std::string> order = {"eyebrows", "eyes", "nose", "mouth", "jaw"};
  EXPECT_EQ(s.regions, order);
  EXPECT_EQ(s.regions, PaperRegionOrder());
  EXPECT_EQ(s.opening_reference, s.Indices("nose"));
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
  EXPECT_EQ(s.regions, PaperRegionOrder());
  EXPECT_EQ(s.opening_reference, s.Indices("nose"));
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
  bad["landmarks"][3]["region"] = "Ears";
  std::string e = ErrorOf(bad.dump());
  EXPECT_EQ(e,
            "x.json: landmarks[3].region = 'Ears': a region name is [a-z][a-z0-9_]*, 1 to 32 "
            "characters");
  // Any region name, but the file's descriptive "regions" must list it.
  bad["landmarks"][3]["region"] = "ears";
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("x.json: regions = [{"), std::string::npos) << e;
  EXPECT_NE(e.find("]: region 'ears' is used by landmarks but not listed"), std::string::npos) << e;
  bad.erase("regions");
  bad["mirrorPairs"] = nlohmann::json::array();  // landmark 3 has a jaw partner
  EXPECT_EQ(ParseLandmarkScheme(bad.dump(), "x.json").regions.back(), "ears");
  bad = j;
  for (int i = 0; i < 17; ++i) bad["landmarks"][i]["region"] = "mouth";
  bad["mirrorPairs"] = nlohmann::json::array();
  e = ErrorOf(bad.dump());
  EXPECT_EQ(e,
            "x.json: regions[0] = 'jaw': no landmark is in this region (regions must list "
            "exactly the regions the landmarks use: mouth, eyebrows, eyes, nose)");
  bad.erase("regions");  // a scheme without a jaw
  EXPECT_EQ(ParseLandmarkScheme(bad.dump(), "x.json").regions,
            (std::vector<std::string>{"eyebrows", "eyes", "nose", "mouth"}));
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
  EXPECT_EQ(e,
            "x.json: regionWeights.cheeks: not a region of the scheme (eyebrows, eyes, nose, "
            "mouth, jaw)");
  bad = j;
  bad["innerLipPairs"][0] = {0, 99};  // any two landmarks, no longer only the mouth's
  EXPECT_EQ(ErrorOf(bad.dump()), "");
  bad["innerLipPairs"][0] = {99, 99};
  e = ErrorOf(bad.dump());
  EXPECT_NE(e.find("innerLipPairs[0] = [99,99]: indices must be distinct"), std::string::npos) << e;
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

// A minimal scheme text: landmarks (name, region) and the extra top-level
// members in `rest` (JSON, starting with a comma).
std::string Scheme(const std::vector<std::pair<std::string, std::string>>& landmarks,
                   const std::string& rest = "") {
  nlohmann::json lms = nlohmann::json::array();
  for (const auto& [name, region] : landmarks) lms.push_back({{"name", name}, {"region", region}});
  return R"({"name": "mine", "landmarks": )" + lms.dump() + rest + "}";
}

TEST(SchemeTest, CustomRegionsInDefaultOrder) {
  // The paper's regions present first in PaperRegionOrder(), then the
  // others in order of first appearance.
  const LandmarkScheme s = ParseLandmarkScheme(Scheme({{"c0", "cheeks"},
                                                       {"j0", "jaw"},
                                                       {"bl", "brow_l"},
                                                       {"m0", "mouth"},
                                                       {"c1", "cheeks"},
                                                       {"br", "brow_r"},
                                                       {"e0", "eyes"}}),
                                               "mine.json");
  const std::vector<std::string> order = {"eyes", "mouth", "jaw", "cheeks", "brow_l", "brow_r"};
  EXPECT_EQ(s.regions, order);
  EXPECT_EQ(s.Indices("cheeks"), (std::vector<int>{0, 4}));
  EXPECT_TRUE(s.opening_reference.empty());  // no pairs, no nose: nothing to orient
  EXPECT_EQ(PaperRegionOrder(),
            (std::vector<std::string>{"eyebrows", "eyes", "nose", "mouth", "jaw"}));
}

TEST(SchemeTest, RegionsListSetsTheReportOrder) {
  const auto lms = std::vector<std::pair<std::string, std::string>>{
      {"bl", "brow_l"}, {"br", "brow_r"}, {"n", "nose"}, {"u", "lips_inner"}, {"l", "lips_inner"}};
  LandmarkScheme s =
      ParseLandmarkScheme(Scheme(lms, R"(, "regions": ["lips_inner", "brow_r", "nose", "brow_l"],
                      "innerLipPairs": [[3, 4]], "regionWeights": {"lips_inner": 2})"),
                          "mine.json");
  EXPECT_EQ(s.regions, (std::vector<std::string>{"lips_inner", "brow_r", "nose", "brow_l"}));
  EXPECT_EQ(s.opening_reference, (std::vector<int>{2}));  // the nose region
  ASSERT_EQ(s.region_weights.size(), 1u);
  EXPECT_EQ(s.region_weights[0].first, "lips_inner");
  // Exactly the regions used, each once.
  EXPECT_EQ(ErrorOf(Scheme(lms, R"(, "regions": ["lips_inner", "brow_r", "nose"])")),
            "x.json: regions = [\"lips_inner\",\"brow_r\",\"nose\"]: region 'brow_l' is used "
            "by landmarks but not listed");
  EXPECT_EQ(ErrorOf(Scheme(lms, R"(, "regions": ["brow_l", "brow_r", "nose", "lips_inner",
                                                   "cheeks"])")),
            "x.json: regions[4] = 'cheeks': no landmark is in this region (regions must list "
            "exactly the regions the landmarks use: brow_l, brow_r, nose, lips_inner)");
  EXPECT_EQ(ErrorOf(Scheme(lms, R"(, "regions": ["brow_l", "brow_l", "nose", "lips_inner"])")),
            "x.json: regions[1] = 'brow_l': listed twice");
  EXPECT_EQ(ErrorOf(Scheme(lms, R"(, "regions": "brow_l")")),
            "x.json: regions = \"brow_l\": expected an array of region names in report order");
  EXPECT_EQ(
      ErrorOf(Scheme(lms, R"(, "regions": ["brow_l", {"name": "brow_r"}, "nose", "lips_inner"])")),
      "x.json: regions[1] = {\"name\":\"brow_r\"}: expected a region name (or, in every entry, "
      "an object with a string \"name\")");
  // The descriptive form of the shipped files: ranges checked, order kept.
  s = ParseLandmarkScheme(Scheme(lms, R"(, "regions": [{"name": "lips_inner", "first": 3,
      "last": 4}, {"name": "nose"}, {"name": "brow_l"}, {"name": "brow_r", "first": 1}])"),
                          "mine.json");
  EXPECT_EQ(s.regions, (std::vector<std::string>{"nose", "brow_l", "brow_r", "lips_inner"}));
  EXPECT_EQ(ErrorOf(Scheme(lms, R"(, "regions": [{"name": "lips_inner", "first": 2},
      {"name": "nose"}, {"name": "brow_l"}, {"name": "brow_r"}])")),
            "x.json: regions[0].first = 2: region lips_inner's first landmark is 3");
}

TEST(SchemeTest, RegionNameRules) {
  EXPECT_EQ(RegionNameProblem("cheeks"), "");
  EXPECT_EQ(RegionNameProblem("lips_inner2"), "");
  EXPECT_EQ(RegionNameProblem(std::string(32, 'a')), "");
  const std::string syntax = "a region name is [a-z][a-z0-9_]*, 1 to 32 characters";
  for (const std::string& bad :
       {std::string(33, 'a'), std::string(""), std::string("2eyes"), std::string("_x"),
        std::string("Eyes"), std::string("left eye"), std::string("eye-l")})
    EXPECT_EQ(RegionNameProblem(bad), syntax) << bad;
  EXPECT_EQ(RegionNameProblem("all"), "'all' is the pool of every landmark, not a region");
  for (const char* group : {"lip_closure", "geometry", "frames"})
    EXPECT_EQ(RegionNameProblem(group),
              "'" + std::string(group) + "' names a group of metrics, not a region");
  EXPECT_EQ(ErrorOf(Scheme({{"a", "jaw"}, {"b", "all"}})),
            "x.json: landmarks[1].region = 'all': 'all' is the pool of every landmark, not a "
            "region");
  // At most 32 regions.
  std::vector<std::pair<std::string, std::string>> many;
  for (int i = 0; i < 33; ++i) many.push_back({"p" + std::to_string(i), "r" + std::to_string(i)});
  EXPECT_EQ(ErrorOf(Scheme(many)), "x.json: landmarks[32].region = 'r32': more than 32 regions");
  many.pop_back();
  EXPECT_EQ(ParseLandmarkScheme(Scheme(many), "x.json").regions.size(), 32u);
}

TEST(SchemeTest, OpeningReferenceWithoutANose) {
  const auto lms = std::vector<std::pair<std::string, std::string>>{
      {"tip", "snout"}, {"bridge", "snout"}, {"u0", "lips"},
      {"l0", "lips"},   {"u1", "lips"},      {"l1", "lips"}};
  const std::string pairs = R"(, "innerLipPairs": [[2, 3], [4, 5]])";
  EXPECT_EQ(ErrorOf(Scheme(lms, pairs)),
            "x.json: openingReference = missing: the scheme has inner-lip pairs but no nose region "
            "to orient the lips' opening; add \"openingReference\": [landmark names above the "
            "mouth]");
  const LandmarkScheme s = ParseLandmarkScheme(
      Scheme(lms, pairs + R"(, "openingReference": ["bridge", "tip"])"), "mine.json");
  EXPECT_EQ(s.opening_reference, (std::vector<int>{1, 0}));
  EXPECT_EQ(s.inner_lip_pairs.size(), 2u);
  // Without pairs nothing needs orienting; a reference is still checked.
  EXPECT_TRUE(ParseLandmarkScheme(Scheme(lms), "mine.json").opening_reference.empty());
  EXPECT_EQ(ErrorOf(Scheme(lms, pairs + R"(, "openingReference": ["chin"])")),
            "x.json: openingReference[0] = \"chin\": not the name of a landmark of the scheme");
  EXPECT_EQ(ErrorOf(Scheme(lms, pairs + R"(, "openingReference": ["tip", "tip"])")),
            "x.json: openingReference[1] = \"tip\": listed twice");
  EXPECT_EQ(ErrorOf(Scheme(lms, pairs + R"(, "openingReference": ["u0"])")),
            "x.json: openingReference[0] = \"u0\": an inner-lip landmark cannot orient the lips' "
            "opening");
  EXPECT_EQ(ErrorOf(Scheme(lms, pairs + R"(, "openingReference": [])")),
            "x.json: openingReference = []: expected a non-empty array of landmark names");
  // With a nose region the nose orients the opening: no second source.
  const auto with_nose = std::vector<std::pair<std::string, std::string>>{
      {"tip", "nose"}, {"u0", "lips"}, {"l0", "lips"}};
  EXPECT_EQ(ParseLandmarkScheme(Scheme(with_nose, R"(, "innerLipPairs": [[1, 2]])"), "n.json")
                .opening_reference,
            (std::vector<int>{0}));
  EXPECT_EQ(
      ErrorOf(Scheme(with_nose, R"(, "innerLipPairs": [[1, 2]], "openingReference": ["tip"])")),
      "x.json: openingReference = [\"tip\"]: the scheme has a nose region, which orients the "
      "lips' opening; drop openingReference or rename the region");
}

}  // namespace
}  // namespace ae
