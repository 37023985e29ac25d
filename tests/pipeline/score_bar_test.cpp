// The scoring bar on the demo test set (every demo sequence, a 1 s window
// with speech): GT against itself is exact with both detectors, each
// degradation family is monotone, and the image detector ranks the degraded
// predictions like the oracle (Spearman >= 0.9). Slow: ~8k frames rendered.
// One ScoreSession per (avatar, detector) scores all of its items.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "metrics/summary.h"
#include "pipeline/scoring/score_job.h"
#include "pipeline/scoring/score_session.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

const std::vector<std::string> kSequences = {"amara_descriptive", "amara_conversation",
                                             "kenji_descriptive", "kenji_conversation",
                                             "lukas_descriptive", "lukas_conversation"};
const std::vector<std::string> kDegraded = {
    "delay_40ms", "delay_80ms", "delay_160ms", "smooth_s2",    "smooth_s4", "smooth_s8",
    "noise_0.02", "noise_0.05", "noise_0.10",  "frozen_upper", "mean_face"};
const std::vector<std::vector<std::string>> kFamilies = {
    {"delay_40ms", "delay_80ms", "delay_160ms"},
    {"smooth_s2", "smooth_s4", "smooth_s8"},
    {"noise_0.02", "noise_0.05", "noise_0.10"}};
constexpr const char* kWindow = "600:700";

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }

double Value(const std::vector<MetricValue>& ms, const std::string& name) {
  for (const MetricValue& m : ms)
    if (m.name == name) return m.value;
  ADD_FAILURE() << "no metric " << name;
  return NAN;
}

// One scoring session per (avatar, detector), as a batch run keeps them.
using Sessions = std::map<std::string, std::unique_ptr<ScoreSession>>;

// Pooled metrics of `model` over the test set with `detector`.
std::vector<MetricValue> ScoreModel(const std::string& model, const std::string& detector,
                                    const std::string& cache, Sessions* sessions) {
  std::vector<SequenceScore> seqs;
  SummaryOptions summary;
  summary.bootstrap.resamples = 0;
  for (const std::string& id : kSequences) {
    ScoreJobOptions o;
    o.avatar = id.substr(0, id.find('_'));
    o.gt = Demo("gt/" + id + ".npy");
    o.pred = model == "copy" ? o.gt : Demo("predictions/" + model + "/" + id + ".npy");
    o.frames = kWindow;
    o.detector = detector;
    o.cache_dir = cache;
    o.summary = summary;
    std::unique_ptr<ScoreSession>& session = (*sessions)[o.avatar + " " + detector];
    if (!session) session = std::make_unique<ScoreSession>(o);
    ScoreJobResult r = session->Score(o);
    seqs.push_back(std::move(r.results.sequences[0]));
  }
  std::vector<const SequenceScore*> ptrs;
  for (const SequenceScore& s : seqs) ptrs.push_back(&s);
  return Summarize(ptrs, summary);
}

// Ranks with ties averaged; Spearman = Pearson correlation of the ranks.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<size_t> idx(v.size());
  for (size_t i = 0; i < v.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    for (size_t k = i; k <= j; ++k) r[idx[k]] = (i + j) / 2.0 + 1;
    i = j + 1;
  }
  return r;
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  double ma = 0, mb = 0;
  for (size_t i = 0; i < ra.size(); ++i) ma += ra[i], mb += rb[i];
  ma /= ra.size();
  mb /= rb.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(ScoreBar, DemoTestSet) {
  const std::string cache = test::FreshTmpDir("bar") + "/cache";
  std::map<std::string, std::map<std::string, std::vector<MetricValue>>> scores;
  for (const char* detector : {"oracle", "image"}) {
    Sessions sessions;
    scores[detector]["copy"] = ScoreModel("copy", detector, cache, &sessions);
    for (const std::string& m : kDegraded)
      scores[detector][m] = ScoreModel(m, detector, cache, &sessions);
  }

  std::printf("\nDemo test set (%zu sequences, frames %s each), pooled:\n", kSequences.size(),
              kWindow);
  std::printf(
      "| model | oracle all (px^2) | oracle mouth (px^2) | oracle F1 | image all (px^2) | "
      "image mouth (px^2) | image F1 |\n|---|---|---|---|---|---|---|\n");
  std::vector<std::string> rows = {"copy"};
  rows.insert(rows.end(), kDegraded.begin(), kDegraded.end());
  for (const std::string& m : rows) {
    const auto& o = scores["oracle"][m];
    const auto& i = scores["image"][m];
    std::printf("| %s | %.4g | %.4g | %.3f | %.4g | %.4g | %.3f |\n", m.c_str(),
                Value(o, "all.mse_px2"), Value(o, "mouth.mse_px2"), Value(o, "lip_closure.f1"),
                Value(i, "all.mse_px2"), Value(i, "mouth.mse_px2"), Value(i, "lip_closure.f1"));
  }

  // GT against itself: exact with both detectors.
  for (const char* detector : {"oracle", "image"}) {
    for (const MetricValue& v : scores[detector]["copy"]) {
      if (v.better == "lower" || v.better == "zero") {
        EXPECT_EQ(v.value, 0.0) << detector << " " << v.name;
      } else if (v.better == "higher") {
        EXPECT_EQ(v.value, 1.0) << detector << " " << v.name;
      }
    }
  }

  // Monotone families: more delay, smoothing or noise -> larger error.
  for (const char* detector : {"oracle", "image"}) {
    for (const char* metric : {"all.mse_px2", "mouth.mse_px2"}) {
      for (const auto& family : kFamilies) {
        for (size_t k = 1; k < family.size(); ++k)
          EXPECT_GT(Value(scores[detector][family[k]], metric),
                    Value(scores[detector][family[k - 1]], metric))
              << detector << " " << metric << ": " << family[k] << " vs " << family[k - 1];
        EXPECT_GT(Value(scores[detector][family[0]], metric), 0.0) << detector << " " << family[0];
      }
    }
  }

  // The image detector ranks the degraded predictions like the oracle.
  for (const char* metric : {"all.mse_px2", "mouth.mse_px2"}) {
    std::vector<double> a, b;
    for (const std::string& m : kDegraded) {
      a.push_back(Value(scores["oracle"][m], metric));
      b.push_back(Value(scores["image"][m], metric));
    }
    const double rho = Spearman(a, b);
    std::printf("Spearman(image, oracle) over %zu degraded predictions, %s: %.4f\n",
                kDegraded.size(), metric, rho);
    EXPECT_GE(rho, 0.9) << metric;
  }
}

}  // namespace
}  // namespace ae
