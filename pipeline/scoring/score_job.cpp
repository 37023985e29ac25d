#include "pipeline/scoring/score_job.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "metrics/table.h"
#include "pipeline/scoring/frame_landmarks.h"

namespace ae {

namespace {

const MetricValue* Find(const std::vector<MetricValue>& ms, const std::string& name) {
  for (const MetricValue& m : ms)
    if (m.name == name) return &m;
  return nullptr;
}

std::string Value(const std::vector<MetricValue>& ms, const std::string& name, int digits = 4) {
  const MetricValue* m = Find(ms, name);
  if (!m || !std::isfinite(m->value)) return "-";
  char buf[96];
  if (m->has_ci)
    std::snprintf(buf, sizeof(buf), "%.*g [%.*g, %.*g]", digits, m->value, digits, m->ci_low,
                  digits, m->ci_high);
  else
    std::snprintf(buf, sizeof(buf), "%.*g", digits, m->value);
  return buf;
}

}  // namespace

std::string ScoreSummaryText(const ScoreJobResult& result) {
  const Results& r = result.results;
  const std::vector<MetricValue>& ms = result.pooled;
  std::string out;
  TableOptions t;
  t.columns = RegionTableColumns(r.settings.summary.regions);
  t.intervals = false;
  t.title = "Landmark error (MSE, px^2, " + r.settings.detector + " detector, " +
            std::to_string(r.settings.width) + "x" + std::to_string(r.settings.height) + ", " +
            std::to_string(r.settings.spp) + " spp) and lip-closure F1";
  out += RenderTable({TableRow{r.model, ms}}, t);
  out += "\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%-10s %-34s %-34s %-34s %s\n", "region", "MSE (px^2) [95% CI]",
                "RMSE (px) [95% CI]", "mean distance (px) [95% CI]", "excluded");
  out += line;
  for (const std::string& region : r.settings.summary.regions) {
    std::snprintf(line, sizeof(line), "%-10s %-34s %-34s %-34s %s\n", region.c_str(),
                  Value(ms, region + ".mse_px2").c_str(), Value(ms, region + ".rmse_px").c_str(),
                  Value(ms, region + ".mean_dist_px").c_str(),
                  Value(ms, region + ".excluded").c_str());
    out += line;
  }
  if (!r.settings.summary.closure_measured) {
    out += "lip closure: not measured (scheme " + r.settings.scheme +
           " has no inner-lip pairs; the table's lip closure column is empty)\n";
  } else {
    out += "lip closure (frames): F1 " + Value(ms, "lip_closure.f1") + ", precision " +
           Value(ms, "lip_closure.precision") + ", recall " + Value(ms, "lip_closure.recall") +
           "; closed frames GT " + Value(ms, "lip_closure.gt_closed_frames") + ", prediction " +
           Value(ms, "lip_closure.pred_closed_frames") + "\n";
    out += "lip closure (events, +-" + std::to_string(r.settings.summary.event_tolerance_frames) +
           " frames): F1 " + Value(ms, "lip_closure.event_f1") + ", precision " +
           Value(ms, "lip_closure.event_precision") + ", recall " +
           Value(ms, "lip_closure.event_recall") + "\n";
  }
  out += "geometry: lip vertex error max L2^2 " + Value(ms, "geometry.lve_max_sq_mm2") +
         " mm^2, max L2 " + Value(ms, "geometry.lve_max_mm") + " mm, centred max L2 " +
         Value(ms, "geometry.lve_centred_max_mm") + " mm; mean vertex error " +
         Value(ms, "geometry.mve_mm") + " mm; upper-face dynamics deviation " +
         Value(ms, "geometry.fdd_mm") + " mm (abs " + Value(ms, "geometry.fdd_abs_mm") + " mm)\n";
  out += "landmarks: scheme " + r.settings.scheme + ", anchors from " +
         (r.settings.landmark_anchors == "extras"
              ? std::string("the glTF extras")
              : r.settings.landmark_anchors + " " + r.settings.anchors_file) +
         "; vertex sets from " + r.settings.vertex_sets + "\n";
  std::snprintf(line, sizeof(line),
                "%ld frames in %.1f s (%.1f frames/s, %d workers%s); per frame and worker: decode "
                "%.2f ms, render %.2f ms (refit %.2f), landmarks %.2f ms, metrics %.2f ms\n",
                result.frames, result.seconds,
                result.seconds > 0 ? result.frames / result.seconds : 0.0, result.workers,
                result.gt_from_cache ? ", GT landmarks from cache" : "", result.timings.decode_ms,
                result.timings.render_ms, result.timings.refit_ms, result.timings.detect_ms,
                result.timings.metrics_ms);
  out += line;
  if (result.timings.traced_fraction > 0) {
    std::snprintf(line, sizeof(line), "pixels traced: %.1f%% of each frame (%s)",
                  100.0 * result.timings.traced_fraction,
                  result.timings.traced_fraction < 1 ? "on demand, as the detector reads them"
                                                     : "full frames");
    out += line;
    if (TrackIntervalOf(r.settings.detector_id) > 1) {
      std::snprintf(line, sizeof(line), "; %.1f%% of the frames tracked from the previous one",
                    100.0 * result.timings.tracked_fraction);
      out += line;
    }
    out += "\n";
  }
  return out;
}

}  // namespace ae
