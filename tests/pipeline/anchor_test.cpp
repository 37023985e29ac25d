// `anchor` (pipeline/jobs/anchor_job.h, landmarks/anchor_fit.h). The issue-12 bar:
// amara simplified by gltfpack (meshoptimizer) to <= 25,000 triangles, put
// under a root node scaled x100 and rotated 20 degrees (so no vertex order or
// frame helps), anchored from amara itself; the placed anchors, mapped back,
// lie within 2 mm mean / 4 mm max of amara's own, inner-lip pairs are shut at
// rest (<= 0.5 mm) and open at jawOpen = 1. Plus one-line errors that leave
// no output.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/anchor_fit.h"
#include "landmarks/anchors.h"
#include "landmarks/oracle.h"
#include "pipeline/jobs/anchor_job.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kAmara = fs::path(AE_ASSET_DIR) / "avatars" / "amara";

// A root node put over the test head: rotation (axis, degrees), uniform
// scale, translation.
struct Root {
  glm::vec3 axis{0, 1, 0};
  float degrees = 0;
  float scale = 1;
  glm::vec3 translation{0.0f};

  glm::mat3 Rotation() const {
    const float t = glm::radians(degrees), c = std::cos(t), s = std::sin(t);
    const glm::vec3 a = glm::normalize(axis);
    // Rodrigues: R = c I + s [a]x + (1 - c) a a^T (column-major glm).
    glm::mat3 r(c);
    r += s * glm::mat3(0, a.z, -a.y, -a.z, 0, a.x, a.y, -a.x, 0);
    r += (1 - c) * glm::outerProduct(a, a);
    return r;
  }
  // A point of the test head back in amara's frame.
  glm::vec3 Back(const glm::vec3& p) const {
    return glm::transpose(Rotation()) * (p - translation) / scale;
  }
};

// gltfpack's simplification of amara (meshoptimizer, -si 0.145: <= 25,000
// triangles) under a new root node.
std::string MakeTestHead(const std::string& dir, const Root& root) {
  const std::string packed = dir + "/packed.gltf";
  if (std::system(("gltfpack -i " + (kAmara / "amara.gltf").string() + " -o " + packed +
                   " -si 0.145 >/dev/null 2>&1")
                      .c_str()) != 0)
    return "";
  fs::copy_file(kAmara / "amara_albedo.png", fs::path(dir) / "amara_albedo.png");
  std::ifstream in(packed);
  json g = json::parse(in);
  json& scene = g["scenes"][g.value("scene", 0)];
  const float h = 0.5f * glm::radians(root.degrees);
  const glm::vec3 a = glm::normalize(root.axis) * std::sin(h);
  g["nodes"].push_back(
      {{"name", "test_root"},
       {"scale", {root.scale, root.scale, root.scale}},
       {"rotation", {a.x, a.y, a.z, std::cos(h)}},
       {"translation", {root.translation.x, root.translation.y, root.translation.z}},
       {"children", scene["nodes"]}});
  scene["nodes"] = json::array({g["nodes"].size() - 1});
  const std::string out = dir + "/mine.gltf";
  std::ofstream(out) << g.dump();
  return out;
}

std::vector<glm::vec3> Decoded(const Avatar& a, float jaw_open) {
  std::vector<float> w = a.NeutralCoefficients();
  if (jaw_open != 0) w[a.coefficient_index("jawOpen")] = jaw_open;
  Frame f = Decoder(a).Decode(w);
  return AnchorPositions(a, f);
}

