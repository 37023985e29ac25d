// Scoring an avatar that is not ours, end to end through the binary: amara
// re-written by gltfpack, stripped of every avatar_eval extra, its materials
// renamed (no lips/skin) and its morph targets named with _L/_R suffixes
// (tests/pipeline/strip_avatar_extras.py), anchored by a sidecar with vertex
// anchors. GT scored against itself with the oracle is exactly 0 / F1 1; a
// scheme without inner-lip pairs reports closure as not measured.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "tests/decoder/python_files.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kAmara = fs::path(AE_ASSET_DIR) / "avatars" / "amara";

// Per-vertex jawOpen displacement (zero for vertices it does not move).
std::vector<glm::vec3> JawOpenDelta(const Avatar& a) {
  std::vector<glm::vec3> d(a.positions.size(), glm::vec3(0));
  const int c = a.coefficient_index("jawOpen");
  if (c < 0) return d;
  const MorphTarget& t = a.targets[c];
  for (size_t k = 0; k < t.vertices.size(); ++k) d[t.vertices[k]] = t.d_position[k];
  return d;
}

// The sidecar for `head` with the ibug-68 (or `scheme_ref`) anchors of amara
// as vertex anchors: each anchor's vertex of amara matched to the head's
// vertex nearest in (rest position, jawOpen displacement), so the two
// coincident lip-seam vertices at rest go to the right lip.
json VertexSidecar(const Avatar& head, const std::string& scheme_ref) {
  Avatar amara = LoadAvatar((kAmara / "amara.gltf").string());
  AnchorOptions o;
  o.scheme = "ibug-68";
  const AvatarLandmarks lm = ResolveAvatarLandmarks((kAmara / "amara.gltf").string(), amara, o);
  const std::vector<glm::vec3> da = JawOpenDelta(amara), dh = JawOpenDelta(head);
  json j;
  j["schema"] = "avatar-eval/anchors";
  j["version"] = 1;
  j["scheme"] = scheme_ref;
  for (const LandmarkAnchor& a : lm.anchors) {
    int corner = 0;
    for (int k = 1; k < 3; ++k)
      if (a.barycentric[k] > a.barycentric[corner]) corner = k;
    const uint32_t v = amara.indices[3 * a.triangle + corner];
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_v = 0;
    for (uint32_t w = 0; w < head.positions.size(); ++w) {
      const glm::vec3 dp = head.positions[w] - amara.positions[v], dd = dh[w] - da[v];
      const double e = glm::dot(dp, dp) + glm::dot(dd, dd);
      if (e < best) {
        best = e;
        best_v = w;
      }
    }
    j["landmarks"].push_back({{"name", a.name}, {"vertex", best_v}});
  }
  return j;
}

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// DIR/head.gltf: amara written by gltfpack, then every avatar_eval extra
// stripped, materials renamed and morph targets renamed to _L/_R
// (strip_avatar_extras.py); its texture copied beside it.
void WritePackedStrippedHead(const std::string& dir) {
  ASSERT_EQ(std::system(("gltfpack -i " + (kAmara / "amara.gltf").string() + " -o " + dir +
                         "/packed.gltf >/dev/null 2>&1")
                            .c_str()),
            0);
  fs::copy_file(kAmara / "amara_albedo.png", fs::path(dir) / "amara_albedo.png");
  ASSERT_EQ(std::system(("/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                         "/tests/pipeline/strip_avatar_extras.py " + dir + "/packed.gltf " + dir +
                         "/head.gltf")
                            .c_str()),
            0);
}

json Results(const std::string& dir) {
  std::ifstream f(dir + "/results.json");
  return json::parse(f);
}

