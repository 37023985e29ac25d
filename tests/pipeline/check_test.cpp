// `avatar-eval check`: parsing, tolerance patterns, per-metric decisions,
// the report, JUnit XML, and the exit codes of the binary.
#include "pipeline/reports/check/check_job.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "pipeline/reports/check/junit.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace ae {
namespace {

Json Metric(Json value, const char* unit, const char* better) {
  return Json{{"value", value}, {"unit", unit}, {"better", better}};
}

Json WithCi(Json m, double lo, double hi) {
  m["ci95"] = {lo, hi};
  return m;
}

// A small but complete results document.
Json BaseResults() {
  Json metrics = {
      {"mouth.mse_px2", Metric(12.5, "px^2", "lower")},
      {"mouth.rmse_px", Metric(3.5, "px", "lower")},
      {"all.mean_dist_px", Metric(2.0, "px", "lower")},
      {"lip_closure.f1", Metric(0.85, "1", "higher")},
      {"geometry.fdd_mm", Metric(-0.2, "mm", "zero")},
      {"frames.scored", Metric(6000, "frames", "none")},
  };
  Json seq_metrics = {{"mouth.mse_px2", Metric(10.0, "px^2", "lower")},
                      {"lip_closure.f1", Metric(0.9, "1", "higher")}};
  return Json{
      {"schema", "avatar-eval/results"},
      {"version", 1},
      {"model", "smooth_s4"},
      {"settings", {{"detector", "oracle"}}},
      {"pooled", {{"frames", 6000}, {"metrics", metrics}}},
      {"groups", {{"task", {{"descriptive", {{"frames", 3000}, {"metrics", seq_metrics}}}}}}},
      {"sequences",
       {{{"id", "amara_descriptive"}, {"frames", {0, 3000}}, {"metrics", seq_metrics}},
        {{"id", "kenji_free"}, {"frames", {0, 3000}}, {"metrics", seq_metrics}}}},
  };
}

MetricsFile Parse(const Json& j, const std::string& name = "mem.json") {
  return ParseMetricsFile(j.dump(), name);
}

CheckResult Compare(const Json& base, const Json& now, const ToleranceSet& tol = {}) {
  return CompareMetricsFiles(Parse(base, "base.json"), Parse(now, "new.json"), tol);
}

const MetricComparison& Find(const CheckResult& r, const std::string& full_name) {
  for (const MetricComparison& m : r.metrics)
    if (m.FullName() == full_name) return m;
  static MetricComparison none;
  ADD_FAILURE() << "no metric " << full_name;
  return none;
}

MetricStatus StatusOf(const CheckResult& r, const std::string& full_name) {
  return Find(r, full_name).status;
}

ToleranceSet Tolerances(const Json& metrics, const Json& def = Json::object()) {
  Json j = {{"schema", "avatar-eval/tolerances"}, {"version", 1}, {"metrics", metrics}};
  if (!def.empty()) j["default"] = def;
  return ParseTolerances(j.dump(), "tol.json");
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// --- parsing -------------------------------------------------------------

TEST(CheckParse, ReadsEveryScope) {
  const MetricsFile f = Parse(BaseResults());
  EXPECT_EQ(f.model, "smooth_s4");
  ASSERT_EQ(f.metrics.size(), 6u + 2u + 2u * 2u);
  EXPECT_EQ(f.metrics[0].FullName(), "mouth.mse_px2");
  EXPECT_EQ(f.metrics[0].unit, "px^2");
  EXPECT_EQ(f.metrics[6].FullName(), "task=descriptive/mouth.mse_px2");
  EXPECT_EQ(f.metrics[8].FullName(), "amara_descriptive/mouth.mse_px2");
  EXPECT_EQ(f.metrics[11].FullName(), "kenji_free/lip_closure.f1");
  EXPECT_EQ(f.metrics[4].better, MetricBetter::kZero);
}

TEST(CheckParse, GroupsAndSequencesAreOptionalAndNullValuesAllowed) {
  Json j = BaseResults();
  j.erase("groups");
  j.erase("sequences");
  j["pooled"]["metrics"]["lip_closure.event_f1"] = Metric(nullptr, "1", "higher");
  const MetricsFile f = Parse(j);
  ASSERT_EQ(f.metrics.size(), 7u);
  EXPECT_FALSE(f.metrics[6].value.has_value());
}

TEST(CheckParse, MalformedFilesNameFileFieldAndValue) {
  EXPECT_NE(ErrorOf([] {
              ParseMetricsFile("{\"schema\": ", "bad.json");
            }).find("bad.json: not valid JSON"),
            std::string::npos);
  Json j = BaseResults();
  j["schema"] = "avatar-eval/tolerances";
  std::string e = ErrorOf([&] { Parse(j, "r.json"); });
  EXPECT_NE(e.find("r.json"), std::string::npos) << e;
  EXPECT_NE(e.find("\"schema\" = \"avatar-eval/tolerances\""), std::string::npos) << e;

  j = BaseResults();
  j["version"] = 2;
  e = ErrorOf([&] { Parse(j, "r.json"); });
  EXPECT_NE(e.find("\"version\" = 2"), std::string::npos) << e;

  j = BaseResults();
  j["pooled"]["metrics"]["mouth.mse_px2"].erase("value");
  e = ErrorOf([&] { Parse(j, "r.json"); });
  EXPECT_EQ(e, "r.json: pooled.metrics[\"mouth.mse_px2\"].value: missing");

  j = BaseResults();
  j["sequences"][1]["metrics"]["lip_closure.f1"]["value"] = "0.9";
  e = ErrorOf([&] { Parse(j, "r.json"); });
  EXPECT_NE(e.find("sequences[1].metrics[\"lip_closure.f1\"].value = \"0.9\""), std::string::npos)
      << e;
  EXPECT_NE(e.find("number or null"), std::string::npos) << e;

  j = BaseResults();
  j["pooled"]["metrics"]["mouth.mse_px2"]["better"] = "smaller";
  e = ErrorOf([&] { Parse(j, "r.json"); });
  EXPECT_NE(e.find(".better = \"smaller\""), std::string::npos) << e;

  j = BaseResults();
  j["pooled"]["metrics"]["mouth.mse_px2"]["ci95"] = {3.0, 1.0};
  EXPECT_NE(ErrorOf([&] { Parse(j); }).find("ci95 = [3.0,1.0]"), std::string::npos);

  j = BaseResults();
  j["sequences"][1]["id"] = "amara_descriptive";
  EXPECT_NE(ErrorOf([&] { Parse(j); }).find("duplicate sequence id"), std::string::npos);

  j = BaseResults();
  j.erase("pooled");
  EXPECT_NE(ErrorOf([&] { Parse(j); }).find("pooled: missing"), std::string::npos);

  EXPECT_NE(ErrorOf([] { ParseMetricsFile("[1, 2]", "a.json"); }).find("must be a JSON object"),
            std::string::npos);
}

TEST(CheckParse, UnreadableFileIsAnIoError) {
  try {
    ReadMetricsFile("/nonexistent/results.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/results.json"), std::string::npos);
  }
}

// --- tolerances ----------------------------------------------------------

TEST(CheckTolerances, GlobMatching) {
  EXPECT_TRUE(GlobMatch("*.mse_px2", "mouth.mse_px2"));
  EXPECT_TRUE(GlobMatch("geometry.*", "geometry.lve_max_mm"));
  EXPECT_TRUE(GlobMatch("*", ""));
  EXPECT_TRUE(GlobMatch("a*b*c", "aXXbYYbc"));
  EXPECT_TRUE(GlobMatch("lip_closure.f1", "lip_closure.f1"));
  EXPECT_FALSE(GlobMatch("lip_closure.f1", "lip_closure.event_f1"));
  EXPECT_FALSE(GlobMatch("*.mse_px2", "mouth.mse_px2x"));
  EXPECT_FALSE(GlobMatch("geometry.*", "xgeometry.fdd_mm"));
}

TEST(CheckTolerances, MostSpecificPatternWinsAndFieldsFallBackToDefault) {
  const ToleranceSet t = Tolerances({{"*.mse_px2", {{"rel", 0.05}}},
                                     {"mouth.*", {{"abs", 0.5}}},
                                     {"mouth.mse_px2", {{"abs", 0.25}}},
                                     {"*", {{"abs", 9.0}}},
                                     {"geometry.*", {{"abs", 0.001}, {"rel", 0.02}}}},
                                    {{"abs", 0.1}, {"rel", 0.001}});
  EXPECT_EQ(t.For("mouth.mse_px2").pattern, "mouth.mse_px2");  // exact beats globs
  EXPECT_EQ(t.For("mouth.mse_px2").abs, 0.25);
  EXPECT_EQ(t.For("mouth.mse_px2").rel, 0.001);  // from "default"
  EXPECT_EQ(t.For("all.mse_px2").pattern, "*.mse_px2");
  EXPECT_EQ(t.For("all.mse_px2").abs, 0.1);
  EXPECT_EQ(t.For("mouth.rmse_px").pattern, "mouth.*");  // 6 literal chars beat "*"
  EXPECT_EQ(t.For("geometry.fdd_mm").rel, 0.02);
  EXPECT_EQ(t.For("frames.scored").pattern, "*");
  // Equal literal length: the fewest '*' wins, then the alphabetically first.
  const ToleranceSet u = Tolerances({{"*m*uth.f1", {{"abs", 1.0}}}, {"m*uth.f1", {{"abs", 2.0}}}});
  EXPECT_EQ(u.For("mouth.f1").pattern, "m*uth.f1");
  const ToleranceSet v = Tolerances({{"mouth.f*", {{"abs", 1.0}}}, {"*outh.f1", {{"abs", 2.0}}}});
  EXPECT_EQ(v.For("mouth.f1").pattern, "*outh.f1");
  const ToleranceSet none = Tolerances(Json::object());
  EXPECT_EQ(none.For("x").pattern, "");
  EXPECT_EQ(none.For("x").abs, 0.0);
}

TEST(CheckTolerances, BadFilesAreErrors) {
  const auto parse = [](const Json& j) { ParseTolerances(j.dump(), "tol.json"); };
  Json j = {{"schema", "avatar-eval/tolerances"}, {"version", 1}};
  EXPECT_EQ(ErrorOf([&] { parse(j); }), "");
  j["metrics"] = {{"*.mse_px2", {{"rel", -0.05}}}};
  std::string e = ErrorOf([&] { parse(j); });
  EXPECT_EQ(e, "tol.json: metrics[\"*.mse_px2\"].rel = -0.05: must be a finite number >= 0");
  j["metrics"] = {{"*.mse_px2", {{"relative", 0.05}}}};
  EXPECT_NE(ErrorOf([&] { parse(j); }).find("relative: unknown key"), std::string::npos);
  j.erase("metrics");
  j["metric"] = Json::object();
  EXPECT_NE(ErrorOf([&] { parse(j); }).find("\"metric\": unknown key"), std::string::npos);
  j.erase("metric");
  j["schema"] = "avatar-eval/results";
  EXPECT_NE(ErrorOf([&] { parse(j); }).find("\"schema\" = \"avatar-eval/results\""),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseTolerances("{", "tol.json"); }).find("tol.json: not valid JSON"),
            std::string::npos);
}