// Anchors amara's test head under `root` from amara and checks the bar.
void CheckBar(const std::string& name, const Root& root, bool check_determinism) {
  const std::string dir = test::FreshTmpDir(name);
  const std::string mine_path = MakeTestHead(dir, root);
  ASSERT_FALSE(mine_path.empty());
  LoadOptions lo;
  lo.load_texture_basis = false;
  Avatar mine = LoadAvatar(mine_path, lo);
  ASSERT_LE(mine.triangle_count(), 25000);
  ASSERT_GE(mine.triangle_count(), 20000);
  ASSERT_TRUE(mine.landmarks.empty());  // gltfpack dropped the extras

  AnchorJobOptions o;
  o.avatar = mine_path;
  o.out = dir + "/mine.anchors.json";
  o.overlay = dir + "/mine.png";
  o.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const AnchorJobResult r = RunAnchorJob(o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s", AnchorSummaryText(r).c_str());
  EXPECT_NEAR(r.fit.scale, root.scale, 0.005f * root.scale);
  ASSERT_TRUE(fs::exists(o.overlay));
  // Deterministic: another run (other render thread count) writes the same bytes.
  if (check_determinism) {
    AnchorJobOptions again = o;
    again.out = dir + "/again.anchors.json";
    again.overlay = dir + "/again.png";
    again.threads = 1;
    RunAnchorJob(again);
    EXPECT_EQ(test::ReadWholeFile(again.out), test::ReadWholeFile(o.out));
    EXPECT_EQ(test::ReadWholeFile(again.overlay), test::ReadWholeFile(o.overlay));
    fs::remove(again.out);
  }

  // The sidecar beside the glTF is what every job now reads.
  const AvatarLandmarks placed = ApplyAvatarLandmarks(mine_path, {}, &mine);
  EXPECT_EQ(placed.origin, "sidecar");
  EXPECT_EQ(json::parse(test::ReadWholeFile(o.out))["scheme"], "avatar-eval-100");
  ASSERT_EQ(placed.anchors.size(), 100u);
  Avatar amara = LoadAvatar((kAmara / "amara.gltf").string(), lo);
  const AvatarLandmarks truth = ApplyAvatarLandmarks((kAmara / "amara.gltf").string(), {}, &amara);

  const std::vector<glm::vec3> p = Decoded(mine, 0), t = Decoded(amara, 0);
  double sum = 0, worst = 0;
  int worst_k = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    const double e = 1000.0 * glm::length(root.Back(p[k]) - t[k]);
    sum += e;
    if (e > worst) {
      worst = e;
      worst_k = static_cast<int>(k);
    }
  }
  const double mean = sum / p.size();
  std::printf("anchor error vs amara: mean %.3f mm, max %.3f mm (%s); anchor took %.1f s\n", mean,
              worst, truth.scheme.landmark_names[worst_k].c_str(), seconds);
  EXPECT_LE(mean, 2.0);
  EXPECT_LE(worst, 4.0);

  const std::vector<glm::vec3> po = Decoded(mine, 1), to = Decoded(amara, 1);
  for (const auto& [u, l] : truth.scheme.inner_lip_pairs) {
    const double rest = 1000.0 * glm::length(root.Back(p[u]) - root.Back(p[l]));
    const double open = 1000.0 * glm::length(root.Back(po[u]) - root.Back(po[l]));
    const double true_open = 1000.0 * glm::length(to[u] - to[l]);
    std::printf("inner lip %d/%d: rest %.3f mm, jawOpen=1 %.3f mm (amara's %.3f mm)\n", u, l, rest,
                open, true_open);
    EXPECT_LE(rest, 0.5) << truth.scheme.landmark_names[u];
    // Open: each anchor on its own lip, so the pair parts as amara's does.
    EXPECT_GE(open, 0.8 * true_open) << truth.scheme.landmark_names[u];
    EXPECT_GE(open, 5.0) << truth.scheme.landmark_names[u];
  }
}

// The bar: x100 and 20 degrees about a tilted axis.
TEST(AnchorBar, SimplifiedScaledRotatedAmaraGetsItsOwnAnchorsBack) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "gltfpack (Debian package gltfpack) is missing";
  CheckBar("anchor_bar", {{0.3f, 1.0f, 0.2f}, 20.0f, 100.0f, {0, 0, 0}}, true);
}

