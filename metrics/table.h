// Tables in the layout of the paper's Tables 1-4: rows = models or
// conditions, columns = metrics (by default eyebrows, eyes, nose, mouth, all
// landmark MSE in px^2 and the lip-closure F1), rendered as Markdown, CSV or
// LaTeX. Tables are rendered from stored metric values, never recomputed.
#pragma once

#include <string>
#include <vector>

#include "metrics/summary.h"

namespace ae {

struct TableRow {
  std::string label;                 // e.g. the model name, or "amara / descriptive"
  std::vector<MetricValue> metrics;  // looked up by name (first match); absent or NaN
                                     // prints "-" (md, latex) or an empty field (csv)
};

struct TableOptions {
  std::string format = "md";  // "md", "csv" or "latex"
  std::vector<std::string> columns = {"eyebrows.mse_px2", "eyes.mse_px2", "nose.mse_px2",
                                      "mouth.mse_px2",    "all.mse_px2",  "lip_closure.f1"};
  int digits = 3;         // significant digits for values (counts print as integers)
  bool intervals = true;  // print "value [lo, hi]" where an interval exists (md, latex);
                          // CSV always has separate _ci_low/_ci_high columns
  std::string title;      // caption (latex) / heading line (md); empty = none
  std::string Validate() const;
};

// The default columns for results of `regions` (SummaryOptions::regions,
// "all" last): for the paper's regions (PaperRegionsWithAll()) the paper's
// Table 1 (TableOptions::columns: eyebrows, eyes, nose, mouth, all MSE and
// lip-closure F1; our jaw is left out as the paper has none); for any other
// list R.mse_px2 of every region in order, "all" included, then
// lip_closure.f1.
std::vector<std::string> RegionTableColumns(const std::vector<std::string>& regions);

// Header cells name the region and the unit, e.g. "mouth (px²)" in Markdown,
// "mouth [px$^2$]" in LaTeX, "mouth.mse_px2" in CSV. A header is the metric
// name in words: "mse" and the unit suffix dropped, "_" as spaces, acronyms
// in capitals ("lip closure F1", "geometry LVE max (mm)"); the unit comes from
// the first row holding the metric, else from the name's suffix, and "1" is
// not shown. Values print with printf("%.*g", digits) (counts, i.e. better
// "none", as integers), intervals as "value [lo, hi]". The best value of each
// column per its `better` ("lower", "higher", "zero"), compared as printed so
// ties are all marked, is bold in md (**) and latex (\textbf) when the column
// has at least two values. Markdown: a pipe table, "|" in labels escaped, the
// title as a "### " heading. LaTeX: a booktabs tabular (\toprule, \midrule,
// \bottomrule) with & % $ # _ { } \ ~ ^ [ ] escaped in labels, inside a table
// with \caption when there is a title. CSV: RFC 4180 (CRLF line ends, fields
// with , " CR or LF quoted), columns "label", then per metric its value and,
// when any row has an interval for it, NAME_ci_low and NAME_ci_high; no
// title. Throws ae::Error(kUsage) when the options are invalid (Validate():
// "" when valid, else one line naming the field, its value and the
// constraint).
std::string RenderTable(const std::vector<TableRow>& rows, const TableOptions& options);

// Text for one Markdown table cell (GitHub-flavoured): '|' escaped as "\|",
// CR and LF as spaces, so the text cannot end or split the row.
std::string MdEscape(const std::string& s);

}  // namespace ae
