// Vertex sets for LVE/MVE/FDD (metrics/geometry.h) for avatars without our
// materials: a sidecar of vertex indices, or derived from the anchors.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "metrics/geometry.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kAmara = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";

Avatar LoadAmara() {
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  return LoadAvatar(kAmara, lo);
}

// |a ∩ b| / |a| for ascending index lists.
double Covered(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  std::vector<uint32_t> both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return static_cast<double>(both.size()) / static_cast<double>(a.size());
}

std::string ErrorOf(const json& j, const Avatar& a) {
  try {
    ParseVertexSets(j.dump(), "v.json", a);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(VertexSetsTest, DerivedFromTheAnchorsOverlapTheMaterialSets) {
  for (const char* scheme : {"avatar-eval-100", "ibug-68"}) {
    Avatar a = LoadAmara();
    const GeometryRegions by_material = SelectGeometryRegions(a);
    AnchorOptions o;
    o.scheme = scheme;
    ApplyAvatarLandmarks(kAmara, o, &a);
    const GeometryRegions derived = DeriveGeometryRegions(a);
    EXPECT_EQ(by_material.source, "materials");
    EXPECT_EQ(derived.source, "anchors");
    // Most lip vertices are inside the mouth contour (the rest are on the
    // lips' inner, camera-averted side), and most of what the contour
    // selects is lip; the face set is mostly face material.
    const double lip_recall = Covered(by_material.lips, derived.lips);
    const double lip_precision = Covered(derived.lips, by_material.lips);
    const double face_precision = Covered(derived.face, by_material.face);
    const double upper_precision = Covered(derived.upper_face, by_material.upper_face);
    std::printf(
        "%s: lips %zu (materials %zu), recall %.3f precision %.3f; face %zu (%zu) "
        "precision %.3f; upper face %zu (%zu) precision %.3f\n",
        scheme, derived.lips.size(), by_material.lips.size(), lip_recall, lip_precision,
        derived.face.size(), by_material.face.size(), face_precision, derived.upper_face.size(),
        by_material.upper_face.size(), upper_precision);
    EXPECT_GE(lip_recall, 0.8) << scheme;
    EXPECT_GE(lip_precision, 0.8) << scheme;
    EXPECT_GE(face_precision, 0.95) << scheme;
    EXPECT_GE(upper_precision, 0.9) << scheme;
    for (uint32_t v : derived.upper_face)
      EXPECT_FALSE(std::binary_search(derived.lips.begin(), derived.lips.end(), v));
  }
}

TEST(VertexSetsTest, SidecarSetsAndErrors) {
  const Avatar a = LoadAmara();
  json j = {{"schema", "avatar-eval/vertex_sets"},
            {"version", 1},
            {"lips", {7, 3, 3, 5}},
            {"face", {1, 2, 3, 4, 5, 6, 7}},
            {"upper_face", {2, 1}}};
  const GeometryRegions r = ParseVertexSets(j.dump(), "v.json", a);
  EXPECT_EQ(r.source, "sidecar");
  EXPECT_EQ(r.lips, (std::vector<uint32_t>{3, 5, 7}));
  EXPECT_EQ(r.face.size(), 7u);
  EXPECT_EQ(r.upper_face, (std::vector<uint32_t>{1, 2}));

  json bad = j;
  bad["lips"][1] = a.vertex_count();
  EXPECT_EQ(ErrorOf(bad, a), "v.json: lips[1] = " + std::to_string(a.vertex_count()) +
                                 ": must be an integer in [0, " + std::to_string(a.vertex_count()) +
                                 ")");
  bad = j;
  bad["face"] = json::array();
  EXPECT_EQ(ErrorOf(bad, a), "v.json: face: expected a non-empty array of vertex indices");
  bad = j;
  bad["schema"] = "x";
  EXPECT_EQ(ErrorOf(bad, a), "v.json: schema = \"x\": expected \"avatar-eval/vertex_sets\"");

  // Beside the glTF it is found by name; a given file wins; a missing given
  // file is an I/O error.
  const fs::path dir = test::FreshTmpDir("vertex_sets");
  const std::string head = (dir / "head.gltf").string();
  EXPECT_EQ(LoadGeometryRegions(head, "", a).source, "materials");
  std::ofstream((dir / "head.vertex_sets.json").string()) << j.dump();
  EXPECT_EQ(LoadGeometryRegions(head, "", a).lips, r.lips);
  try {
    LoadGeometryRegions(head, (dir / "none.json").string(), a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
}

}  // namespace
}  // namespace ae
