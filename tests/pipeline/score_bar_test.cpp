// The scoring bar on the demo test set (every demo sequence, a 1 s window
// with speech): GT against itself is exact with both detectors, each
// degradation family is monotone, and the image detector ranks the degraded
// predictions like the oracle (Spearman >= 0.9). Slow: ~8k frames rendered.
// The same for the neural demo avatar (ScoreBar.NeuralDemo).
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

using Scores = std::map<std::string, std::map<std::string, std::vector<MetricValue>>>;

// The bar on scores[detector][model] ("copy" and `degraded`): prints the
// table; GT against itself is exact with both detectors; every family is
// monotone (more delay, smoothing or noise -> larger error) with both; the
// image detector ranks the degraded predictions like the oracle.
void CheckTheBar(Scores& scores, const std::vector<std::string>& degraded,
                 const std::vector<std::vector<std::string>>& families) {
  std::printf(
      "| model | oracle all (px^2) | oracle mouth (px^2) | oracle F1 | image all (px^2) | "
      "image mouth (px^2) | image F1 |\n|---|---|---|---|---|---|---|\n");
  std::vector<std::string> rows = {"copy"};
  rows.insert(rows.end(), degraded.begin(), degraded.end());
  for (const std::string& m : rows) {
    const auto& o = scores["oracle"][m];
    const auto& i = scores["image"][m];
    std::printf("| %s | %.4g | %.4g | %.3f | %.4g | %.4g | %.3f |\n", m.c_str(),
                Value(o, "all.mse_px2"), Value(o, "mouth.mse_px2"), Value(o, "lip_closure.f1"),
                Value(i, "all.mse_px2"), Value(i, "mouth.mse_px2"), Value(i, "lip_closure.f1"));
  }
  for (const char* detector : {"oracle", "image"}) {
    for (const MetricValue& v : scores[detector]["copy"]) {
      if (v.better == "lower" || v.better == "zero") {
        EXPECT_EQ(v.value, 0.0) << detector << " " << v.name;
      } else if (v.better == "higher") {
        EXPECT_EQ(v.value, 1.0) << detector << " " << v.name;
      }
    }
  }
  for (const char* detector : {"oracle", "image"}) {
    for (const char* metric : {"all.mse_px2", "mouth.mse_px2"}) {
      for (const auto& family : families) {
        for (size_t k = 1; k < family.size(); ++k)
          EXPECT_GT(Value(scores[detector][family[k]], metric),
                    Value(scores[detector][family[k - 1]], metric))
              << detector << " " << metric << ": " << family[k] << " vs " << family[k - 1];
        EXPECT_GT(Value(scores[detector][family[0]], metric), 0.0) << detector << " " << family[0];
      }
    }
  }
  for (const char* metric : {"all.mse_px2", "mouth.mse_px2"}) {
    std::vector<double> a, b;
    for (const std::string& m : degraded) {
      a.push_back(Value(scores["oracle"][m], metric));
      b.push_back(Value(scores["image"][m], metric));
    }
    const double rho = Spearman(a, b);
    std::printf("Spearman(image, oracle) over %zu degraded predictions, %s: %.4f\n",
                degraded.size(), metric, rho);
    EXPECT_GE(rho, 0.9) << metric;
  }
}

// scores[detector][model] for "copy" and `degraded` with both detectors, one
// set of sessions per detector; `score` is ScoreModel or ScoreNeuralModel.
Scores ScoreAll(const std::vector<std::string>& degraded,
                std::vector<MetricValue> (*score)(const std::string&, const std::string&,
                                                  const std::string&, Sessions*),
                const std::string& cache) {
  Scores scores;
  for (const char* detector : {"oracle", "image"}) {
    Sessions sessions;
    scores[detector]["copy"] = score("copy", detector, cache, &sessions);
    for (const std::string& m : degraded)
      scores[detector][m] = score(m, detector, cache, &sessions);
  }
  return scores;
}

TEST(ScoreBar, DemoTestSet) {
  const std::string cache = test::FreshTmpDir("bar") + "/cache";
  Scores scores = ScoreAll(kDegraded, ScoreModel, cache);

  std::printf("\nDemo test set (%zu sequences, frames %s each), pooled:\n", kSequences.size(),
              kWindow);
  CheckTheBar(scores, kDegraded, kFamilies);
}

// The neural demo (issue 13 bar): amara_dam, the trained DAM-style decoder,
// on the demo GT encoded into its codes, degraded in code space
// (CodeDemoModels). GT against itself is exact with both detectors, and the
// image detector trained for the avatar's renders ranks the degradations like
// the oracle (Spearman >= 0.9).
const std::vector<std::string> kCodeDegraded = {
    "delay_40ms", "delay_80ms", "delay_160ms", "smooth_s2",  "smooth_s4",
    "smooth_s8",  "noise_0.25", "noise_0.50",  "noise_1.00", "mean_face"};
const std::vector<std::vector<std::string>> kCodeFamilies = {
    {"delay_40ms", "delay_80ms", "delay_160ms"},
    {"smooth_s2", "smooth_s4", "smooth_s8"},
    {"noise_0.25", "noise_0.50", "noise_1.00"}};
constexpr const char* kNeuralWindow = "30:230";

std::vector<MetricValue> ScoreNeuralModel(const std::string& model, const std::string& detector,
                                          const std::string& cache, Sessions* sessions) {
  const std::string id = "amara_dam_conversation";
  ScoreJobOptions o;
  o.avatar = "amara_dam";
  o.gt = std::string(AE_ASSET_DIR) + "/neural_demo/gt/" + id + ".npy";
  o.pred = model == "copy" ? o.gt
                           : std::string(AE_ASSET_DIR) + "/neural_demo/predictions/" + model + "/" +
                                 id + ".npy";
  o.frames = kNeuralWindow;
  o.detector = detector;
  // The image detector: amara_dam.kazemi.dat beside the descriptor, by default.
  o.cache_dir = cache;
  o.summary.bootstrap.resamples = 0;
  std::unique_ptr<ScoreSession>& session = (*sessions)[detector];
  if (!session) session = std::make_unique<ScoreSession>(o);
  ScoreJobResult r = session->Score(o);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  std::vector<const SequenceScore*> ptrs = {&r.results.sequences[0]};
  return Summarize(ptrs, o.summary);
}

TEST(ScoreBar, NeuralDemo) {
  const std::string cache = test::FreshTmpDir("neural_bar") + "/cache";
  Scores scores = ScoreAll(kCodeDegraded, ScoreNeuralModel, cache);
  std::printf("\nNeural demo (amara_dam, frames %s of the encoded window):\n", kNeuralWindow);
  CheckTheBar(scores, kCodeDegraded, kCodeFamilies);
  // The window has closed and open frames, so closure F1 can tell (it could
  // not while the template's upper inner lip learnt the lower lip's motion).
  const double closed = Value(scores["oracle"]["copy"], "lip_closure.gt_closed_frames");
  EXPECT_GT(closed, 0.0);
  EXPECT_LT(closed, 200.0);
  EXPECT_LT(Value(scores["oracle"]["delay_160ms"], "lip_closure.f1"), 0.95);
}

}  // namespace
}  // namespace ae
