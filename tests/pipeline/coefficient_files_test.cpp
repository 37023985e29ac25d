// Coefficient files with names and rates through the binary: `info --coeffs`
// mappings both ways, `score` of the same motion as .npy, .npz, .json and a
// 60 fps Live Link Face CSV, the neutral render, and one-line errors (exit 3).
// The files are written by NumPy / Python (tests/decoder/write_coefficient_files.py).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/decoder/python_files.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::RunCli;

using test::ReadWholeFile;

// The built-in amara with `_L` / `_R` coefficient names (eyeBlinkLeft ->
// eyeBlink_L) in every mesh's targetNames; its texture basis (EXR parts named
// by coefficient) is dropped, the landmark scheme kept.
std::string UnderscoreAvatar() {
  const fs::path src = fs::path(AE_ASSET_DIR) / "avatars" / "amara";
  const fs::path dst = fs::path(ae::test::TmpRoot()) / "amara_lr";
  const fs::path gltf = dst / "amara_lr.gltf";
  if (fs::exists(gltf)) return gltf.string();
  fs::create_directories(dst);
  for (const char* f : {"amara.bin", "amara_albedo.png"})
    fs::copy_file(src / f, dst / f, fs::copy_options::overwrite_existing);
  json doc = json::parse(ReadWholeFile((src / "amara.gltf").string()));
  for (json& mesh : doc["meshes"])
    for (json& name : mesh["extras"]["targetNames"]) {
      std::string n = name.get<std::string>();
      if (n.size() > 4 && n.compare(n.size() - 4, 4, "Left") == 0)
        n = n.substr(0, n.size() - 4) + "_L";
      else if (n.size() > 5 && n.compare(n.size() - 5, 5, "Right") == 0)
        n = n.substr(0, n.size() - 5) + "_R";
      name = n;
    }
  json& extras = doc["extras"]["avatar_eval"];
  extras.erase("textureBasis");
  extras["landmarkScheme"] =
      (src / extras["landmarkScheme"].get<std::string>()).lexically_normal().string();
  const std::string tmp = gltf.string() + ".tmp";
  std::ofstream(tmp) << doc.dump();
  fs::rename(tmp, gltf);
  return gltf.string();
}

// `score` of `pred` against the motion's GT; returns results.json.
json Score(const std::string& dir, const std::string& avatar, const std::string& pred,
           const std::string& extra, const std::string& out) {
  const auto r = RunCli("score --detector oracle --no-ci --avatar " + avatar + " --gt " + dir +
                        "/gt.npy --pred " + pred + " --name m --cache " + dir + "/cache_" +
                        fs::path(avatar).stem().string() + " --out " + out + " " + extra);
  EXPECT_EQ(r.code, 0) << pred << "\n" << r.err;
  if (r.code != 0) return json::object();
  return json::parse(ReadWholeFile(out + "/results.json"));
}

// Largest |a - b| over the pooled metrics (both must have the same names).
double MaxMetricDifference(const json& a, const json& b, std::string* worst) {
  double d = 0;
  const json& ma = a["pooled"]["metrics"];
  const json& mb = b["pooled"]["metrics"];
  EXPECT_EQ(ma.size(), mb.size());
  for (auto it = ma.begin(); it != ma.end(); ++it) {
    const json& va = it.value()["value"];
    const json& vb = mb[it.key()]["value"];
    if (va.is_null() || vb.is_null()) {
      EXPECT_EQ(va.is_null(), vb.is_null()) << it.key();
      continue;
    }
    const double x = std::fabs(va.get<double>() - vb.get<double>());
    if (x > d) {
      d = x;
      *worst = it.key() + " " + va.dump() + " vs " + vb.dump();
    }
  }
  return d;
}

TEST(CoefficientFilesCli, RenderWithoutCoefficientsIsTheNeutralFace) {
  const std::string dir = test::FreshTmpDir("neutral");
  const auto a = RunCli("render --out " + dir + "/a");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto b = RunCli("render --set jawOpen=0 --out " + dir + "/b");
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string pa = ReadWholeFile(dir + "/a/frame_000000.png");
  EXPECT_GT(pa.size(), 1000u);
  EXPECT_EQ(pa, ReadWholeFile(dir + "/b/frame_000000.png"));
  const auto c = RunCli("render --set jawOpen=1 --out " + dir + "/c");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(pa, ReadWholeFile(dir + "/c/frame_000000.png"));  // the comparison can fail
}