// --- decisions -----------------------------------------------------------

TEST(CheckCompare, IdenticalResultsAreUnchanged) {
  const CheckResult r = Compare(BaseResults(), BaseResults());
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(r.unchanged, 12);
  EXPECT_EQ(r.regressed + r.missing + r.improved + r.added + r.within_noise + r.changed, 0);
}

TEST(CheckCompare, FloatNoiseIsUnchangedWithoutTolerances) {
  Json now = BaseResults();
  now["pooled"]["metrics"]["mouth.mse_px2"]["value"] = 12.5 * (1 + 1e-14);
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = 0.85 - 1e-15;
  const CheckResult r = Compare(BaseResults(), now);
  EXPECT_FALSE(r.regression);
  EXPECT_EQ(r.unchanged, 12);
  // ... but a real change is caught with the default 0/0 tolerance.
  now["pooled"]["metrics"]["mouth.mse_px2"]["value"] = 12.5001;
  EXPECT_EQ(StatusOf(Compare(BaseResults(), now), "mouth.mse_px2"), MetricStatus::kRegressed);
}

TEST(CheckCompare, DirectionAwareness) {
  Json now = BaseResults();
  now["pooled"]["metrics"]["mouth.mse_px2"]["value"] = 11.0;         // error lower: better
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = 0.80;        // F1 lower: worse
  now["pooled"]["metrics"]["all.mean_dist_px"]["value"] = 2.5;       // error higher: worse
  now["sequences"][0]["metrics"]["lip_closure.f1"]["value"] = 0.95;  // F1 higher: better
  const CheckResult r = Compare(BaseResults(), now);
  EXPECT_EQ(StatusOf(r, "mouth.mse_px2"), MetricStatus::kImproved);
  EXPECT_EQ(StatusOf(r, "lip_closure.f1"), MetricStatus::kRegressed);
  EXPECT_EQ(StatusOf(r, "all.mean_dist_px"), MetricStatus::kRegressed);
  EXPECT_EQ(StatusOf(r, "amara_descriptive/lip_closure.f1"), MetricStatus::kImproved);
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(r.regressed, 2);
  EXPECT_EQ(r.improved, 2);
}

