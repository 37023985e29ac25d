#include "pipeline/reports/compare_job.h"

#include <cmath>
#include <cstdio>

#include "decoder/error.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "metrics/summary.h"

namespace ae {
namespace {

std::string Num(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

}  // namespace

std::string CompareJobOptions::Validate() const {
  if (a.empty() || b.empty()) return "A.json B.json: two results files are required";
  if (format != "md" && format != "csv") return "--format = '" + format + "': must be md or csv";
  return "";
}

std::string RunCompareJob(const CompareJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  const Results ra = ReadResults(o.a), rb = ReadResults(o.b);
  if (ra.settings.summary.regions != rb.settings.summary.regions)
    throw InputError("compare: " + o.a + " has the regions " +
                     RegionListText(ra.settings.summary.regions) + ", " + o.b + " has " +
                     RegionListText(rb.settings.summary.regions) +
                     ": a paired comparison needs one region list");
  std::vector<const SequenceScore*> sa, sb;
  for (const SequenceScore& s : ra.sequences) sa.push_back(&s);
  for (const SequenceScore& s : rb.sequences) sb.push_back(&s);
  const std::vector<MetricValue> va = Summarize(sa, ra.settings.summary);
  const std::vector<MetricValue> vb = Summarize(sb, ra.settings.summary);
  const std::vector<MetricValue> diff = PairedDifference(sa, sb, ra.settings.summary);
  std::string out;
  const bool md = o.format == "md";
  if (md) {
    out += "Paired comparison: B = " + rb.model + " minus A = " + ra.model +
           " (95% block-bootstrap interval of the difference)\n\n";
    out += "| metric | unit | A | B | B - A | 95% CI | significant |\n";
    out += "|---|---|---|---|---|---|---|\n";
  } else {
    out += "metric,unit,a,b,diff,ci_low,ci_high,significant\n";
  }
  for (const MetricValue& d : diff) {
    const MetricValue* a = nullptr;
    const MetricValue* b = nullptr;
    for (const MetricValue& m : va)
      if (m.name == d.name) a = &m;
    for (const MetricValue& m : vb)
      if (m.name == d.name) b = &m;
    const bool sig = d.has_ci && (d.ci_low > 0 || d.ci_high < 0);
    const std::string ci = d.has_ci ? "[" + Num(d.ci_low) + ", " + Num(d.ci_high) + "]" : "-";
    if (md)
      out += "| " + d.name + " | " + d.unit + " | " + Num(a ? a->value : NAN) + " | " +
             Num(b ? b->value : NAN) + " | " + Num(d.value) + " | " + ci + " | " +
             (d.has_ci ? (sig ? "yes" : "no") : "-") + " |\n";
    else
      out += d.name + "," + d.unit + "," + Num(a ? a->value : NAN) + "," + Num(b ? b->value : NAN) +
             "," + Num(d.value) + "," + (d.has_ci ? Num(d.ci_low) + "," + Num(d.ci_high) : ",") +
             "," + (d.has_ci ? (sig ? "yes" : "no") : "") + "\n";
  }
  return out;
}

}  // namespace ae
