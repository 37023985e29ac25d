// `avatar-eval check` refuses to compare files that describe different
// evaluations (issue 17): each category of test data and instrument on the
// committed demo baseline, --allow, provenance, folders of models, and the
// Markdown and JSON verdicts. The last cases score real runs through the CLI
// (another window, GT, avatar version and landmark model).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "pipeline/reports/check/check_job.h"
#include "pipeline/reports/check/verdict.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace ae {
namespace {

const std::string kBaselineDir = std::string(AE_TEST_DATA_DIR) + "/baseline";

Json Load(const std::string& path) { return Json::parse(test::ReadWholeFile(path)); }

Json Demo(const std::string& model = "delay_40ms") {
  return Load(kBaselineDir + "/" + model + ".json");
}

CheckResult Compare(const Json& base, const Json& now, const std::set<std::string>& allow = {}) {
  return CompareMetricsFiles(ParseMetricsFile(base.dump(), "base.json"),
                             ParseMetricsFile(now.dump(), "new.json"), {}, allow);
}

void Save(const std::string& path, const Json& j) { std::ofstream(path) << j.dump(2) << "\n"; }

struct Case {
  const char* category;
  std::function<void(Json&)> change;
};

// One change per category, as another run would make it.
std::vector<Case> Cases() {
  return {
      {"sequences", [](Json& j) { j["sequences"].erase(j["sequences"].begin() + 2); }},
      {"frames",
       [](Json& j) {
         j["sequences"][0]["frames"] = {600, 900};
       }},
      {"gt-hash", [](Json& j) { j["sequences"][1]["gt_hash"] = "0123456789abcdef"; }},
      {"gt-input", [](Json& j) { j["sequences"][1]["gt_input"]["mapping"] = "names"; }},
      {"avatar-hash", [](Json& j) { j["sequences"][3]["avatar_hash"] = "fedcba9876543210"; }},
      {"detector", [](Json& j) { j["settings"]["detector_id"] = "haar+kazemi"; }},
      {"model-hash", [](Json& j) { j["settings"]["landmark_model_hash"] = "0000000000000000"; }},
      {"scheme", [](Json& j) { j["settings"]["scheme"] = "ibug-68"; }},
      {"render", [](Json& j) { j["settings"]["spp"] = 4; }},
      {"fps", [](Json& j) { j["settings"]["fps"] = 30.0; }},
      {"bootstrap", [](Json& j) { j["settings"]["bootstrap"]["seed"] = 7; }},
      {"scoring", [](Json& j) { j["settings"]["closure_threshold_px"] = 1.5; }},
  };
}

TEST(CheckComparability, TheDemoBaselineAgainstItselfIsComparable) {
  const CheckResult r = Compare(Demo(), Demo());
  EXPECT_EQ(r.incomparable, "");
  EXPECT_TRUE(r.differences.empty());
  EXPECT_TRUE(r.provenance.empty());
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(r.unchanged, static_cast<int>(r.metrics.size()));
}

TEST(CheckComparability, EachCategoryIsNamedAndOnlyItsAllowLetsItThrough) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.category);
    Json now = Demo();
    c.change(now);
    const CheckResult r = Compare(Demo(), now);
    ASSERT_FALSE(r.differences.empty());
    for (const FactDifference& d : r.differences) EXPECT_EQ(d.category, c.category);
    EXPECT_EQ(r.incomparable.rfind(std::string("differs in ") + c.category, 0), 0u)
        << r.incomparable;
    EXPECT_TRUE(r.metrics.empty());
    EXPECT_FALSE(r.regression);
    const std::string report = FormatCheckReport(r, "base.json", "new.json");
    EXPECT_NE(report.find("check: INCOMPARABLE: differs in " + std::string(c.category)),
              std::string::npos)
        << report;

    // Another category allowed: still refused.
    const std::string other = std::string(c.category) == "frames" ? "render" : "frames";
    EXPECT_NE(Compare(Demo(), now, {other}).incomparable, "");

    const CheckResult allowed = Compare(Demo(), now, {c.category});
    EXPECT_EQ(allowed.incomparable, "");
    EXPECT_FALSE(allowed.metrics.empty());
    for (const FactDifference& d : allowed.differences) EXPECT_TRUE(d.allowed);
    const std::string text = FormatCheckReport(allowed, "base.json", "new.json");
    const std::string head = text.substr(text.find('\n', text.find("results:")) + 1);
    EXPECT_EQ(head.rfind(std::string("ALLOWED DIFFERENCES (--allow ") + c.category + ")", 0), 0u)
        << text;
  }
}