TEST(CheckCompare, ZeroDirectionComparesMagnitudes) {
  auto status = [](double base, double now) {
    Json b = BaseResults(), n = BaseResults();
    b["pooled"]["metrics"]["geometry.fdd_mm"]["value"] = base;
    n["pooled"]["metrics"]["geometry.fdd_mm"]["value"] = now;
    return StatusOf(Compare(b, n), "geometry.fdd_mm");
  };
  EXPECT_EQ(status(-0.2, 0.1), MetricStatus::kImproved);   // |0.1| < |-0.2| although larger
  EXPECT_EQ(status(-0.2, -0.1), MetricStatus::kImproved);  // larger, closer to 0
  EXPECT_EQ(status(0.1, -0.3), MetricStatus::kRegressed);  // smaller, further from 0
  EXPECT_EQ(status(0.1, 0.3), MetricStatus::kRegressed);
  EXPECT_EQ(status(-0.2, 0.2), MetricStatus::kUnchanged);  // same distance from 0
}

TEST(CheckCompare, NoneDirectionNeverFails) {
  Json now = BaseResults();
  now["pooled"]["metrics"]["frames.scored"]["value"] = 5000;
  CheckResult r = Compare(BaseResults(), now);
  EXPECT_EQ(StatusOf(r, "frames.scored"), MetricStatus::kChanged);
  EXPECT_FALSE(r.regression);
  now["pooled"]["metrics"].erase("frames.scored");
  r = Compare(BaseResults(), now);
  EXPECT_EQ(StatusOf(r, "frames.scored"), MetricStatus::kMissing);
  EXPECT_FALSE(Find(r, "frames.scored").fails);
  EXPECT_FALSE(r.regression);
}