TEST(CoefficientFilesCli, InfoPrintsTheMappingBothWays) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  const std::string lr = UnderscoreAvatar();
  // Live Link Face names onto `_L` / `_R` names.
  const auto a = RunCli("info --avatar " + lr + " --coeffs " + dir + "/pred60.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("format       csv, named columns"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("frame rate   60 Hz (from the timecodes)"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("mapping      52 of 52 coefficients"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("eyeBlink_L             <- name 0 'EyeBlinkLeft'"), std::string::npos)
      << a.out;
  EXPECT_NE(a.out.find("jaw_R                  <- name 15 'JawRight'"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("unknown      9 columns"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("\n  RightEyeRoll\n"), std::string::npos) << a.out;
  // `_L` / `_R` names onto the ARKit names of a built-in avatar.
  const auto b = RunCli("info --coeffs " + dir + "/pred_lr.json");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("frame rate   100 Hz (from the file)"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("eyeBlinkLeft           <- name 0 'eyeBlink_L'"), std::string::npos)
      << b.out;
  EXPECT_NE(b.out.find("unknown      0 columns"), std::string::npos) << b.out;
}

TEST(CoefficientFilesCli, SameMotionScoresAlikeInEveryFormat) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  const std::string out = test::FreshTmpDir("formats");
  const json npy = Score(dir, "amara", dir + "/pred.npy", "", out + "/npy");
  ASSERT_TRUE(npy.contains("pooled"));
  const json& metrics = npy["pooled"]["metrics"];
  EXPECT_GT(metrics["mouth.mse_px2"]["value"].get<double>(), 1.0);  // a real difference
  EXPECT_EQ(npy["pooled"]["frames"], 200);
  std::string worst;
  // .npz (names) and .json (names, exportFps 100) carry the .npy's floats: identical.
  for (const char* f : {"pred.npz", "pred.json"}) {
    const json r = Score(dir, "amara", dir + "/" + f, "", out + "/" + f);
    ASSERT_TRUE(r.contains("pooled")) << f;
    EXPECT_EQ(r["pooled"], npy["pooled"]) << f;
  }
  // The 60 fps CSV (8-decimal values, head/eye rotations ignored) resampled to
  // the GT's 100 Hz: the same up to float rounding (the motion is linear
  // between knots every 50 ms, which both grids contain).
  const json csv = Score(dir, "amara", dir + "/pred60.csv", "--ignore-unknown", out + "/csv");
  ASSERT_TRUE(csv.contains("pooled"));
  const double d = MaxMetricDifference(npy, csv, &worst);
  std::printf("60 fps CSV vs 100 Hz .npy: max |difference| over pooled metrics %.3g (%s)\n", d,
              worst.c_str());
  EXPECT_LT(d, 1e-3) << worst;
  const json& in = csv["sequences"][0]["pred_input"];
  EXPECT_EQ(in["format"], "csv");
  EXPECT_EQ(in["fps"], 60.0);
  EXPECT_EQ(in["fps_from"], "file");
  EXPECT_EQ(in["resampling"], "linear");
  EXPECT_EQ(in["mapping"], "names");
  EXPECT_EQ(in["ignored"].size(), 9u);
  EXPECT_EQ(in["missing"].size(), 0u);
  ASSERT_EQ(in["columns"].size(), 52u);
  EXPECT_EQ(in["columns"][16], json::array({"jawRight", "JawRight"}));
  EXPECT_EQ(csv["settings"]["fps"], 100.0);
  EXPECT_EQ(csv["sequences"][0]["gt_input"]["resampling"], "none");
  // `merge` reads and writes the record back unchanged.
  const auto m = RunCli("merge --out " + out + "/merged " + out + "/csv/results.json");
  ASSERT_EQ(m.code, 0) << m.err;
  const json merged = json::parse(ReadWholeFile(out + "/merged/results.json"));
  EXPECT_EQ(merged["sequences"][0]["pred_input"], in);
  EXPECT_EQ(merged["pooled"], csv["pooled"]);
  // The same 60 fps motion as a positional .npy with --pred-fps 60.
  const json npy60 = Score(dir, "amara", dir + "/pred60.npy", "--pred-fps 60", out + "/npy60");
  ASSERT_TRUE(npy60.contains("pooled"));
  const double d60 = MaxMetricDifference(npy, npy60, &worst);
  std::printf("60 Hz .npy vs 100 Hz .npy: max |difference| %.3g (%s)\n", d60, worst.c_str());
  EXPECT_LT(d60, 1e-3) << worst;
  EXPECT_EQ(npy60["sequences"][0]["pred_input"]["fps_from"], "option");
  // Scored at 50 Hz instead: both resampled, 100 frames.
  const json at50 = Score(dir, "amara", dir + "/pred.npy", "--score-fps 50", out + "/s50");
  ASSERT_TRUE(at50.contains("pooled"));
  EXPECT_EQ(at50["pooled"]["frames"], 100);
  EXPECT_EQ(at50["settings"]["fps"], 50.0);
  EXPECT_EQ(at50["sequences"][0]["gt_input"]["resampling"], "linear");
}

TEST(CoefficientFilesCli, NamesMapBothWaysWhenScoring) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  const std::string out = test::FreshTmpDir("lr");
  const std::string lr = UnderscoreAvatar();
  // ARKit names (JSON) onto the `_L` / `_R` avatar = positional .npy on it.
  const json npy = Score(dir, lr, dir + "/pred.npy", "", out + "/npy");
  const json named = Score(dir, lr, dir + "/pred.json", "", out + "/json");
  ASSERT_TRUE(npy.contains("pooled") && named.contains("pooled"));
  EXPECT_EQ(named["pooled"], npy["pooled"]);
  // `_L` / `_R` names onto the ARKit avatar = the same scores on amara.
  const json amara = Score(dir, "amara", dir + "/pred.npy", "", out + "/amara_npy");
  const json amara_lr = Score(dir, "amara", dir + "/pred_lr.json", "", out + "/amara_lr");
  ASSERT_TRUE(amara.contains("pooled") && amara_lr.contains("pooled"));
  EXPECT_EQ(amara_lr["pooled"], amara["pooled"]);
  EXPECT_EQ(amara_lr["pooled"], npy["pooled"]);  // same mesh, oracle landmarks
}