TEST(CheckComparability, ThePredictionIsWhatIsTestedAndNeverRefused) {
  Json now = Demo();
  for (Json& s : now["sequences"]) {
    s["pred"] = "elsewhere/other_model.npy";
    s["pred_hash"] = "0123456789abcdef";
    s["pred_input"]["format"] = "csv";
    s["command"] = "avatar-eval score --pred elsewhere/other_model.npy";
  }
  now["model"] = "other_model";
  const CheckResult r = Compare(Demo(), now);
  EXPECT_EQ(r.incomparable, "");
  EXPECT_TRUE(r.differences.empty());
  EXPECT_TRUE(r.provenance.empty());  // commands are listed only by --changes
}

TEST(CheckComparability, ProvenanceIsReportedNotRefused) {
  Json now = Demo();
  now["tool"]["commit"] = "0000000000000000000000000000000000000000";
  now["settings"]["embree_isa"] = "avx2";
  const CheckResult r = Compare(Demo(), now);
  EXPECT_EQ(r.incomparable, "");
  ASSERT_EQ(r.provenance.size(), 2u);
  EXPECT_EQ(r.provenance[0].field, "tool.commit");
  EXPECT_EQ(r.provenance[1].field, "settings.embree_isa");
  const std::string report = FormatCheckReport(r, "base.json", "new.json");
  EXPECT_NE(report.find("provenance changed (not compared):"), std::string::npos) << report;
  EXPECT_NE(report.find("check: PASS"), std::string::npos) << report;
}

TEST(CheckComparability, AFactRecordedInOneFileOnlyDiffers) {
  Json old = Demo();
  for (Json& s : old["sequences"]) s.erase("avatar_hash");  // a file from before it was recorded
  CheckResult r = Compare(old, Demo());
  ASSERT_EQ(r.differences.size(), old["sequences"].size());
  EXPECT_EQ(r.differences[0].baseline, "(not recorded)");
  EXPECT_EQ(r.incomparable, "differs in avatar-hash (6 sequences)");
  r = Compare(old, old);  // recorded in neither: agrees
  EXPECT_EQ(r.incomparable, "");
  // Documented defaults: absent regions are the paper's five.
  Json explicit_regions = Demo();
  explicit_regions["settings"]["regions"] = {"eyebrows", "eyes", "nose", "mouth", "jaw"};
  EXPECT_EQ(Compare(Demo(), explicit_regions).incomparable, "");
}

TEST(CheckComparability, UnknownAllowNamesAreUsageErrors) {
  CheckOptions o;
  o.baseline = "a.json";
  o.results = "b.json";
  o.allow = {"frames", "gt"};
  EXPECT_EQ(
      o.Validate().rfind("--allow = gt: unknown (expected one of models, sequences, frames", 0), 0u)
      << o.Validate();
  test::CliRun r = test::RunCli("check --baseline " + kBaselineDir + "/copy.json --results " +
                                kBaselineDir + "/copy.json --allow frames,bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--allow = bogus: unknown"), std::string::npos) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
}

// A results folder as Makefile.eval writes it: models/<m>/results.json.
std::string ResultsFolder(const std::string& dir, const std::vector<std::string>& models,
                          const std::function<void(const std::string&, Json&)>& change) {
  for (const std::string& m : models) {
    fs::create_directories(dir + "/" + m);
    Json j = Demo(m);
    change(m, j);
    Save(dir + "/" + m + "/results.json", j);
  }
  return dir;
}

