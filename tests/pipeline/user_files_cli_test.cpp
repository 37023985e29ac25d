// Users' own coefficient files through every command that reads them, via
// the binary: `landmarks` and `video` with the format, rate and
// --ignore-unknown flags of `score`; the CSV timecode rate recorded in
// results.json and used again by `worst-frames`; and a batch manifest with a
// 60 fps Live Link Face CSV prediction and an .npz GT, planned and scored
// with Makefile.eval. The files are written by NumPy / Python
// (tests/decoder/write_coefficient_files.py).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "pipeline/scoring/score_items.h"
#include "tests/decoder/python_files.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::RunCli;

using test::ReadWholeFile;

void Copy(const std::string& from, const std::string& to) {
  fs::create_directories(fs::path(to).parent_path());
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

// How `plan` names a file: relative to the working folder when under it.
std::string Named(const std::string& p) {
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path rel = abs.lexically_relative(fs::current_path());
  if (!rel.empty() && *rel.begin() != "..") return rel.string();
  return abs.string();
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(UserFilesCli, LandmarksTakeTheFlagsOfScore) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  AE_NEED_PYTHON_FILES(basic, "basic");
  const std::string out = test::FreshTmpDir("user_landmarks");
  const std::string base = "landmarks --detector oracle --frames 0:3 --out " + out;
  // Head and eye rotations: listed once, an error without --ignore-unknown.
  auto r = RunCli(base + "/csv --coeffs " + dir + "/pred60.csv");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, "pred60.csv: 9 columns that avatar ")) << r.err;
  EXPECT_TRUE(Has(r.err, "(pass --ignore-unknown to ignore them)")) << r.err;
  EXPECT_FALSE(fs::exists(out + "/csv.npy"));
  r = RunCli(base + "/csv --coeffs " + dir + "/pred60.csv --ignore-unknown");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, "warning: " + dir + "/pred60.csv: ignored 9 columns the avatar lacks"))
      << r.err;
  EXPECT_TRUE(fs::exists(out + "/csv.npy"));
  // Named JSON (the .npy's floats) gives the .npy's landmarks, byte for byte.
  r = RunCli(base + "/npy --coeffs " + dir + "/pred.npy");
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunCli(base + "/json --coeffs " + dir + "/pred.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string npy = ReadWholeFile(out + "/npy.npy");
  EXPECT_GT(npy.size(), 128u);
  EXPECT_EQ(ReadWholeFile(out + "/json.npy"), npy);
  EXPECT_NE(ReadWholeFile(out + "/csv.npy"), npy);  // another motion: the comparison can fail
  // --coeffs-format for a file without its extension.
  Copy(dir + "/pred.json", out + "/pred.txt");
  r = RunCli(base + "/txt --coeffs " + out + "/pred.txt");
  EXPECT_EQ(r.code, 2) << r.err;
  r = RunCli(base + "/txt --coeffs " + out + "/pred.txt --coeffs-format json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadWholeFile(out + "/txt.npy"), npy);
  // --timecode-fps for a CSV too short to infer its timecode rate.
  r = RunCli(base + "/short --coeffs " + basic + "/short.csv --ignore-unknown");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Has(r.err, "--timecode-fps")) << r.err;
  r = RunCli(base + "/short --coeffs " + basic + "/short.csv --ignore-unknown --timecode-fps 60");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(UserFilesCli, VideoReadsEveryFormatAtItsOwnRate) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  const std::string out = test::FreshTmpDir("user_video");
  const std::string base = "video --detector oracle --scale 0.25 --fps-out 10 ";
  // GT: the 60 fps CSV (its own rate); prediction: the 100 Hz .npy at
  // --fps-in, resampled to 60 Hz. 60 input frames are 1 s: 10 video frames.
  auto r = RunCli(base + "--gt " + dir + "/pred60.csv --pred " + dir +
                  "/pred.npy --frames 0:60 --out " + out + "/a.mp4");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, "pred60.csv: 9 columns that avatar ")) << r.err;
  EXPECT_FALSE(fs::exists(out + "/a.mp4"));
  r = RunCli(base + "--gt " + dir + "/pred60.csv --pred " + dir +
             "/pred.npy --frames 0:60 --ignore-unknown --out " + out + "/a.mp4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, ", 10 frames, 1.00 s")) << r.err;
  EXPECT_TRUE(Has(r.err, "warning: " + dir + "/pred60.csv: ignored 9 columns")) << r.err;
  // A .npy keeps --fps-in as its rate: 100 Hz, 60 frames = 6 video frames.
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir + "/pred.npy --frames 0:60 --out " +
             out + "/b.mp4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, ", 6 frames, 0.60 s")) << r.err;
  // --pred-fps: the 60 Hz positional .npy put on the GT's 100 Hz.
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir + "/pred60.npy --frames 0:60 --out " +
             out + "/c.mp4");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Has(r.err, "120 frames, but the GT")) << r.err;
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir +
             "/pred60.npy --pred-fps 60 --frames 0:60 --out " + out + "/c.mp4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, ", 6 frames, 0.60 s")) << r.err;
  // One rate per prediction.
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir + "/pred.npy --pred " + dir +
             "/pred60.npy --pred-fps 100 --pred-fps 60 --frames 0:60 --out " + out + "/p.mp4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, ", 6 frames, 0.60 s")) << r.err;
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir + "/pred.npy --pred " + dir +
             "/pred60.npy --pred-fps 100 --pred-fps 60 --pred-fps 60 --out " + out + "/q.mp4");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--pred-fps: 3 rates for 2 predictions")) << r.err;
  // --score-fps puts every input on 50 Hz: 60 frames there are 1.2 s.
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir +
             "/pred.json --score-fps 50 --frames 0:60 --out " + out + "/d.mp4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.err, ", 12 frames, 1.20 s")) << r.err;
  r = RunCli(base + "--gt " + dir + "/gt.npy --pred " + dir + "/pred.npy --gt-fps -1 --out " + out +
             "/e.mp4");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--gt-fps = -1")) << r.err;
}