TEST(CheckCompare, RelativeAndAbsoluteTolerances) {
  const ToleranceSet tol = Tolerances({{"*.mse_px2", {{"rel", 0.05}}},
                                       {"lip_closure.f1", {{"abs", 0.01}}},
                                       {"geometry.*", {{"abs", 0.001}, {"rel", 0.02}}}});
  auto status = [&](const char* metric, double value) {
    Json now = BaseResults();
    now["pooled"]["metrics"][metric]["value"] = value;
    return StatusOf(Compare(BaseResults(), now, tol), metric);
  };
  EXPECT_EQ(status("mouth.mse_px2", 13.0), MetricStatus::kUnchanged);    // +4% <= 5%
  EXPECT_EQ(status("mouth.mse_px2", 13.125), MetricStatus::kUnchanged);  // exactly 5%
  EXPECT_EQ(status("mouth.mse_px2", 13.2), MetricStatus::kRegressed);    // +5.6%
  EXPECT_EQ(status("mouth.mse_px2", 11.8), MetricStatus::kImproved);     // -5.6%
  EXPECT_EQ(status("lip_closure.f1", 0.84), MetricStatus::kUnchanged);   // exactly -0.01
  EXPECT_EQ(status("lip_closure.f1", 0.835), MetricStatus::kRegressed);
  EXPECT_EQ(status("geometry.fdd_mm", -0.203), MetricStatus::kUnchanged);  // 0.003 <= 2% of 0.2
  EXPECT_EQ(status("geometry.fdd_mm", -0.205), MetricStatus::kRegressed);
  // Patterns see the name without the scope: the sequence copy uses "*.mse_px2" too.
  Json now = BaseResults();
  now["sequences"][1]["metrics"]["mouth.mse_px2"]["value"] = 10.4;  // +4%
  const CheckResult r = Compare(BaseResults(), now, tol);
  EXPECT_EQ(StatusOf(r, "kenji_free/mouth.mse_px2"), MetricStatus::kUnchanged);
  EXPECT_EQ(Find(r, "kenji_free/mouth.mse_px2").tolerance.pattern, "*.mse_px2");
}

TEST(CheckCompare, WithinNoiseWhenConfidenceIntervalsOverlap) {
  Json base = BaseResults(), now = BaseResults();
  Json& bm = base["pooled"]["metrics"];
  Json& nm = now["pooled"]["metrics"];
  bm["mouth.mse_px2"] = WithCi(bm["mouth.mse_px2"], 12.0, 13.0);
  nm["mouth.mse_px2"] = WithCi(Metric(12.8, "px^2", "lower"), 12.3, 13.3);  // inside base ci
  bm["all.mean_dist_px"] = WithCi(bm["all.mean_dist_px"], 1.9, 2.1);
  nm["all.mean_dist_px"] = WithCi(Metric(2.2, "px", "lower"), 2.05, 2.35);  // overlap only
  bm["lip_closure.f1"] = WithCi(bm["lip_closure.f1"], 0.84, 0.86);
  nm["lip_closure.f1"] = WithCi(Metric(0.80, "1", "higher"), 0.79, 0.81);  // disjoint
  bm["mouth.rmse_px"] = WithCi(bm["mouth.rmse_px"], 3.0, 4.0);
  nm["mouth.rmse_px"]["value"] = 3.6;  // new value has no ci95
  const CheckResult r = Compare(base, now);
  EXPECT_EQ(StatusOf(r, "mouth.mse_px2"), MetricStatus::kWithinNoise);
  EXPECT_EQ(StatusOf(r, "all.mean_dist_px"), MetricStatus::kWithinNoise);
  EXPECT_EQ(StatusOf(r, "lip_closure.f1"), MetricStatus::kRegressed);
  EXPECT_EQ(StatusOf(r, "mouth.rmse_px"), MetricStatus::kRegressed);
  EXPECT_EQ(r.within_noise, 2);
  EXPECT_EQ(r.regressed, 2);

  // Noise alone never fails.
  nm["lip_closure.f1"] = WithCi(Metric(0.85, "1", "higher"), 0.84, 0.86);
  nm["mouth.rmse_px"]["value"] = 3.5;
  const CheckResult ok = Compare(base, now);
  EXPECT_FALSE(ok.regression);
  EXPECT_EQ(ok.within_noise, 2);
}

TEST(CheckCompare, MissingMetricsFailAndAddedOnesAreInfo) {
  Json now = BaseResults();
  now["pooled"]["metrics"].erase("mouth.rmse_px");
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = nullptr;
  now["pooled"]["metrics"]["mouth.excluded"] = Metric(3, "landmarks", "lower");
  now["sequences"].erase(1);  // kenji_free gone
  now["sequences"].push_back(
      {{"id", "lukas_free"}, {"metrics", {{"mouth.mse_px2", Metric(9.0, "px^2", "lower")}}}});
  // Other sequences are other test data: judged only when allowed.
  EXPECT_EQ(Compare(BaseResults(), now).incomparable, "differs in sequences (2 sequences)");
  const CheckResult r = CompareMetricsFiles(Parse(BaseResults()), Parse(now), {}, {"sequences"});
  EXPECT_TRUE(r.regression);
  EXPECT_EQ(StatusOf(r, "mouth.rmse_px"), MetricStatus::kMissing);
  EXPECT_EQ(StatusOf(r, "lip_closure.f1"), MetricStatus::kMissing);  // null counts as missing
  EXPECT_EQ(StatusOf(r, "kenji_free/mouth.mse_px2"), MetricStatus::kMissing);
  EXPECT_EQ(StatusOf(r, "mouth.excluded"), MetricStatus::kAdded);
  EXPECT_EQ(StatusOf(r, "lukas_free/mouth.mse_px2"), MetricStatus::kAdded);
  EXPECT_EQ(r.missing, 4);
  EXPECT_EQ(r.added, 2);
  EXPECT_EQ(r.regressed, 0);
}