std::vector<std::string> DemoModels() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kBaselineDir))
    if (e.path().extension() == ".json" && e.path().stem() != "tolerances")
      out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CheckFolders, EveryModelOfTheBaselineAgainstItsResults) {
  const std::string dir = test::FreshTmpDir("check_folders");
  const std::vector<std::string> models = DemoModels();
  ASSERT_EQ(models.size(), 12u);
  ResultsFolder(dir + "/same", models, [](const std::string&, Json&) {});
  CheckOptions o;
  o.baseline = kBaselineDir;  // holds tolerances.json and README.md too: skipped
  o.results = dir + "/same";
  o.markdown = dir + "/summary.md";
  o.json = dir + "/verdict.json";
  o.junit = dir + "/junit.xml";
  CheckRun run = RunCheck(o);
  EXPECT_FALSE(run.incomparable);
  EXPECT_FALSE(run.regression);
  EXPECT_EQ(run.models.size(), 12u);
  EXPECT_NE(run.report.find("check: PASS: 12 models: 12 pass, 0 regressed, 0 incomparable"),
            std::string::npos);
  const Json verdict = Load(o.json);
  EXPECT_EQ(verdict["schema"], "avatar-eval/check-verdict");
  EXPECT_EQ(verdict["verdict"], "pass");
  EXPECT_EQ(verdict["exit_code"], 0);
  EXPECT_EQ(verdict["models"].size(), 12u);
  EXPECT_NE(test::ReadWholeFile(o.markdown).find("## ✅ avatar-eval check: PASS"),
            std::string::npos);
  const std::string xml = test::ReadWholeFile(o.junit);
  EXPECT_NE(xml.find("<testsuite name=\"check noise_0.10\""), std::string::npos);
  EXPECT_NE(xml.find("failures=\"0\""), std::string::npos);

  // A model without results is another evaluation; a model without a
  // baseline is listed and not judged.
  ResultsFolder(dir + "/fewer", {"copy", "delay_40ms"}, [](const std::string&, Json&) {});
  ResultsFolder(dir + "/fewer", {"smooth_s2"},
                [](const std::string&, Json& j) { j["model"] = "brand_new"; });
  fs::rename(dir + "/fewer/smooth_s2", dir + "/fewer/brand_new");
  o.results = dir + "/fewer";
  run = RunCheck(o);
  EXPECT_TRUE(run.incomparable);
  EXPECT_EQ(run.model_differences.size(), 10u);
  EXPECT_EQ(run.unjudged, std::vector<std::string>{"brand_new"});
  EXPECT_EQ(Load(o.json)["exit_code"], 2);
  test::CliRun r = test::RunCli("check --baseline " + kBaselineDir + " --results " + o.results);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("differs in models (10 models)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("model brand_new: results without a baseline, not judged"),
            std::string::npos)
      << r.out;
  o.allow = {"models"};
  run = RunCheck(o);
  EXPECT_FALSE(run.incomparable);
  EXPECT_FALSE(run.regression);

  r = test::RunCli("check --baseline " + kBaselineDir + " --results " + kBaselineDir +
                   "/copy.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("pass two files or two folders"), std::string::npos) << r.err;
}

TEST(CheckVerdict, TheWorstRegressionComesFirstInTheMarkdown) {
  const std::string dir = test::FreshTmpDir("check_verdict");
  const std::vector<std::string> models = DemoModels();
  // noise_0.05 degraded on one sequence (mouth +60%), smooth_s2 a little
  // everywhere (+5%), both beyond the 0/0 tolerance and outside the intervals.
  ResultsFolder(dir + "/worse", models, [](const std::string& m, Json& j) {
    auto scale = [](Json& metrics, const std::string& name, double f) {
      Json& v = metrics[name];
      v["value"] = v["value"].get<double>() * f;
      v.erase("ci95");
    };
    if (m == "noise_0.05") {
      for (Json& s : j["sequences"])
        if (s["id"] == "kenji_conversation") scale(s["metrics"], "mouth.mse_px2", 1.6);
    }
    if (m == "smooth_s2") scale(j["pooled"]["metrics"], "all.mse_px2", 1.05);
  });
  CheckOptions o;
  o.baseline = kBaselineDir;
  o.results = dir + "/worse";
  o.markdown = dir + "/summary.md";
  o.json = dir + "/verdict.json";
  const CheckRun run = RunCheck(o);
  EXPECT_TRUE(run.regression);
  const std::string md = test::ReadWholeFile(o.markdown);
  EXPECT_EQ(md.rfind("## ❌ avatar-eval check: REGRESSED\n", 0), 0u) << md;
  const size_t table = md.find("### Regressions, worst first");
  ASSERT_NE(table, std::string::npos) << md;
  // The first data row of the table: model, scope, metric, baseline, new, change.
  const size_t row = md.find("\n| ", md.find("|---", table));
  ASSERT_NE(row, std::string::npos);
  const std::string first = md.substr(row + 1, md.find('\n', row + 1) - row - 1);
  EXPECT_EQ(first.rfind("| noise_0.05 | kenji_conversation | `mouth.mse_px2` |", 0), 0u) << md;
  EXPECT_NE(first.find("(+60%)"), std::string::npos) << first;
  const size_t second = md.find("| smooth_s2 | pooled | `all.mse_px2` |");
  EXPECT_NE(second, std::string::npos) << md;
  EXPECT_GT(second, row);
  // The models table lists the regressed models first.
  EXPECT_LT(md.find("| noise_0.05 | regressed |"), md.find("| copy | pass |"));

  const Json verdict = Load(o.json);
  EXPECT_EQ(verdict["verdict"], "regressed");
  EXPECT_EQ(verdict["exit_code"], 1);
  int failing = 0;
  for (const Json& m : verdict["models"])
    for (const Json& x : m["metrics"]) failing += x["fails"].get<bool>();
  EXPECT_EQ(failing, 2);
}

// --- real runs through the CLI (slow label) ------------------------------

class CheckRealRuns : public ::testing::Test {
 protected:
  static std::string Score(const std::string& out, const std::string& extra,
                           const std::string& gt = "") {
    const std::string demo = std::string(AE_ASSET_DIR) + "/demo";
    const std::string g = gt.empty() ? demo + "/gt/amara_descriptive.npy" : gt;
    const test::CliRun r = test::RunCli(
        "score --gt " + g + " --id amara_descriptive --pred " + demo +
        "/predictions/delay_40ms/amara_descriptive.npy --name delay_40ms --no-cache --out " + out +
        " " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    return out + "/results.json";
  }
  static test::CliRun Check(const std::string& base, const std::string& now,
                            const std::string& extra = "") {
    return test::RunCli("check --baseline " + base + " --results " + now + " " + extra);
  }
};

TEST_F(CheckRealRuns, AnotherWindowGtAvatarOrLandmarkModelIsNamedAndAllowable) {
  const std::string dir = test::FreshTmpDir("check_real_runs");
  const std::string base = Score(dir + "/base", "--frames 600:620");
  test::CliRun r = Check(base, Score(dir + "/again", "--frames 600:620"));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("check: PASS"), std::string::npos) << r.out;

  // Another GT: the demo GT with one coefficient of frame 610 moved.
  const std::string demo = std::string(AE_ASSET_DIR) + "/demo";
  std::string npy = test::ReadWholeFile(demo + "/gt/amara_descriptive.npy");
  const size_t header = npy.find('\n') + 1;  // .npy: magic, header ending in '\n', then data
  float v;
  const size_t at = header + (610 * 52 + 24) * sizeof(float);  // jawOpen of frame 610
  std::memcpy(&v, &npy[at], sizeof v);
  v = v > 0.5f ? v - 0.3f : v + 0.3f;
  std::memcpy(&npy[at], &v, sizeof v);
  const std::string other_gt = dir + "/amara_descriptive.npy";
  std::ofstream(other_gt, std::ios::binary) << npy;

  // Another avatar version: the built-in avatar's folder with one byte
  // more in its glTF (whitespace: it renders the same).
  const std::string avatar_dir = dir + "/amara";
  fs::create_directories(avatar_dir);
  std::string gltf;
  for (const auto& e : fs::directory_iterator(std::string(AE_ASSET_DIR) + "/avatars/amara")) {
    fs::copy_file(e.path(), avatar_dir + "/" + e.path().filename().string());
    if (e.path().extension() == ".gltf") gltf = avatar_dir + "/" + e.path().filename().string();
  }
  ASSERT_FALSE(gltf.empty());
  std::ofstream(gltf, std::ios::app) << " ";

  // Another landmark model: the installed one with a rewritten stage sidecar.
  const std::string model_dir = dir + "/model";
  fs::create_directories(model_dir);
  for (const auto& e : fs::directory_iterator(std::string(AE_ASSET_DIR) + "/landmarks"))
    fs::copy_file(e.path(), model_dir + "/" + e.path().filename().string());
  std::ofstream(model_dir + "/kazemi100.dat.mouth.cnn1.onnx.json", std::ios::app) << "\n";

  struct Run {
    const char* category;
    std::string base, results;
  };
  // The installed detector refuses an avatar it was not trained for (its
  // model records the avatars' content hashes): the avatar pair is scored
  // with the oracle.
  const std::string oracle = "--frames 600:620 --detector oracle";
  const std::vector<Run> runs = {
      {"frames", base, Score(dir + "/window", "--frames 600:630")},
      {"gt-hash", base, Score(dir + "/gt", "--frames 600:620", other_gt)},
      {"avatar-hash", Score(dir + "/oracle", oracle),
       Score(dir + "/avatar", oracle + " --avatar " + gltf)},
      {"model-hash", base,
       Score(dir + "/model_run",
             "--frames 600:620 --landmark-model " + model_dir + "/kazemi100.dat")},
  };
  for (const Run& run : runs) {
    SCOPED_TRACE(run.category);
    const std::string& base = run.base;
    r = Check(base, run.results, "--json " + dir + "/verdict.json");
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(std::string("differs in ") + run.category + " "), std::string::npos)
        << r.err;
    EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
    const Json verdict = Load(dir + "/verdict.json");
    EXPECT_EQ(verdict["verdict"], "incomparable");
    for (const Json& d : verdict["models"][0]["differences"])
      EXPECT_EQ(d["category"], run.category);

    r = Check(base, run.results, std::string("--allow ") + run.category);
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.out << r.err;
    EXPECT_NE(r.out.find(std::string("ALLOWED DIFFERENCES (--allow ") + run.category + ")"),
              std::string::npos)
        << r.out;
  }
}

}  // namespace
}  // namespace ae