TEST(UserFilesCli, WorstFramesRereadsACsvWithItsRecordedTimecodeRate) {
  AE_NEED_PYTHON_FILES(basic, "basic");
  const std::string out = test::FreshTmpDir("user_worst");
  // 10 rows whose timecode frame never wraps: the rate must be given.
  const std::string csv = basic + "/short.csv";
  auto r = RunCli("score --detector oracle --no-ci --no-cache --ignore-unknown --gt " + csv +
                  " --pred " + csv + " --timecode-fps 60 --out " + out + "/s");
  ASSERT_EQ(r.code, 0) << r.err;
  const json doc = json::parse(ReadWholeFile(out + "/s/results.json"));
  const json& gt_input = doc["sequences"][0]["gt_input"];
  EXPECT_EQ(gt_input["timecode_fps"], 60.0) << gt_input.dump();
  EXPECT_EQ(doc["sequences"][0]["pred_input"]["timecode_fps"], 60.0);
  EXPECT_EQ(gt_input["fps"], 60.0);
  r = RunCli("worst-frames --results " + out + "/s/results.json --n 2 --scale 0.25 --out " + out +
             "/w.png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out + "/w.png"));
  EXPECT_EQ(test::CountLines(r.out), 2) << r.out;

  // Results written before the field existed still read (merge); worst-frames then
  // infers the rate again, which this file cannot give.
  json old = doc;
  for (const char* k : {"gt_input", "pred_input"}) old["sequences"][0][k].erase("timecode_fps");
  fs::create_directories(out + "/old");
  for (const auto& e : fs::directory_iterator(out + "/s"))
    fs::copy_file(e.path(), out + "/old/" + e.path().filename().string());
  std::ofstream(out + "/old/results.json", std::ios::trunc) << old.dump(2);
  r = RunCli("merge --out " + out + "/merged " + out + "/old/results.json");
  EXPECT_EQ(r.code, 0) << r.err;
  r = RunCli("worst-frames --results " + out + "/old/results.json --n 2 --out " + out + "/o.png");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Has(r.err, "short.csv")) << r.err;
  EXPECT_TRUE(Has(r.err, "--timecode-fps")) << r.err;
  // Not a rate: a one-line error naming the field.
  old["sequences"][0]["gt_input"]["timecode_fps"] = -3;
  std::ofstream(out + "/old/results.json", std::ios::trunc) << old.dump(2);
  r = RunCli("merge --out " + out + "/merged2 " + out + "/old/results.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Has(r.err, "gt_input.timecode_fps = -3")) << r.err;
}

// A manifest in `dir`: sequence "m" (GT `gt`, "fps": 100) and one model
// "phone" whose predictions are in dir/pred (with `model_extra` fields).
std::string WriteManifest(const std::string& dir, const std::string& gt,
                          const std::string& model_extra = "") {
  const std::string path = dir + "/m.json";
  std::ofstream(path) << R"({"schema": "avatar-eval/manifest", "version": 1,
    "sequences": [{"id": "m", "avatar": "amara", "gt": ")"
                      << gt << R"(", "fps": 100}],
    "models": [{"name": "phone", "predictions": "pred")"
                      << model_extra << "}]}";
  return path;
}

TEST(UserFilesCli, PlanPassesTheTimecodeRateOn) {
  AE_NEED_PYTHON_FILES(basic, "basic");
  const std::string out = test::FreshTmpDir("user_plan_timecode");
  // 10 rows whose timecode frame never wraps: the rate must be given.
  Copy(basic + "/short.csv", out + "/gt/m.csv");
  Copy(basic + "/short.csv", out + "/pred/m.csv");
  const std::string manifest = WriteManifest(out, "gt/m.csv");
  auto r = RunCli("plan --manifest " + manifest + " --out " + out + "/plan.mk");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(Has(r.err, "--timecode-fps")) << r.err;
  EXPECT_FALSE(fs::exists(out + "/plan.mk"));
  r = RunCli("plan --manifest " + manifest + " --timecode-fps 60 --out " + out + "/plan.mk");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string mk = ReadWholeFile(out + "/plan.mk");
  EXPECT_TRUE(Has(mk,
                  " --skip-fresh --newer-than $(SETTINGS) --batch-progress $(EVAL)/batches "
                  "--timecode-fps 60 $(SCORE_FLAGS)\n"))
      << mk;
  // 10 frames at the GT's own 60 Hz (not the manifest's 100).
  const std::vector<ScoreItem> items = ReadScoreItems(out + "/batches/avatar-0.items.json");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].frames, "0:10");
  EXPECT_EQ(items[0].name, "phone");
  EXPECT_EQ(items[0].gt, Named(out + "/gt/m.csv"));
  EXPECT_EQ(items[0].fps, 100);
  EXPECT_TRUE(Has(mk, " --fps-in 100 --timecode-fps 60 $(VIDEO_FLAGS) ")) << mk;
  r = RunCli("plan --manifest " + manifest + " --timecode-fps -2 --out " + out + "/plan.mk");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--timecode-fps = -2")) << r.err;
}