TEST(CheckCompare, NullBaselineValues) {
  Json base = BaseResults(), now = BaseResults();
  base["pooled"]["metrics"]["lip_closure.f1"]["value"] = nullptr;
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = nullptr;
  EXPECT_EQ(StatusOf(Compare(base, now), "lip_closure.f1"), MetricStatus::kUnchanged);
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = 0.5;
  const CheckResult r = Compare(base, now);
  EXPECT_EQ(StatusOf(r, "lip_closure.f1"), MetricStatus::kAdded);
  EXPECT_FALSE(r.regression);
}

TEST(CheckCompare, UnitOrDirectionChangeIsAnError) {
  Json now = BaseResults();
  now["pooled"]["metrics"]["mouth.rmse_px"]["unit"] = "mm";
  std::string e = ErrorOf([&] { Compare(BaseResults(), now); });
  EXPECT_NE(e.find("new.json: mouth.rmse_px.unit = \"mm\""), std::string::npos) << e;
  now = BaseResults();
  now["pooled"]["metrics"]["lip_closure.f1"]["better"] = "lower";
  e = ErrorOf([&] { Compare(BaseResults(), now); });
  EXPECT_NE(e.find("lip_closure.f1.better"), std::string::npos) << e;
}

TEST(CheckReport, ShowsWhatMovedAndOneSummaryLine) {
  Json now = BaseResults();
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = 0.80;
  now["groups"]["task"]["descriptive"]["metrics"]["mouth.mse_px2"]["value"] = 9.0;
  CheckResult r = Compare(BaseResults(), now);
  const std::string rep = FormatCheckReport(r, "base.json", "new.json");
  EXPECT_NE(rep.find("baseline: base.json (model smooth_s4)"), std::string::npos) << rep;
  EXPECT_NE(rep.find("metric"), std::string::npos);
  EXPECT_NE(rep.find("allowed"), std::string::npos);
  EXPECT_NE(rep.find("lip_closure.f1"), std::string::npos);
  EXPECT_NE(rep.find("-0.05 (-5.88%)"), std::string::npos) << rep;
  EXPECT_NE(rep.find("task=descriptive/mouth.mse_px2"), std::string::npos);
  EXPECT_EQ(rep.find("mouth.rmse_px"), std::string::npos) << "unchanged metrics are only counted";
  EXPECT_NE(rep.find("10 of 12 compared metrics unchanged"), std::string::npos) << rep;
  // The regression is listed before the improvement.
  EXPECT_LT(rep.find("lip_closure.f1"), rep.find("task=descriptive/mouth.mse_px2"));
  const size_t last = rep.rfind('\n', rep.size() - 2);
  EXPECT_EQ(rep.substr(last + 1, 17), "check: REGRESSED:") << rep;
  r = Compare(BaseResults(), BaseResults());
  EXPECT_NE(FormatCheckReport(r, "a", "b").find("check: PASS: 0 regressed"), std::string::npos);
}

// --- JUnit ---------------------------------------------------------------

// A small XML well-formedness checker for what the writer emits: a prolog,
// elements with double-quoted attributes, text, and the five entities plus
// numeric references. Counts elements by name. Returns "" when well-formed.
struct XmlCheck {
  std::map<std::string, int> elements;
  std::vector<std::map<std::string, std::string>> attributes;  // of every element, in order
  std::vector<std::string> names;

  static bool EntityOk(const std::string& s, size_t amp) {
    const size_t semi = s.find(';', amp);
    if (semi == std::string::npos) return false;
    const std::string e = s.substr(amp + 1, semi - amp - 1);
    if (e == "amp" || e == "lt" || e == "gt" || e == "quot" || e == "apos") return true;
    if (e.size() >= 2 && e[0] == '#')
      return e.find_first_not_of("0123456789", 1) == std::string::npos;
    return false;
  }
  static std::string CheckText(const std::string& s) {
    for (size_t i = 0; i < s.size(); ++i) {
      const unsigned char c = s[i];
      if (c == '<' || c == '>') return "raw '<' or '>' in text";
      if (c == '&' && !EntityOk(s, i)) return "bad entity in \"" + s + "\"";
      if (c < 0x20 && c != '\n' && c != '\t' && c != '\r') return "control character";
    }
    return "";
  }