TEST(AnyAvatarCli, PackedStrippedAvatarWithASidecarScoresZeroAgainstItself) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "gltfpack (Debian package gltfpack) is missing";
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const std::string dir = test::FreshTmpDir("any_avatar");
  const fs::path d(dir);
  ASSERT_NO_FATAL_FAILURE(WritePackedStrippedHead(dir));
  const std::string head_path = dir + "/head.gltf";
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  const Avatar head = LoadAvatar(head_path, lo);
  ASSERT_TRUE(head.landmarks.empty());
  ASSERT_GE(head.coefficient_index("eyeBlink_L"), 0);
  for (const Material& m : head.materials) ASSERT_TRUE(m.name != "lips" && m.name != "skin");
  WriteText(d / "head.anchors.json", VertexSidecar(head, "ibug-68").dump(1));

  // GT by ARKit names (eyeBlinkLeft maps onto eyeBlink_L): the mouth shut,
  // opening and shutting again, with blinks.
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import numpy as np; t = np.arange(12); "
                         "w = np.stack([np.clip(np.sin(t / 11 * np.pi) * 1.4 - 0.4, 0, 1), "
                         "(t % 3) / 2.0, (t % 4) / 3.0]).T.astype(np.float32); "
                         "np.savez('" +
                         dir +
                         "/gt.npz', weights=w, names=np.array(['jawOpen', 'eyeBlinkLeft', "
                         "'eyeBlinkRight']))\"")
                            .c_str()),
            0);

  const std::string flags = " --detector oracle --bootstrap 0 --no-cache --threads 2";
  test::CliRun run =
      test::RunCli("score --avatar " + head_path + " --gt " + dir + "/gt.npz --pred " + dir +
                   "/gt.npz" + flags + " --out " + dir + "/r1");
  ASSERT_EQ(run.code, 0) << run.err;
  json r = Results(dir + "/r1");
  const json& s = r["settings"];
  EXPECT_EQ(s["scheme"], "ibug-68");
  EXPECT_EQ(s["landmark_anchors"], "sidecar");
  EXPECT_EQ(s["vertex_sets"], "anchors");
  EXPECT_EQ(s["lip_closure"], "measured");
  const json& m = r["pooled"]["metrics"];
  for (const char* region : {"eyebrows", "eyes", "nose", "mouth", "jaw", "all"}) {
    EXPECT_EQ(m[std::string(region) + ".mse_px2"]["value"], 0.0) << region;
  }
  EXPECT_EQ(m["lip_closure.f1"]["value"], 1.0);
  EXPECT_EQ(m["lip_closure.event_f1"]["value"], 1.0);
  // The inner-lip anchors sit on their own lips: shut at rest, open at jawOpen 1.
  const double closed = m["lip_closure.gt_closed_frames"]["value"];
  EXPECT_GE(closed, 2.0);
  EXPECT_LE(closed, 10.0);
  EXPECT_EQ(m["geometry.lve_max_mm"]["value"], 0.0);
  EXPECT_EQ(m["geometry.mve_mm"]["value"], 0.0);
  const json columns = r["sequences"][0]["gt_input"]["columns"];
  EXPECT_NE(columns.dump().find("[\"eyeBlink_L\",\"eyeBlinkLeft\"]"), std::string::npos)
      << columns.dump();

  // The same points under a scheme without inner-lip pairs (a path relative
  // to the sidecar, passed with --anchors): closure is not measured.
  json nolips =
      json::parse(test::ReadWholeFile(std::string(AE_ASSET_DIR) + "/schemes/ibug-68.json"));
  nolips["name"] = "ibug-68-nolips";
  nolips.erase("innerLipPairs");
  fs::create_directories(d / "mine");
  WriteText(d / "mine" / "nolips.json", nolips.dump());
  WriteText(d / "mine" / "nolips.anchors.json", VertexSidecar(head, "nolips.json").dump());
  run = test::RunCli("score --avatar " + head_path + " --anchors " + dir +
                     "/mine/nolips.anchors.json --gt " + dir + "/gt.npz --pred " + dir + "/gt.npz" +
                     flags + " --out " + dir + "/r2");
  ASSERT_EQ(run.code, 0) << run.err;
  r = Results(dir + "/r2");
  EXPECT_EQ(r["settings"]["landmark_anchors"], "anchors");
  EXPECT_EQ(r["settings"]["lip_closure"],
            "not measured: scheme ibug-68-nolips has no inner-lip pairs");
  EXPECT_EQ(r["pooled"]["metrics"]["all.mse_px2"]["value"], 0.0);
  for (const char* k : {"lip_closure.f1", "lip_closure.event_f1", "lip_closure.precision"})
    EXPECT_TRUE(r["pooled"]["metrics"][k]["value"].is_null())
        << k << " " << r["pooled"]["metrics"][k].dump();
  EXPECT_NE(run.out.find("lip closure: not measured (scheme ibug-68-nolips has no inner-lip "
                         "pairs"),
            std::string::npos)
      << run.out;
  EXPECT_EQ(run.out.find("F1 1"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("landmarks: scheme ibug-68-nolips, anchors from anchors " + dir +
                         "/mine/nolips.anchors.json; vertex sets from anchors"),
            std::string::npos)
      << run.out;
  // worst-frames re-reads the --anchors file the results name.
  run = test::RunCli("worst-frames --results " + dir + "/r2/results.json --n 2 --threads 2 --out " +
                     dir + "/worst.png");
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(fs::is_regular_file(d / "worst.png"));

  // Without the sidecar: one line saying what to pass.
  fs::remove(d / "head.anchors.json");
  run = test::RunCli("score --avatar " + head_path + " --gt " + dir + "/gt.npz --pred " + dir +
                     "/gt.npz" + flags);
  EXPECT_EQ(run.code, 4);
  EXPECT_EQ(run.err, "avatar-eval: error: " + head_path +
                         ": no landmark anchors: pass --anchors FILE or put head.anchors.json "
                         "beside it (see README \"Any avatar\")\n");
}