// Any orientation and unit: upside down and turned away (150 degrees), in
// decimetres, moved off the origin: the 48-start search finds it.
TEST(AnchorBar, AnyOrientationUnitAndOffset) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "gltfpack (Debian package gltfpack) is missing";
  CheckBar("anchor_any", {{1.0f, 0.2f, 0.5f}, 150.0f, 10.0f, {5, -3, 2}}, false);
}

// One line, no newline inside.
void ExpectOneLine(const std::string& m) { EXPECT_EQ(m.find('\n'), std::string::npos) << m; }

TEST(AnchorJob, AMeshWithoutTrianglesIsAnInputErrorAndWritesNothing) {
  const std::string dir = test::FreshTmpDir("anchor_empty");
  std::ofstream(dir + "/points.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  AnchorJobOptions o;
  o.avatar = dir + "/points.obj";
  o.out = dir + "/points.anchors.json";
  try {
    RunAnchorJob(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    EXPECT_NE(std::string(e.what()).find("points.obj"), std::string::npos) << e.what();
    ExpectOneLine(e.what());
  }
  EXPECT_FALSE(fs::exists(o.out));
  // The fit itself refuses a mesh without triangles, naming it.
  const std::vector<glm::vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<uint32_t> none, one = {0, 1, 2};
  try {
    FitAnchors({&pts, &one, "src"}, {}, {}, {&pts, &none, "empty-target"}, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()),
              "empty-target: 0 triangle indices: the mesh needs at least one triangle");
  }
}

TEST(AnchorJob, AnOutInAMissingFolderIsAnIoErrorBeforeAnyWork) {
  const std::string dir = test::FreshTmpDir("anchor_missing");
  AnchorJobOptions o;
  o.avatar = "amara";
  o.out = dir + "/no/such/folder/a.anchors.json";
  try {
    RunAnchorJob(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_EQ(std::string(e.what()),
              "--out " + o.out + ": folder " + dir + "/no/such/folder does not exist");
  }
  EXPECT_FALSE(fs::exists(dir + "/no"));
  // Through the binary: exit 4 (I/O), one line on stderr.
  const test::CliRun run = test::RunCli("anchor --avatar amara --out " + o.out);
  EXPECT_EQ(run.code, 4);
  EXPECT_EQ(run.err, "avatar-eval: error: --out " + o.out + ": folder " + dir +
                         "/no/such/folder does not exist\n");
  o.out = dir + "/a.anchors.json";
  o.overlay = dir + "/missing/a.png";
  try {
    RunAnchorJob(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    ExpectOneLine(e.what());
  }
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(AnchorFit, OptionsNameTheBrokenField) {
  AnchorFitOptions f;
  EXPECT_EQ(f.Validate(), "");
  f.trim = 0;
  EXPECT_EQ(f.Validate(), "AnchorFitOptions.trim = 0.000000: must be in (0, 1]");
}

// A pair that does not separate when the jaw opens is named, with its gap
// and the median; pairs that open, and a head without jawOpen, warn nothing.
TEST(AnchorJob, WarnsOfAnInnerLipPairThatDoesNotOpen) {
  AnchorJobResult r;
  r.source_metres_per_unit = 0.01;  // centimetre units
  r.lip_names = {"a_u/a_l", "b_u/b_l", "c_u/c_l", "d_u/d_l"};
  r.lip_rest = {0, 0, 0, 0};
  r.lip_open = {1.0, 1.2, 0.0, 1.1};  // cm
  const std::vector<std::string> w = LipPairWarnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("inner lip c_u/c_l: the anchors open only 0.000 mm at jawOpen = 1 (the "
                      "pairs' median: 11.000 mm)"),
            std::string::npos)
      << w[0];
  r.lip_open = {1.0, 1.2, 0.2, 1.1};
  EXPECT_TRUE(LipPairWarnings(r).empty());
  const double nan = std::nan("");
  r.lip_open = {nan, nan, nan, nan};
  EXPECT_TRUE(LipPairWarnings(r).empty());
}

}  // namespace
}  // namespace ae