  std::string Run(const std::string& x) {
    size_t i = 0;
    if (x.compare(0, 5, "<?xml") != 0) return "no prolog";
    i = x.find("?>");
    if (i == std::string::npos) return "unterminated prolog";
    i += 2;
    std::vector<std::string> stack;
    bool root_done = false;
    while (i < x.size()) {
      const size_t lt = x.find('<', i);
      const std::string text = x.substr(i, lt == std::string::npos ? std::string::npos : lt - i);
      if (std::string e = CheckText(text); !e.empty()) return e;
      if (stack.empty() && text.find_first_not_of(" \n") != std::string::npos)
        return "text outside the root";
      if (lt == std::string::npos) break;
      const size_t gt = x.find('>', lt);
      if (gt == std::string::npos) return "unterminated tag";
      std::string tag = x.substr(lt + 1, gt - lt - 1);
      i = gt + 1;
      if (!tag.empty() && tag[0] == '/') {
        if (stack.empty() || stack.back() != tag.substr(1)) return "mismatched </" + tag + ">";
        stack.pop_back();
        if (stack.empty()) root_done = true;
        continue;
      }
      if (root_done) return "second root element";
      const bool empty = !tag.empty() && tag.back() == '/';
      if (empty) tag.pop_back();
      size_t p = tag.find_first_of(" /");
      const std::string name = tag.substr(0, p);
      if (name.empty() ||
          name.find_first_not_of("abcdefghijklmnopqrstuvwxyz-") != std::string::npos)
        return "bad element name '" + name + "'";
      std::map<std::string, std::string> attrs;
      while (p != std::string::npos && p < tag.size()) {
        p = tag.find_first_not_of(' ', p);
        if (p == std::string::npos) break;
        const size_t eq = tag.find("=\"", p);
        if (eq == std::string::npos) return "bad attribute in <" + tag + ">";
        const size_t end = tag.find('"', eq + 2);
        if (end == std::string::npos) return "unterminated attribute";
        const std::string value = tag.substr(eq + 2, end - eq - 2);
        if (std::string e = CheckText(value); !e.empty()) return e;
        if (value.find('\n') != std::string::npos) return "raw newline in attribute";
        if (!attrs.emplace(tag.substr(p, eq - p), value).second) return "duplicate attribute";
        p = end + 1;
      }
      ++elements[name];
      names.push_back(name);
      attributes.push_back(attrs);
      if (!empty)
        stack.push_back(name);
      else if (stack.empty())
        root_done = true;
    }
    if (!stack.empty()) return "unclosed <" + stack.back() + ">";
    if (!root_done) return "no root element";
    return "";
  }
};

