#include "metrics/table.h"

#include <gtest/gtest.h>

#include <cmath>

#include "decoder/error.h"
#include "metrics/frame_record.h"

namespace ae {
namespace {

MetricValue M(const std::string& name, double value, const std::string& unit,
              const std::string& better) {
  MetricValue m;
  m.name = name;
  m.value = value;
  m.unit = unit;
  m.better = better;
  return m;
}

MetricValue WithCi(MetricValue m, double lo, double hi) {
  m.has_ci = true;
  m.ci_low = lo;
  m.ci_high = hi;
  return m;
}

std::vector<TableRow> TwoRows() {
  TableRow a{"Ours & co_1, \"v2\"",
             {WithCi(M("mouth.mse_px2", 18.4236, "px^2", "lower"), 17.1, 19.85),
              M("lip_closure.f1", 0.5214, "1", "higher"), M("geometry.fdd_mm", -0.2, "mm", "zero"),
              M("frames.scored", 1200, "frames", "none")}};
  TableRow b{
      "base|line 50% #2 {x}$",
      {M("frames.scored", 800, "frames", "none"),
       WithCi(M("mouth.mse_px2", 20.64, "px^2", "lower"), 19.2, 22.01),
       M("lip_closure.f1", std::nan(""), "1", "higher"), M("geometry.fdd_mm", 0.05, "mm", "zero")}};
  return {a, b};
}

TableOptions Options(const std::string& format) {
  TableOptions o;
  o.format = format;
  o.columns = {"mouth.mse_px2", "lip_closure.f1", "nose.mse_px2", "geometry.fdd_mm",
               "frames.scored"};
  o.title = "Table 1";
  return o;
}

TEST(RenderTable, Markdown) {
  EXPECT_EQ(RenderTable(TwoRows(), Options("md")),
            "### Table 1\n"
            "\n"
            "|  | mouth (px\u00b2) | lip closure F1 | nose (px\u00b2) | geometry FDD (mm) | frames "
            "scored "
            "(frames) |\n"
            "| --- | ---: | ---: | ---: | ---: | ---: |\n"
            "| Ours & co_1, \"v2\" | **18.4** [17.1, 19.9] | 0.521 | - | -0.2 | 1200 |\n"
            "| base\\|line 50% #2 {x}$ | 20.6 [19.2, 22] | - | - | **0.05** | 800 |\n");
  TableOptions o = Options("md");
  o.intervals = false;
  o.title.clear();
  o.digits = 5;
  o.columns = {"mouth.mse_px2"};
  EXPECT_EQ(RenderTable(TwoRows(), o),
            "|  | mouth (px\u00b2) |\n"
            "| --- | ---: |\n"
            "| Ours & co_1, \"v2\" | **18.424** |\n"
            "| base\\|line 50% #2 {x}$ | 20.64 |\n");
}

TEST(RenderTable, Csv) {
  EXPECT_EQ(RenderTable(TwoRows(), Options("csv")),
            "label,mouth.mse_px2,mouth.mse_px2_ci_low,mouth.mse_px2_ci_high,lip_closure.f1,"
            "nose.mse_px2,geometry.fdd_mm,frames.scored\r\n"
            "\"Ours & co_1, \"\"v2\"\"\",18.4,17.1,19.9,0.521,,-0.2,1200\r\n"
            "base|line 50% #2 {x}$,20.6,19.2,22,,,0.05,800\r\n");
}

TEST(RenderTable, Latex) {
  EXPECT_EQ(
      RenderTable(TwoRows(), Options("latex")),
      "\\begin{table}\n"
      "\\centering\n"
      "\\caption{Table 1}\n"
      "\\begin{tabular}{lrrrrr}\n"
      "\\toprule\n"
      " & mouth [px$^2$] & lip closure F1 & nose [px$^2$] & geometry FDD [mm] & frames scored "
      "[frames] \\\\\n"
      "\\midrule\n"
      "Ours \\& co\\_1, \"v2\" & \\textbf{18.4} [17.1, 19.9] & 0.521 & - & -0.2 & 1200 \\\\\n"
      "base|line 50\\% \\#2 \\{x\\}\\$ & 20.6 [19.2, 22] & - & - & \\textbf{0.05} & 800 "
      "\\\\\n"
      "\\bottomrule\n"
      "\\end{tabular}\n"
      "\\end{table}\n");
  TableOptions o = Options("latex");
  o.title.clear();
  o.columns = {"lip_closure.f1"};
  EXPECT_EQ(RenderTable(TwoRows(), o),
            "\\begin{tabular}{lr}\n"
            "\\toprule\n"
            " & lip closure F1 \\\\\n"
            "\\midrule\n"
            "Ours \\& co\\_1, \"v2\" & 0.521 \\\\\n"
            "base|line 50\\% \\#2 \\{x\\}\\$ & - \\\\\n"
            "\\bottomrule\n"
            "\\end{tabular}\n");
}

TEST(RenderTable, DefaultColumnsAndTies) {
  TableRow a{
      "a",
      {M("eyebrows.mse_px2", 4.271, "px^2", "lower"), M("lip_closure.f1", 0.557, "1", "higher")}};
  TableRow b{
      "b",
      {M("eyebrows.mse_px2", 4.269, "px^2", "lower"), M("lip_closure.f1", 0.569, "1", "higher")}};
  TableOptions o;
  // 4.271 and 4.269 both print as 4.27: both are the best.
  EXPECT_EQ(RenderTable({a, b}, o),
            "|  | eyebrows (px\u00b2) | eyes (px\u00b2) | nose (px\u00b2) | mouth (px\u00b2) | all "
            "(px\u00b2) | lip closure F1 |\n"
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n"
            "| a | **4.27** | - | - | - | - | 0.557 |\n"
            "| b | **4.27** | - | - | - | - | **0.569** |\n");
}

TEST(RenderTable, Validate) {
  TableOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.format = "html";
  EXPECT_EQ(o.Validate(), "format = \"html\": must be md, csv or latex");
  try {
    RenderTable({}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
  }
  o = TableOptions();
  o.digits = 0;
  EXPECT_EQ(o.Validate(), "digits = 0: must be in [1, 17]");
  o = TableOptions();
  o.columns.clear();
  EXPECT_EQ(o.Validate(), "columns = (none): must name at least one metric");
  o = TableOptions();
  o.columns = {"a", ""};
  EXPECT_EQ(o.Validate(), "columns[1] = \"\": must be a metric name");
}

TEST(RegionTableColumns, PapersTableForThePapersRegionsElseEveryRegion) {
  EXPECT_EQ(RegionTableColumns(PaperRegionsWithAll()), TableOptions{}.columns);
  const std::vector<std::string> custom = {"brow_l.mse_px2", "lips_inner.mse_px2", "cheeks.mse_px2",
                                           "all.mse_px2", "lip_closure.f1"};
  EXPECT_EQ(RegionTableColumns({"brow_l", "lips_inner", "cheeks", "all"}), custom);
  // The paper's regions in another order are another list: every region shows.
  const std::vector<std::string> reordered = {"mouth.mse_px2", "eyebrows.mse_px2", "eyes.mse_px2",
                                              "nose.mse_px2",  "jaw.mse_px2",      "all.mse_px2",
                                              "lip_closure.f1"};
  EXPECT_EQ(RegionTableColumns({"mouth", "eyebrows", "eyes", "nose", "jaw", "all"}), reordered);
  TableOptions o;
  o.columns = RegionTableColumns({"brow_l", "all"});
  EXPECT_EQ(RenderTable({TableRow{"m", {M("brow_l.mse_px2", 1.5, "px^2", "lower")}}}, o),
            "|  | brow l (px²) | all (px²) | lip closure F1 |\n"
            "| --- | ---: | ---: | ---: |\n"
            "| m | 1.5 | - | - |\n");
}

}  // namespace
}  // namespace ae