TEST(UserFilesCli, ManifestWithACsvPredictionAndAnNpzGtPlansAndScores) {
  AE_NEED_PYTHON_FILES(dir, "motion");
  const std::string out = test::FreshTmpDir("user_manifest");
  // The GT: the .npz NumPy wrote (names, no rate: the manifest's 100 Hz);
  // the prediction: the same motion from the 60 fps Live Link Face CSV.
  Copy(dir + "/pred.npz", out + "/gt/m.npz");
  Copy(dir + "/pred60.csv", out + "/pred/m.csv");
  const std::string manifest = WriteManifest(out, "gt/m.npz");
  auto r = RunCli("plan --manifest " + manifest + " --frames 0:20 --out " + out + "/plan.mk");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string mk = ReadWholeFile(out + "/plan.mk");
  std::vector<ScoreItem> items = ReadScoreItems(out + "/batches/avatar-0.items.json");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].gt, Named(out + "/gt/m.npz"));
  EXPECT_EQ(items[0].pred, Named(out + "/pred/m.csv"));
  EXPECT_EQ(items[0].frames, "0:20");
  EXPECT_EQ(items[0].subject, "amara");
  EXPECT_EQ(items[0].fps, 100);
  EXPECT_EQ(items[0].pred_fps, 0);
  EXPECT_TRUE(Has(mk, "$(EVAL)/shards/phone/m.0-20/results.json: " + Named(out + "/gt/m.npz") +
                          " " + Named(out + "/pred/m.csv") + " $(SETTINGS)\n"))
      << mk;

  // Make runs the plan: GT cache, score, merge, tables.
  const std::string make = "make -s -C " + out + " -f " + std::string(AE_SOURCE_DIR) +
                           "/Makefile.eval CLI=" + AE_CLI + " MANIFEST=" + manifest +
                           " EVAL=" + out + "/eval DETECTOR=oracle FRAMES=0:20 THREADS=2 " +
                           "EXTRA='--no-ci --ignore-unknown' " + out +
                           "/eval/models/phone/results.json > " + out + "/make.log 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0) << ReadWholeFile(out + "/make.log");
  const json res = json::parse(ReadWholeFile(out + "/eval/models/phone/results.json"));
  EXPECT_EQ(res["pooled"]["frames"], 20);
  const json& src = res["sequences"][0];
  EXPECT_EQ(src["gt_input"]["format"], "npz");
  EXPECT_EQ(src["gt_input"]["fps"], 100.0);
  EXPECT_EQ(src["gt_input"]["fps_from"], "option");
  EXPECT_EQ(src["pred_input"]["format"], "csv");
  EXPECT_EQ(src["pred_input"]["fps"], 60.0);
  EXPECT_EQ(src["pred_input"]["resampling"], "linear");
  EXPECT_EQ(src["pred_input"]["ignored"].size(), 9u);
  // The same motion: the error is float rounding of the CSV's 8 decimals.
  EXPECT_LT(res["pooled"]["metrics"]["mouth.mse_px2"]["value"].get<double>(), 1e-3);

  // A 60 Hz positional .npy needs the model's rate: 120 frames at 100 Hz
  // are not the GT's 200.
  fs::remove(out + "/pred/m.csv");
  Copy(dir + "/pred60.npy", out + "/pred/m.npy");
  r = RunCli("plan --manifest " + manifest + " --out " + out + "/plan2.mk");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, Named(out + "/pred/m.npy") + ": 120 frames, but the GT " +
                             Named(out + "/gt/m.npz") + " has 200"))
      << r.err;
  const std::string manifest60 = WriteManifest(out, "gt/m.npz", R"(, "fps": 60)");
  r = RunCli("plan --manifest " + manifest60 + " --out " + out + "/plan2.mk");
  ASSERT_EQ(r.code, 0) << r.err;
  items = ReadScoreItems(out + "/batches/avatar-0.items.json");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].pred, Named(out + "/pred/m.npy"));
  EXPECT_EQ(items[0].frames, "0:200");
  EXPECT_EQ(items[0].pred_fps, 60);
  EXPECT_TRUE(Has(ReadWholeFile(out + "/plan2.mk"), "--label phone --pred-fps 60)"));

  // Two candidates for one sequence: an error naming both.
  Copy(dir + "/pred.json", out + "/pred/m.json");
  r = RunCli("plan --manifest " + manifest60 + " --out " + out + "/plan3.mk");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, out + "/pred/m.npy and " + out + "/pred/m.json both exist")) << r.err;
  EXPECT_FALSE(fs::exists(out + "/plan3.mk"));
  // None: missing, naming the extensions looked for.
  fs::remove(out + "/pred/m.json");
  fs::remove(out + "/pred/m.npy");
  r = RunCli("plan --manifest " + manifest60 + " --out " + out + "/plan3.mk");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(Has(r.err, Named(out + "/pred/m.npy") + ": missing (nor m.npz, .csv or .json)"))
      << r.err;
}

}  // namespace
}  // namespace ae