TEST(CoefficientFilesCli, BadFilesAreOneLineInputErrors) {
  AE_NEED_PYTHON_FILES(motion, "motion");
  AE_NEED_PYTHON_FILES(dir, "basic");
  const std::string out = test::FreshTmpDir("bad");
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"--coeffs " + motion + "/pred60.csv", "pred60.csv: 9 columns that avatar "},
      {"--coeffs " + motion + "/pred60.csv", "HeadYaw, HeadPitch, HeadRoll, LeftEyeYaw"},
      {"--coeffs " + motion + "/pred60.csv", "(pass --ignore-unknown to ignore them)"},
      {"--ignore-unknown --coeffs " + dir + "/duplicate.csv",
       "name 17 'EyeBlink_L' duplicates name 0 'EyeBlinkLeft'"},
      {"--ignore-unknown --coeffs " + dir + "/nan.csv",
       "nan.csv: row 6 (frame 4), column 20 'JawOpen': value nan is not finite"},
      {"--ignore-unknown --coeffs " + dir + "/ragged.csv",
       "ragged.csv: row 5 (frame 3): 61 fields, but the header has 63 (ragged row)"},
      {"--ignore-unknown --coeffs " + dir + "/nonmonotonic.csv",
       "nonmonotonic.csv: row 8 (frame 6), column 'Timecode': timecode '10:20:30:55.000' is "
       "not after the previous row's '10:20:30:56.000' (non-monotonic time)"},
      {"--ignore-unknown --coeffs " + dir + "/gap.csv", "(a gap: dropped frames)"},
      {"--ignore-unknown --coeffs " + dir + "/text.csv", "'0.5x' is not a number"},
  };
  for (const Case& c : cases) {
    const auto r = RunCli("render " + c.args + " --out " + out + "/r");
    EXPECT_EQ(r.code, 3) << c.args << "\n" << r.err;
    EXPECT_EQ(test::CountLines(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(out + "/r"));
  // The same through `score`: exit 3 before anything renders.
  const auto s = RunCli("score --detector oracle --gt " + motion + "/gt.npy --pred " + dir +
                        "/nan.csv --ignore-unknown --no-cache --out " + out + "/s");
  EXPECT_EQ(s.code, 3) << s.err;
  EXPECT_EQ(test::CountLines(s.err), 1) << s.err;
  EXPECT_FALSE(fs::exists(out + "/s"));
  // Usage errors: a bad format name, a bad rate.
  const auto f = RunCli("render --coeffs " + dir + "/ref.npy --coeffs-format xml --out " + out);
  EXPECT_EQ(f.code, 2) << f.err;
  EXPECT_NE(f.err.find("format 'xml'"), std::string::npos) << f.err;
  const auto g = RunCli("score --gt " + motion + "/gt.npy --pred " + motion +
                        "/pred.npy --score-fps -5 --no-cache");
  EXPECT_EQ(g.code, 2) << g.err;
  EXPECT_NE(g.err.find("--score-fps = -5"), std::string::npos) << g.err;
}

TEST(CoefficientFilesCli, MissingNamesAreZeroWithAWarning) {
  AE_NEED_PYTHON_FILES(dir, "basic");
  const std::string out = test::FreshTmpDir("missing");
  // 4 named columns (eyeBlink_L, mouthSmile_R, ...): 48 coefficients missing.
  const auto r = RunCli("render --coeffs " + dir + "/a2f.json --frames 0:1 --out " + out + "/r");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + dir +
                       "/a2f.json: 48 avatar coefficients not in the file are 0 (eyeLookDownLeft"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(out + "/r/frame_000000.png"));
}

}  // namespace
}  // namespace ae