// Issue 12's end-to-end path for a new head with the image detector: a
// gltfpack-written head without extras and with _L/_R names gets anchors
// from `anchor`, a detector from `train-landmarks` (tiny settings: the test
// checks the path, not accuracy); the installed model is refused on it with
// the command that trains one, and the trained model scores GT against
// itself exactly 0 / F1 1.
TEST(AnyAvatarCli, NewHeadGetsAnchorsAndATrainedDetector) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "gltfpack (Debian package gltfpack) is missing";
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const std::string dir = test::FreshTmpDir("new_head");
  ASSERT_NO_FATAL_FAILURE(WritePackedStrippedHead(dir));
  const std::string head = dir + "/head.gltf";
  test::CliRun run =
      test::RunCli("anchor --avatar " + head + " --out " + dir + "/head.anchors.json");
  ASSERT_EQ(run.code, 0) << run.err;
  ASSERT_EQ(
      std::system(("/usr/bin/python3 -c \"import numpy as np; t = np.arange(12); "
                   "w = np.stack([np.clip(np.sin(t / 11 * np.pi) * 1.4 - 0.4, 0, 1), "
                   "(t % 3) / 2.0]).T.astype(np.float32); np.savez('" +
                   dir + "/gt.npz', weights=w, names=np.array(['jawOpen', 'eyeBlinkLeft']))\"")
                      .c_str()),
      0);
  const std::string gt = " --gt " + dir + "/gt.npz --pred " + dir + "/gt.npz";
  const std::string flags = " --detector image --bootstrap 0 --no-cache --threads 2";
  run = test::RunCli("score --avatar " + head + gt + flags);
  EXPECT_EQ(run.code, 3);
  EXPECT_NE(run.err.find("kazemi100.dat was trained for amara, kenji, lukas, not for " + head),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("avatar-eval train-landmarks --avatars " + head), std::string::npos)
      << run.err;

  run = test::RunCli("train-landmarks --avatars " + head +
                     " --frames-per-avatar 8 --trees 4 --cascades 2 --oversampling 2 "
                     "--shape-modes 4 --threads 2 --quiet --out " +
                     dir + "/head.dat");
  ASSERT_EQ(run.code, 0) << run.err;
  const json prov = json::parse(test::ReadWholeFile(dir + "/head.dat.json"));
  EXPECT_EQ(prov["scheme"], "avatar-eval-100");
  ASSERT_EQ(prov["avatars"].size(), 1u);
  EXPECT_EQ(prov["avatars"][0]["name"], head);

  run = test::RunCli("score --avatar " + head + gt + flags + " --landmark-model " + dir +
                     "/head.dat --out " + dir + "/r");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("trained for"), std::string::npos) << run.err;
  const json r = Results(dir + "/r");
  const json& m = r["pooled"]["metrics"];
  for (const char* region : {"eyebrows", "eyes", "nose", "mouth", "jaw", "all"})
    EXPECT_EQ(m[std::string(region) + ".mse_px2"]["value"], 0.0) << region;
  EXPECT_EQ(m["lip_closure.f1"]["value"], 1.0);
  EXPECT_EQ(r["settings"]["landmark_anchors"], "sidecar");
}

// The built-ins carry anchors for both shipped schemes: --scheme picks one;
// either scheme's inner lips are shut at rest and open at jawOpen = 1.
TEST(AnyAvatarCli, BuiltinsScoreWithEitherScheme) {
  if (!test::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing";
  const std::string dir = test::FreshTmpDir("any_avatar_builtin");
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import numpy as np; w = np.zeros((2, 52), "
                         "np.float32); w[1, 17] = 1; np.save('" +
                         dir + "/gt.npy', w); np.save('" + dir + "/rest.npy', 0 * w)\"")
                            .c_str()),
            0);
  for (const char* scheme : {"avatar-eval-100", "ibug-68"}) {
    const std::string out = dir + "/" + scheme;
    const test::CliRun run =
        test::RunCli("score --avatar amara --scheme " + std::string(scheme) + " --gt " + dir +
                     "/gt.npy --pred " + dir +
                     "/rest.npy --detector oracle --bootstrap 0 --no-cache --out " + out);
    ASSERT_EQ(run.code, 0) << run.err;
    const json r = Results(out);
    EXPECT_EQ(r["settings"]["scheme"], scheme);
    EXPECT_EQ(r["settings"]["landmark_anchors"],
              std::string(scheme) == "ibug-68" ? "sidecar" : "extras");
    EXPECT_EQ(r["settings"]["vertex_sets"], "materials");
    const json& m = r["pooled"]["metrics"];
    EXPECT_EQ(m["lip_closure.gt_closed_frames"]["value"], 1.0) << scheme;
    EXPECT_EQ(m["lip_closure.pred_closed_frames"]["value"], 2.0) << scheme;
    EXPECT_GT(m["mouth.mse_px2"]["value"].get<double>(), 100.0) << scheme;
  }
  // The shipped image model is for avatar-eval-100 (its provenance says so):
  // not a model for ibug-68, even when named.
  for (const std::string& named : {std::string(), " --landmark-model " + std::string(AE_ASSET_DIR) +
                                                      "/landmarks/kazemi100.dat"}) {
    const test::CliRun run =
        test::RunCli("score --avatar amara --scheme ibug-68 --gt " + dir + "/gt.npy --pred " + dir +
                     "/rest.npy --detector image --no-cache" + named);
    EXPECT_EQ(run.code, 3) << run.err;
    EXPECT_NE(run.err.find("kazemi100.dat: trained for scheme avatar-eval-100, the avatar's "
                           "landmarks are ibug-68"),
              std::string::npos)
        << run.err;
  }
}

}  // namespace
}  // namespace ae
