// Anchors sidecars (landmarks/anchors.h): parsing, errors, the lookup
// priority and its independence from where the avatar sits.
#include "landmarks/anchors.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSchemes = std::string(AE_ASSET_DIR) + "/schemes";

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// Two triangles (0, 1, 2) and (1, 3, 2).
Avatar TinyAvatar() {
  Avatar a;
  a.source = "tiny.gltf";
  a.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {5, 5, 5}};
  a.indices = {0, 1, 2, 1, 3, 2};
  return a;
}

const char* kTinyScheme = R"({"name": "tiny", "landmarks": [
    {"name": "j", "region": "jaw"}, {"name": "b", "region": "eyebrows"},
    {"name": "e", "region": "eyes"}, {"name": "n", "region": "nose"},
    {"name": "m", "region": "mouth"}]})";

json TinyAnchors() {
  return json::parse(R"({"schema": "avatar-eval/anchors", "version": 1, "scheme": "tiny.json",
      "landmarks": [{"name": "j", "vertex": 0}, {"name": "b", "vertex": 3},
                    {"name": "e", "triangle": 1, "barycentric": [0.25, 0.25, 0.5]},
                    {"name": "n", "vertex": 2}, {"name": "m", "vertex": 1}]})");
}

std::string ErrorOf(const json& anchors, const std::string& dir) {
  try {
    ParseAnchorsFile(anchors.dump(), dir + "/a.anchors.json", TinyAvatar(), kSchemes);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AnchorsTest, VertexAndTriangleAnchors) {
  const std::string dir = test::FreshTmpDir("anchors_parse");
  WriteText(fs::path(dir) / "tiny.json", kTinyScheme);
  const AvatarLandmarks r =
      ParseAnchorsFile(TinyAnchors().dump(), dir + "/a.anchors.json", TinyAvatar(), kSchemes);
  EXPECT_EQ(r.scheme.name, "tiny");
  EXPECT_EQ(r.scheme_path, dir + "/tiny.json");
  ASSERT_EQ(r.anchors.size(), 5u);
  EXPECT_EQ(r.anchors[0].triangle, 0u);
  EXPECT_EQ(r.anchors[0].barycentric, glm::vec3(1, 0, 0));
  // Vertex 3 is only in triangle 1 = (1, 3, 2): its second corner.
  EXPECT_EQ(r.anchors[1].triangle, 1u);
  EXPECT_EQ(r.anchors[1].barycentric, glm::vec3(0, 1, 0));
  EXPECT_EQ(r.anchors[2].triangle, 1u);
  EXPECT_EQ(r.anchors[2].barycentric, glm::vec3(0.25f, 0.25f, 0.5f));
  // Vertices 1 and 2 are in both: the first triangle wins.
  EXPECT_EQ(r.anchors[3].triangle, 0u);
  EXPECT_EQ(r.anchors[3].barycentric, glm::vec3(0, 0, 1));
  EXPECT_EQ(r.anchors[4].barycentric, glm::vec3(0, 1, 0));
  EXPECT_EQ(r.anchors[4].region, "mouth");
  EXPECT_EQ(r.anchors[4].name, "m");
}

TEST(AnchorsTest, BrokenSidecarsNameTheField) {
  const std::string dir = test::FreshTmpDir("anchors_errors");
  WriteText(fs::path(dir) / "tiny.json", kTinyScheme);
  const std::string f = dir + "/a.anchors.json: ";
  json bad = TinyAnchors();
  bad["schema"] = "avatar-eval/landmarks";
  EXPECT_EQ(ErrorOf(bad, dir),
            f + "schema = \"avatar-eval/landmarks\": expected \"avatar-eval/anchors\"");
  bad = TinyAnchors();
  bad["version"] = 2;
  EXPECT_EQ(ErrorOf(bad, dir), f + "version = 2: must be 1");
  bad = TinyAnchors();
  bad["landmarks"][1]["name"] = "x";
  EXPECT_EQ(ErrorOf(bad, dir), f + "landmarks[1].name = 'x': scheme tiny expects 'b'");
  bad = TinyAnchors();
  bad["landmarks"][3]["vertex"] = 5;
  EXPECT_EQ(ErrorOf(bad, dir), f + "landmarks[3].vertex = 5: must be an integer in [0, 5)");
  bad["landmarks"][3]["vertex"] = 4;
  EXPECT_EQ(ErrorOf(bad, dir), f + "landmarks[3].vertex = 4: no triangle uses this vertex");
  bad = TinyAnchors();
  bad["landmarks"][2]["barycentric"] = {0.5, 0.5, 0.5};
  EXPECT_EQ(ErrorOf(bad, dir),
            f + "landmarks[2].barycentric = [0.5,0.5,0.5]: weights must sum to 1");
  bad["landmarks"][2]["triangle"] = 2;
  EXPECT_EQ(ErrorOf(bad, dir), f + "landmarks[2].triangle = 2: must be an integer in [0, 2)");
  bad = TinyAnchors();
  bad["landmarks"][2]["vertex"] = 1;
  EXPECT_EQ(ErrorOf(bad, dir),
            f + "landmarks[2]: needs either \"vertex\" or \"triangle\" + \"barycentric\"");
  bad = TinyAnchors();
  bad["landmarks"].erase(4);
  EXPECT_EQ(ErrorOf(bad, dir), f + "landmarks: 4 anchors, scheme tiny has 5");
  bad = TinyAnchors();
  bad["scheme"] = "no-such-scheme";
  std::string e = ErrorOf(bad, dir);
  EXPECT_NE(e.find("no shipped landmark scheme 'no-such-scheme' (shipped: avatar-eval-100, "
                   "ibug-68"),
            std::string::npos)
      << e;
  bad["scheme"] = "missing.json";
  e = ErrorOf(bad, dir);
  EXPECT_NE(e.find(dir + "/missing.json: cannot open the landmark scheme"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  // A scheme path naming a device is refused, not read forever.
  bad["scheme"] = "/dev/zero";
  EXPECT_NE(ErrorOf(bad, dir).find("/dev/zero: a character device, not a file"), std::string::npos);
}

TEST(AnchorsTest, NoAnchorsSaysWhatToPass) {
  const std::string dir = test::FreshTmpDir("anchors_none");
  const std::string path = dir + "/head.glb";
  try {
    ResolveAvatarLandmarks(path, TinyAvatar(), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_EQ(std::string(e.what()),
              path +
                  ": no landmark anchors: pass --anchors FILE or put head.anchors.json beside "
                  "it (see README \"Any avatar\")");
  }
  AnchorOptions o;
  o.anchors = dir + "/nope.json";
  try {
    ResolveAvatarLandmarks(path, TinyAvatar(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find("nope.json: --anchors: no such file"), std::string::npos);
  }
}

// A built-in copied elsewhere: its extras still resolve (to the shipped
// scheme), its sidecars by priority, and its iBUG anchors sit on the same
// vertices as the 100-point anchors where the layouts share a point.
TEST(AnchorsTest, PriorityAndLookupIndependentOfTheFolder) {
  const fs::path src = fs::path(AE_ASSET_DIR) / "avatars" / "amara";
  const fs::path dir = fs::path(test::FreshTmpDir("anchors_priority")) / "elsewhere";
  fs::create_directories(dir);
  for (const char* f : {"amara.gltf", "amara.bin"}) fs::copy_file(src / f, dir / f);
  const std::string path = (dir / "amara.gltf").string();
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  const Avatar avatar = LoadAvatar(path, lo);

  AvatarLandmarks r = ResolveAvatarLandmarks(path, avatar, {});
  EXPECT_EQ(r.origin, "extras");
  EXPECT_EQ(r.scheme.name, "avatar-eval-100");
  EXPECT_EQ(r.scheme_path, kSchemes + "/avatar-eval-100.json");
  const std::vector<LandmarkAnchor> hundred = r.anchors;
  ASSERT_EQ(hundred.size(), 100u);

  AnchorOptions ibug;
  ibug.scheme = "ibug-68";
  EXPECT_THROW(ResolveAvatarLandmarks(path, avatar, ibug), Error);  // no sidecar yet
  fs::copy_file(src / "amara.ibug-68.anchors.json", dir / "amara.ibug-68.anchors.json");
  r = ResolveAvatarLandmarks(path, avatar, ibug);
  EXPECT_EQ(r.origin, "sidecar");
  EXPECT_EQ(r.scheme.name, "ibug-68");
  ASSERT_EQ(r.anchors.size(), 68u);
  const std::vector<LandmarkAnchor> i68 = r.anchors;
  // Shared points (iBUG index, 100-scheme index): jaw, brow ends, nasion,
  // nose base, eye corners, inner-lip corners and centre.
  std::vector<std::pair<int, int>> same;
  for (int k = 0; k < 17; ++k) same.push_back({k, k});
  for (int k = 0; k < 5; ++k) same.push_back({31 + k, 63 + k});
  for (const auto& p : std::vector<std::pair<int, int>>{{17, 17},
                                                        {21, 25},
                                                        {22, 26},
                                                        {26, 34},
                                                        {27, 55},
                                                        {36, 35},
                                                        {39, 40},
                                                        {42, 45},
                                                        {45, 50},
                                                        {60, 84},
                                                        {62, 88},
                                                        {64, 92},
                                                        {66, 96}})
    same.push_back(p);
  for (const auto& [a, b] : same) {
    EXPECT_EQ(i68[a].triangle, hundred[b].triangle) << i68[a].name << " vs " << hundred[b].name;
    EXPECT_EQ(i68[a].barycentric, hundred[b].barycentric) << i68[a].name;
  }

  // NAME.anchors.json beats the extras; --scheme still reaches the extras.
  fs::copy_file(dir / "amara.ibug-68.anchors.json", dir / "amara.anchors.json");
  r = ResolveAvatarLandmarks(path, avatar, {});
  EXPECT_EQ(r.origin, "sidecar");
  EXPECT_EQ(r.scheme.name, "ibug-68");
  AnchorOptions ours;
  ours.scheme = "avatar-eval-100";
  EXPECT_EQ(ResolveAvatarLandmarks(path, avatar, ours).origin, "extras");

  // --anchors beats both; a scheme file path works as --scheme.
  json a;
  a["schema"] = "avatar-eval/anchors";
  a["version"] = 1;
  a["scheme"] = kSchemes + "/avatar-eval-100.json";
  for (const LandmarkAnchor& h : hundred)
    a["landmarks"].push_back(
        {{"name", h.name},
         {"triangle", h.triangle},
         {"barycentric", {h.barycentric.x, h.barycentric.y, h.barycentric.z}}});
  const fs::path given = fs::path(test::FreshTmpDir("anchors_given")) / "mine.json";
  WriteText(given, a.dump());
  AnchorOptions o;
  o.anchors = given.string();
  r = ResolveAvatarLandmarks(path, avatar, o);
  EXPECT_EQ(r.origin, "anchors");
  EXPECT_EQ(r.anchors_path, given.string());
  EXPECT_EQ(r.anchors.size(), 100u);
  EXPECT_EQ(r.anchors[99].triangle, hundred[99].triangle);
  o.scheme = kSchemes + "/ibug-68.json";
  try {
    ResolveAvatarLandmarks(path, avatar, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("anchors of scheme avatar-eval-100, but --scheme asks "
                                         "for ibug-68"),
              std::string::npos)
        << e.what();
  }

  // ApplyAvatarLandmarks swaps the avatar's anchors.
  Avatar copy = avatar;
  ApplyAvatarLandmarks(path, ibug, &copy);
  EXPECT_EQ(copy.landmarks.size(), 68u);
}

}  // namespace
}  // namespace ae