TEST(CheckJUnit, TextXmlCannotCarryIsReplaced) {
  EXPECT_EQ(XmlSafeText("a<b&c\"d'e>f"), "a<b&c\"d'e>f");  // markup: libxml2 escapes it
  EXPECT_EQ(XmlSafeText("x\ny\tz\x01\x7f"), "x\ny\tz??");
  EXPECT_EQ(XmlSafeText("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");  // UTF-8 passes
  EXPECT_EQ(XmlSafeText("a\xff\xc3"), "a??");  // not UTF-8 (a stray byte, a cut sequence)
  JUnitSuite s;
  s.name = "n\x01<&>\"";
  s.cases.push_back({"c", "line\nbreak\ttab", true, "t", "m\nsg", "text <&>", ""});
  const std::string xml = JUnitXml(s);
  EXPECT_NE(xml.find("name=\"n?&lt;&amp;&gt;&quot;\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("name=\"line&#10;break&#9;tab\""), std::string::npos) << xml;
  EXPECT_NE(xml.find(">text &lt;&amp;&gt;</failure>"), std::string::npos) << xml;
}

TEST(CheckJUnit, OneTestcasePerComparedMetricWithFailuresAndNotes) {
  Json base = BaseResults(), now = BaseResults();
  // A sequence id and a metric name that need escaping.
  const Json odd = {{"id", "a<&>\"b"}, {"metrics", {{"x&y", Metric(1.0, "px", "lower")}}}};
  base["sequences"].push_back(odd);
  now["sequences"].push_back(odd);
  now["sequences"][2]["metrics"]["x&y"]["value"] = 2.0;                // regressed
  now["pooled"]["metrics"].erase("mouth.rmse_px");                     // missing
  now["pooled"]["metrics"]["mouth.mse_px2"]["value"] = 10.0;           // improved
  base["pooled"]["metrics"]["all.mean_dist_px"]["ci95"] = {1.8, 2.2};  // within noise
  now["pooled"]["metrics"]["all.mean_dist_px"] = WithCi(Metric(2.1, "px", "lower"), 1.9, 2.3);
  now["pooled"]["metrics"]["new.metric"] = Metric(1.0, "1", "higher");  // added: no testcase
  const CheckResult r = Compare(base, now);
  const std::string xml = JUnitXml(CheckJUnitSuite(r));

  XmlCheck check;
  ASSERT_EQ(check.Run(xml), "") << xml;
  EXPECT_EQ(check.elements["testsuites"], 1);
  EXPECT_EQ(check.elements["testsuite"], 1);
  EXPECT_EQ(check.elements["testcase"], 13);
  EXPECT_EQ(check.elements["failure"], 2);
  EXPECT_EQ(check.elements["system-out"], 2);  // within noise + improved
  ASSERT_EQ(check.names[1], "testsuite");
  EXPECT_EQ(check.attributes[1]["name"], "avatar-eval check");
  EXPECT_EQ(check.attributes[1]["tests"], "13");
  EXPECT_EQ(check.attributes[1]["failures"], "2");
  EXPECT_EQ(check.attributes[0]["failures"], "2");

  EXPECT_NE(xml.find("<testcase classname=\"pooled\" name=\"lip_closure.f1\"/>"), std::string::npos)
      << xml;
  EXPECT_NE(xml.find("classname=\"task=descriptive\" name=\"mouth.mse_px2\""), std::string::npos);
  EXPECT_NE(xml.find("classname=\"a&lt;&amp;&gt;&quot;b\" name=\"x&amp;y\""), std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<failure type=\"regressed\" message=\"regressed: baseline 1, new 2"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<failure type=\"missing\" message=\"missing: baseline 3.5, new absent"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<system-out>within_noise: baseline 2, new 2.1"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("new.metric"), std::string::npos);
}

TEST(CheckJUnit, RunCheckWritesTheFileAtomically) {
  const std::string dir = test::FreshTmpDir("check_junit");
  const std::string base = Write(dir, "base.json", BaseResults().dump(2));
  Json now = BaseResults();
  now["pooled"]["metrics"]["lip_closure.f1"]["value"] = 0.5;
  CheckOptions o;
  o.baseline = base;
  o.results = Write(dir, "new.json", now.dump(2));
  o.junit = dir + "/report.xml";
  const CheckRun r = RunCheck(o);
  EXPECT_TRUE(r.regression);
  const std::string xml = ReadAll(o.junit);
  XmlCheck check;
  EXPECT_EQ(check.Run(xml), "");
  EXPECT_EQ(check.elements["failure"], 1);
  const auto entries = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  EXPECT_EQ(entries, 3);  // base, new, report: no temporary left behind

  o.junit = dir + "/no/such/folder/report.xml";
  try {
    RunCheck(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find(o.junit), std::string::npos);
  }
}

TEST(CheckOptionsTest, Validate) {
  CheckOptions o;
  EXPECT_EQ(o.Validate(), "--baseline: required");
  o.baseline = "a.json";
  EXPECT_EQ(o.Validate(), "--results: required");
  o.results = "b.json";
  EXPECT_EQ(o.Validate(), "");
  o.junit = "a.json";
  EXPECT_NE(o.Validate().find("--junit = a.json"), std::string::npos);
}

// A results document of a scheme with its own regions: brow_l, brow_r, nose
// (settings.regions) and all.
Json CustomRegionResults() {
  Json j = BaseResults();
  j["settings"]["regions"] = {"brow_l", "brow_r", "nose"};
  Json& m = j["pooled"]["metrics"];
  m.erase("mouth.mse_px2");
  m.erase("mouth.rmse_px");
  m["brow_l.mse_px2"] = Metric(4.0, "px^2", "lower");
  m["brow_r.mse_px2"] = Metric(5.0, "px^2", "lower");
  m["nose.mse_px2"] = Metric(3.0, "px^2", "lower");
  return j;
}

TEST(CheckRegions, RegionsComeFromTheSettingsAndDefaultToThePapers) {
  EXPECT_EQ(Parse(BaseResults()).regions,
            (std::vector<std::string>{"eyebrows", "eyes", "nose", "mouth", "jaw"}));
  EXPECT_EQ(Parse(CustomRegionResults()).regions,
            (std::vector<std::string>{"brow_l", "brow_r", "nose"}));
  Json bad = CustomRegionResults();
  bad["settings"]["regions"] = {"brow_l", "all"};
  try {
    Parse(bad, "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "bad.json: settings.regions = [\"brow_l\",\"all\"]: must be an array of region "
              "names (\"all\" implied)");
  }
}

TEST(CheckRegions, SameRegionsCompareAsAlways) {
  Json now = CustomRegionResults();
  now["pooled"]["metrics"]["brow_r.mse_px2"]["value"] = 6.0;
  const CheckResult r = Compare(CustomRegionResults(), now);
  EXPECT_EQ(r.incomparable, "");
  EXPECT_EQ(StatusOf(r, "brow_r.mse_px2"), MetricStatus::kRegressed);
  EXPECT_EQ(StatusOf(r, "brow_l.mse_px2"), MetricStatus::kUnchanged);
  EXPECT_TRUE(r.regression);
}

TEST(CheckRegions, ARegionInOnlyOneFileIsIncomparableUnlessTheSchemeMayDiffer) {
  // The paper's regions against brow_l, brow_r, nose.
  Json base = BaseResults();
  base["pooled"]["metrics"]["nose.mse_px2"] = Metric(3.0, "px^2", "lower");
  Json now = CustomRegionResults();
  now["pooled"]["metrics"]["nose.mse_px2"]["value"] = 3.5;
  CheckResult r = Compare(base, now);
  EXPECT_EQ(r.incomparable, "differs in scheme");
  ASSERT_EQ(r.differences.size(), 1u);
  EXPECT_EQ(r.differences[0].field, "settings.regions");
  EXPECT_EQ(r.differences[0].baseline, "[\"eyebrows\",\"eyes\",\"nose\",\"mouth\",\"jaw\"]");
  EXPECT_EQ(r.differences[0].results, "[\"brow_l\",\"brow_r\",\"nose\"]");
  EXPECT_TRUE(r.metrics.empty());  // nothing judged
  EXPECT_FALSE(r.regression);
  std::string xml = JUnitXml(CheckJUnitSuite(r));
  EXPECT_NE(xml.find("<testcase classname=\"comparability\" name=\"scheme/settings.regions\">"),
            std::string::npos)
      << xml;

  // Allowed: nose and all compare; the regions of one file are not compared.
  r = CompareMetricsFiles(Parse(base), Parse(now), {}, {"scheme"});
  EXPECT_EQ(r.incomparable, "");
  EXPECT_EQ(StatusOf(r, "nose.mse_px2"), MetricStatus::kRegressed);
  EXPECT_EQ(StatusOf(r, "all.mean_dist_px"), MetricStatus::kUnchanged);
  EXPECT_EQ(StatusOf(r, "amara_descriptive/lip_closure.f1"), MetricStatus::kUnchanged);
  for (const MetricComparison& c : r.metrics) {
    EXPECT_NE(c.name.rfind("mouth.", 0), 0u) << c.FullName();  // not missing: not compared
    EXPECT_NE(c.name.rfind("brow_", 0), 0u) << c.FullName();   // not added either
  }
  EXPECT_EQ(r.missing, 0);
  EXPECT_EQ(r.added, 0);
  const std::string report = FormatCheckReport(r, "base.json", "new.json");
  EXPECT_NE(report.find("ALLOWED DIFFERENCES (--allow scheme): baseline and results differ in "
                        "scheme:"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("check: REGRESSED: 1 regressed"), std::string::npos) << report;
}

// --- the binary ----------------------------------------------------------

TEST(CheckCli, ExitCodesFollowDiff) {
  const std::string dir = test::FreshTmpDir("check_cli");
  const std::string base = Write(dir, "base.json", BaseResults().dump(2));
  const std::string same = Write(dir, "same.json", BaseResults().dump(2));
  Json worse = BaseResults();
  worse["pooled"]["metrics"]["mouth.mse_px2"]["value"] = 13.0;  // +4%
  const std::string worse_path = Write(dir, "worse.json", worse.dump(2));
  const std::string tol = Write(dir, "tol.json",
                                Json{{"schema", "avatar-eval/tolerances"},
                                     {"version", 1},
                                     {"metrics", {{"*.mse_px2", {{"rel", 0.05}}}}}}
                                    .dump());

  test::CliRun r = test::RunCli("check --baseline " + base + " --results " + same);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("check: PASS"), std::string::npos) << r.out;

  r = test::RunCli("check --baseline " + base + " --results " + worse_path);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("check: REGRESSED: 1 regressed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mouth.mse_px2"), std::string::npos);

  r = test::RunCli("check --baseline " + base + " --results " + worse_path + " --tolerances " +
                   tol + " --junit " + dir + "/junit.xml");
  EXPECT_EQ(r.code, 0) << r.err;  // within the 5% tolerance
  EXPECT_NE(ReadAll(dir + "/junit.xml").find("tests=\"12\" failures=\"0\""), std::string::npos);

  Json no_value = BaseResults();
  no_value["pooled"]["metrics"]["mouth.mse_px2"].erase("value");
  const std::string bad = Write(dir, "bad.json", no_value.dump());
  r = test::RunCli("check --baseline " + base + " --results " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(bad + ": pooled.metrics[\"mouth.mse_px2\"].value: missing"),
            std::string::npos)
      << r.err;

  const std::string garbage = Write(dir, "garbage.json", "{not json");
  EXPECT_EQ(test::RunCli("check --baseline " + garbage + " --results " + same).code, 2);
  EXPECT_EQ(test::RunCli("check --baseline " + base + " --results " + dir + "/none.json").code, 2);
  EXPECT_EQ(
      test::RunCli("check --baseline " + base + " --results " + same + " --tolerances " + base)
          .code,
      2);  // a results file is not a tolerances file
  r = test::RunCli("check --baseline " + base + " --results " + same + " --bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--bogus"), std::string::npos);
  EXPECT_EQ(test::RunCli("check --baseline " + base).code, 2);  // --results missing
  EXPECT_EQ(test::RunCli("check --help").code, 0);

  // Other regions: not the same evaluation (exit 2), unless allowed.
  const std::string custom = Write(dir, "custom.json", CustomRegionResults().dump(2));
  r = test::RunCli("check --baseline " + base + " --results " + custom + " --junit " + dir +
                   "/regions.xml");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err, "avatar-eval: error: " + base + " and " + custom +
                       " are not the same evaluation: differs in scheme (see the table; --allow "
                       "to compare anyway)\n");
  EXPECT_NE(r.out.find("check: INCOMPARABLE"), std::string::npos) << r.out;
  EXPECT_NE(ReadAll(dir + "/regions.xml").find("name=\"scheme/settings.regions\""),
            std::string::npos);
  r = test::RunCli("check --baseline " + base + " --results " + custom + " --allow scheme");
  EXPECT_EQ(r.code, 0) << r.err;  // the regions both have (all) and the others are unchanged
  EXPECT_NE(r.out.find("ALLOWED DIFFERENCES (--allow scheme)"), std::string::npos) << r.out;
  EXPECT_EQ(test::RunCli("check --baseline " + custom + " --results " + custom).code, 0);
}

}  // namespace
}  // namespace ae
