#include "assets/generator/landmark_scheme.h"

#include <nlohmann/json.hpp>

namespace ae::assets {
namespace {

std::vector<SchemeLandmark> Make() {
  std::vector<SchemeLandmark> s;
  auto add = [&](const std::string& name, const char* region) { s.push_back({name, region}); };
  auto n = [](const char* p, int i) { return std::string(p) + std::to_string(i); };
  for (int i = 0; i < 17; ++i) add(n("jaw_", i), "jaw");
  for (int i = 0; i < 9; ++i) add(n("brow_right_", i), "eyebrows");  // outer -> inner
  for (int i = 0; i < 9; ++i) add(n("brow_left_", i), "eyebrows");   // inner -> outer
  for (int i = 0; i < 10; ++i) add(n("eye_right_", i), "eyes");
  for (int i = 0; i < 10; ++i) add(n("eye_left_", i), "eyes");
  for (int i = 0; i < 5; ++i) add(n("nose_bridge_", i), "nose");
  add("nose_tip", "nose");
  add("nose_ala_right", "nose");
  add("nose_ala_left", "nose");
  for (int i = 0; i < 5; ++i) add(n("nose_base_", i), "nose");
  add("mouth_outer_corner_right", "mouth");
  for (int i = 0; i < 7; ++i) add(n("mouth_outer_upper_", i), "mouth");  // right -> left
  add("mouth_outer_corner_left", "mouth");
  for (int i = 0; i < 7; ++i) add(n("mouth_outer_lower_", i), "mouth");  // left -> right
  add("mouth_inner_corner_right", "mouth");
  for (int i = 0; i < 7; ++i) add(n("mouth_inner_upper_", i), "mouth");  // right -> left
  add("mouth_inner_corner_left", "mouth");
  for (int i = 0; i < 7; ++i) add(n("mouth_inner_lower_", i), "mouth");  // left -> right
  return s;
}

std::vector<SchemeLandmark> MakeIbug() {
  std::vector<SchemeLandmark> s;
  auto add = [&](const std::string& name, const char* region) { s.push_back({name, region}); };
  auto n = [](const char* p, int i) { return std::string(p) + std::to_string(i); };
  for (int i = 0; i < 17; ++i) add(n("jaw_", i), "jaw");
  for (int i = 0; i < 5; ++i) add(n("brow_right_", i), "eyebrows");  // outer -> inner
  for (int i = 0; i < 5; ++i) add(n("brow_left_", i), "eyebrows");   // inner -> outer
  for (int i = 0; i < 4; ++i) add(n("nose_bridge_", i), "nose");     // nasion -> tip
  for (int i = 0; i < 5; ++i) add(n("nose_base_", i), "nose");       // right -> left
  for (int i = 0; i < 6; ++i) add(n("eye_right_", i), "eyes");
  for (int i = 0; i < 6; ++i) add(n("eye_left_", i), "eyes");
  add("mouth_outer_corner_right", "mouth");
  for (int i = 0; i < 5; ++i) add(n("mouth_outer_upper_", i), "mouth");  // right -> left
  add("mouth_outer_corner_left", "mouth");
  for (int i = 0; i < 5; ++i) add(n("mouth_outer_lower_", i), "mouth");  // left -> right
  add("mouth_inner_corner_right", "mouth");
  for (int i = 0; i < 3; ++i) add(n("mouth_inner_upper_", i), "mouth");  // right -> left
  add("mouth_inner_corner_left", "mouth");
  for (int i = 0; i < 3; ++i) add(n("mouth_inner_lower_", i), "mouth");  // left -> right
  return s;
}

}  // namespace

const std::vector<SchemeLandmark>& IbugScheme() {
  static const std::vector<SchemeLandmark> s = MakeIbug();
  return s;
}

const std::vector<SchemeLandmark>& LandmarkScheme() {
  static const std::vector<SchemeLandmark> s = Make();
  return s;
}

std::vector<std::pair<int, int>> InnerLipPairs() {
  std::vector<std::pair<int, int>> p;
  for (int i = 0; i < 7; ++i) p.push_back({85 + i, 99 - i});
  return p;
}

std::vector<std::pair<int, int>> MirrorPairs() {
  std::vector<std::pair<int, int>> p;
  for (int i = 0; i < 8; ++i) p.push_back({i, 16 - i});
  for (int k = 0; k < 9; ++k) p.push_back({17 + k, 34 - k});
  const int eye_mirror[10] = {5, 4, 3, 2, 1, 0, 9, 8, 7, 6};
  for (int k = 0; k < 10; ++k) p.push_back({35 + k, 45 + eye_mirror[k]});
  p.push_back({61, 62});
  p.push_back({63, 67});
  p.push_back({64, 66});
  p.push_back({68, 76});
  for (int i = 0; i < 3; ++i) p.push_back({69 + i, 75 - i});
  for (int i = 0; i < 3; ++i) p.push_back({83 - i, 77 + i});
  p.push_back({84, 92});
  for (int i = 0; i < 3; ++i) p.push_back({85 + i, 91 - i});
  for (int i = 0; i < 3; ++i) p.push_back({99 - i, 93 + i});
  return p;
}

std::string LandmarkSchemeJson() {
  nlohmann::ordered_json j;
  j["name"] = "avatar-eval-100";
  j["version"] = 1;
  j["description"] =
      "100 landmarks: jaw 17, eyebrows 18, eyes 20, nose 13, mouth 32 (outer 16, inner 16). "
      "right/left = the subject's own side (right = -X = image left).";
  nlohmann::ordered_json regions = nlohmann::ordered_json::array();
  for (const auto& r : {std::make_tuple("jaw", 0, 16), std::make_tuple("eyebrows", 17, 34),
                        std::make_tuple("eyes", 35, 54), std::make_tuple("nose", 55, 67),
                        std::make_tuple("mouth", 68, 99)})
    regions.push_back(
        {{"name", std::get<0>(r)}, {"first", std::get<1>(r)}, {"last", std::get<2>(r)}});
  j["regions"] = regions;
  nlohmann::ordered_json lms = nlohmann::ordered_json::array();
  const auto& s = LandmarkScheme();
  for (size_t i = 0; i < s.size(); ++i)
    lms.push_back({{"index", i}, {"name", s[i].name}, {"region", s[i].region}});
  j["landmarks"] = lms;
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const auto& p : InnerLipPairs()) pairs.push_back({p.first, p.second});
  j["innerLipPairs"] = pairs;
  nlohmann::ordered_json mirror = nlohmann::ordered_json::array();
  for (const auto& p : MirrorPairs()) mirror.push_back({p.first, p.second});
  j["mirrorPairs"] = mirror;
  return j.dump(2) + "\n";
}

std::string AnchorsSidecarJson(const std::string& scheme,
                               const std::vector<SidecarAnchor>& anchors) {
  nlohmann::ordered_json j;
  j["schema"] = "avatar-eval/anchors";
  j["version"] = 1;
  j["scheme"] = scheme;
  nlohmann::ordered_json lms = nlohmann::ordered_json::array();
  for (const SidecarAnchor& a : anchors) {
    nlohmann::ordered_json o;
    o["name"] = a.name;
    o["triangle"] = a.triangle;
    o["barycentric"] = {a.barycentric.x, a.barycentric.y, a.barycentric.z};
    lms.push_back(o);
  }
  j["landmarks"] = lms;
  return j.dump(2) + "\n";
}

}  // namespace ae::assets
