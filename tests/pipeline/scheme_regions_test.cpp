// Metrics per the landmark scheme's own regions, on small synthetic results
// (no renders): tables get a column per region in report order, merge and
// compare refuse other region lists naming both files and lists. The
// scheme's own rules are in tests/landmarks/scheme_test.cpp, the stages end
// to end in scheme_regions_cli_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/batch/merge_job.h"
#include "pipeline/reports/compare_job.h"
#include "pipeline/reports/table_job.h"
#include "tests/pipeline/scheme_regions_util.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::kSplit;
using test::ReadJson;
using test::Synthetic;
using test::WithAll;
using test::WriteSynthetic;

TEST(SchemeRegions, ThePapersOrderIsTheSameInLandmarksAndMetrics) {
  EXPECT_EQ(PaperRegionOrder(), PaperRegionNames());
}

TEST(SchemeRegions, TableShowsOneColumnPerRegionInReportOrder) {
  const std::string dir = test::FreshTmpDir("regions_table");
  const std::string custom = WriteSynthetic(Synthetic(WithAll(kSplit), "split"), dir + "/c");
  TableJobOptions o;
  o.results = {custom};
  o.table.intervals = false;
  std::string md = RunTableJob(o);
  EXPECT_EQ(md.substr(0, md.find('\n')),
            "|  | brow l (px\u00b2) | brow r (px\u00b2) | eye l (px\u00b2) | eye r (px\u00b2) | "
            "nose (px\u00b2) | lips outer (px\u00b2) | lips inner (px\u00b2) | jaw (px\u00b2) | "
            "all (px\u00b2) | lip closure F1 |");
  o.table.format = "csv";
  const std::string csv = RunTableJob(o);
  EXPECT_EQ(csv.substr(0, csv.find('\r')),
            "label,brow_l.mse_px2,brow_r.mse_px2,eye_l.mse_px2,eye_r.mse_px2,nose.mse_px2,"
            "lips_outer.mse_px2,lips_inner.mse_px2,jaw.mse_px2,all.mse_px2,lip_closure.f1");
  // brow_r (k = 1): 2 landmarks, 4 (t + 1) px^2 per frame: 4 * 55 / 20 = 11.
  EXPECT_NE(csv.find("split,5.5,11,"), std::string::npos) << csv;
  // Beside a file of the paper's regions: every region of either, first
  // appearance first, "all" last; cells a file lacks are empty.
  const std::string paper = WriteSynthetic(Synthetic(PaperRegionsWithAll(), "paper"), dir + "/p");
  o.results = {paper, custom};
  const std::string both = RunTableJob(o);
  EXPECT_EQ(both.substr(0, both.find('\r')),
            "label,eyebrows.mse_px2,eyes.mse_px2,nose.mse_px2,mouth.mse_px2,jaw.mse_px2,"
            "brow_l.mse_px2,brow_r.mse_px2,eye_l.mse_px2,eye_r.mse_px2,lips_outer.mse_px2,"
            "lips_inner.mse_px2,all.mse_px2,lip_closure.f1");
  EXPECT_NE(both.find("\r\nsplit,,,"), std::string::npos) << both;
  // The paper's regions alone: the paper's Table 1 as before; --columns wins.
  o.results = {paper};
  o.table.format = "md";
  md = RunTableJob(o);
  EXPECT_EQ(md.substr(0, md.find('\n')),
            "|  | eyebrows (px\u00b2) | eyes (px\u00b2) | nose (px\u00b2) | mouth (px\u00b2) | all "
            "(px\u00b2) | lip closure F1 |");
  o.results = {custom};
  o.columns = {"lips_inner.rmse_px"};
  md = RunTableJob(o);
  EXPECT_EQ(md.substr(0, md.find('\n')), "|  | lips inner RMSE (px) |");
}

TEST(SchemeRegions, MergeAndCompareRefuseOtherRegionListsNamingBothFiles) {
  const std::string dir = test::FreshTmpDir("regions_merge");
  const std::string a = WriteSynthetic(Synthetic(WithAll(kSplit), "m", 0, 5), dir + "/a");
  const std::string b = WriteSynthetic(Synthetic(WithAll(kSplit), "m", 5, 10), dir + "/b");
  const std::string p = WriteSynthetic(Synthetic(PaperRegionsWithAll(), "m", 5, 10), dir + "/p");
  MergeJobOptions o;
  o.results = {a, b};
  o.out = dir + "/ab";
  const MergeJobResult r = RunMergeJob(o);
  EXPECT_EQ(r.frames, 10);
  const Results merged = ReadResults(r.results_json);
  EXPECT_EQ(merged.settings.summary.regions, WithAll(kSplit));
  EXPECT_EQ(ReadJson(r.results_json)["settings"]["regions"], json(kSplit));
  o.results = {a, p};
  o.out = dir + "/ap";
  try {
    RunMergeJob(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()),
              "merge: " + p + " has the regions [eyebrows, eyes, nose, mouth, jaw, all], " + a +
                  " has [brow_l, brow_r, eye_l, eye_r, nose, lips_outer, lips_inner, jaw, all]: "
                  "results of different region lists do not merge");
  }
  EXPECT_FALSE(fs::exists(dir + "/ap"));
  CompareJobOptions c;
  c.a = b;
  c.b = p;
  try {
    RunCompareJob(c);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("compare: " + b + " has the regions [brow_l"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ae
