#include "pipeline/jobs/bench_landmarks_job.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "pipeline/io/progress.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/scoring/frame_landmarks.h"

namespace ae {
namespace {

struct Acc {
  std::map<std::string, double> sq, dist;
  std::map<std::string, long> n;
  long tp = 0, fp = 0, fn = 0, tn = 0;
  double ms = 0;
};

// The closure rule `score` applies (metrics/frame_record.h LipGap: the
// largest signed inner-lip gap along the nose-to-mouth direction, crossed
// lips closed); an undetermined gap (NaN: a lip point invisible) is open.
bool Closed(const LandmarkRegions& regions, const float* xy, const uint8_t* vis, float tol) {
  LandmarkFrame f;
  f.xy = xy;
  f.visibility = vis;
  return LipGap(regions, f) <= tol;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

// The bench's columns: the paper's regions jaw first, as the bench has
// always shown them; any other scheme's regions in its report order; "all".
std::vector<std::string> RegionNames(const LandmarkScheme& scheme) {
  std::vector<std::string> names =
      scheme.regions == PaperRegionOrder()
          ? std::vector<std::string>{"jaw", "eyebrows", "eyes", "nose", "mouth"}
          : scheme.regions;
  names.push_back("all");
  return names;
}

// The pooled bar of `region` (a region name or "all") on distribution `d`:
// plausible, issue 4's per-region targets; random, issue 12's (mouth and all
// <= 2.0 px); realistic, issue 18's (mouth and all <= 1.5 px). "" where that
// distribution's bar sets none.
std::string Target(ExpressionDistribution d, const std::string& region) {
  switch (d) {
    case ExpressionDistribution::kPlausible:
      if (region == "jaw") return "<= 3.0";
      if (region == "eyebrows" || region == "mouth") return "<= 1.5";
      if (region == "eyes" || region == "nose") return "<= 1.0";
      return "";
    case ExpressionDistribution::kRandom:
      return region == "mouth" || region == "all" ? "<= 2.0" : "";
    case ExpressionDistribution::kRealistic:
      return region == "mouth" || region == "all" ? "<= 1.5" : "";
  }
  return "";
}

// The closure F1 bar on `d` (issues 4 and 18; issue 12 sets none on random).
std::string ClosureTarget(ExpressionDistribution d) {
  return d == ExpressionDistribution::kRandom ? "" : ">= 0.90";
}

// "| a | b |" from cells; an empty cell is "| |".
std::string Row(const std::vector<std::string>& cells) {
  std::string out;
  for (const std::string& c : cells) out += c.empty() ? "| " : "| " + c + " ";
  return out + "|\n";
}

BenchVariant VariantOf(const std::string& name, const Acc& acc, double frames_found,
                       const std::vector<std::string>& regions) {
  BenchVariant b;
  b.name = name;
  for (const auto& reg : regions) {
    const auto n_it = acc.n.find(reg);
    const double n = std::max<long>(1, n_it == acc.n.end() ? 0 : n_it->second);
    b.rmse[reg] = std::sqrt((acc.sq.count(reg) ? acc.sq.at(reg) : 0.0) / n);
    b.mean[reg] = (acc.dist.count(reg) ? acc.dist.at(reg) : 0.0) / n;
  }
  b.closure_tp = acc.tp, b.closure_fp = acc.fp, b.closure_fn = acc.fn, b.closure_tn = acc.tn;
  b.closure_precision = acc.tp + acc.fp ? double(acc.tp) / (acc.tp + acc.fp) : 0;
  b.closure_recall = acc.tp + acc.fn ? double(acc.tp) / (acc.tp + acc.fn) : 0;
  const double pr = b.closure_precision + b.closure_recall;
  b.closure_f1 = pr > 0 ? 2 * b.closure_precision * b.closure_recall / pr : 0;
  b.ms_per_frame = acc.ms / std::max(1.0, frames_found);
  return b;
}

}  // namespace

std::string BenchLandmarksOptions::Validate() const {
  if (std::string p = set.Validate(); !p.empty()) return p;
  if (distributions.empty()) return "distributions: empty: bench at least one distribution";
  for (size_t i = 0; i < distributions.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (distributions[i] == distributions[j])
        return std::string("distributions: ") + ExpressionDistributionName(distributions[i]) +
               " appears twice";
  if (std::string p = face.Validate(); !p.empty()) return p;
  if (passes != 1 && passes != 2) return "passes = " + std::to_string(passes) + ": must be 1 or 2";
  if (std::string p = refine.Validate(); !p.empty()) return p;
  if (!(closure_px > 0)) return "closure_px = " + std::to_string(closure_px) + ": must be > 0";
  return "";
}

const BenchDistribution& BenchLandmarksResult::Of(ExpressionDistribution d) const {
  for (const BenchDistribution& b : distributions)
    if (b.distribution == d) return b;
  throw UsageError(std::string("bench-landmarks: distribution ") + ExpressionDistributionName(d) +
                   " was not benched");
}

BenchLandmarksResult RunBenchLandmarksJob(const BenchLandmarksOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  using Clock = std::chrono::steady_clock;
  const std::string model =
      o.model.empty() ? LandmarkModelFor(ResolveAvatar(o.set.avatars.at(0))) : o.model;
  // The first avatar's scheme; the render set resolves every avatar's
  // anchors with the same options (and the regions must match it).
  LandmarkScheme scheme;
  {
    const std::string path = ResolveAvatar(o.set.avatars.at(0));
    LoadOptions lo;
    lo.load_images = false;
    lo.load_texture_basis = false;
    scheme = ResolveAvatarLandmarks(path, LoadAvatar(path, lo), o.set.anchors).scheme;
  }
  const LandmarkRegions regions = MetricRegionsOf(scheme);
  DetectorOptions dopt;
  dopt.model = model;
  dopt.face = o.face;
  dopt.passes = o.passes;
  dopt.evaluator = o.evaluator;
  if (o.parts) dopt.parts = InstalledPartModels(model, scheme);
  if (o.cnn) dopt.cnn_parts = InstalledCnnPartModels(model, scheme);
  LandmarkDetector detector(dopt);
  const ShapeModel shape_model = ReadShapeModel(model + ".shape.npy");

  BenchLandmarksResult res;
  const std::vector<std::string> names = RegionNames(scheme);
  const auto header = [&](std::vector<std::string> first, const std::vector<std::string>& last) {
    first.insert(first.end(), names.begin(), names.end());
    first.insert(first.end(), last.begin(), last.end());
    std::string rule = "|";
    for (size_t k = 0; k < first.size(); ++k) rule += "---|";
    return Row(first) + rule + "\n";
  };
  std::vector<float> det, ref;
  std::vector<uint8_t> all_visible;  // the image detector reports every point
  const bool from_file = !o.set.expressions.empty();
  const size_t passes = from_file ? 1 : o.distributions.size();
  const long total = static_cast<long>(o.set.frames_per_avatar) * o.set.avatars.size() * passes;
  long done = 0;
  std::unique_ptr<Progress> progress;
  if (!o.quiet) progress = std::make_unique<Progress>("bench-landmarks", total);
  for (size_t pass = 0; pass < passes; ++pass) {
    RenderSetOptions set = o.set;
    BenchDistribution bd;
    if (from_file) {
      bd.name = "rows of " + o.set.expressions;
    } else {
      const ExpressionDistribution dist = o.distributions[pass];
      const uint64_t k = static_cast<uint64_t>(dist);
      set.mix = {{dist, 1.0}};
      set.expression_seed = o.set.expression_seed + k;
      set.jitter_seed = o.set.jitter_seed + k;
      bd.distribution = dist;
      bd.name = ExpressionDistributionName(dist);
      bd.expression_seed = set.expression_seed;
    }
    bd.jitter_seed = set.jitter_seed;
    Acc acc[2];
    std::vector<std::array<Acc, 2>> avatar_acc(set.avatars.size());
    std::vector<long> avatar_found(set.avatars.size(), 0);
    ForEachLabelledRender(set, [&](const LabelledRender& r) {
      std::array<Acc, 2>& aacc = avatar_acc.at(r.avatar);
      if (r.scheme->name != scheme.name)
        throw InputError("bench-landmarks: " + set.avatars[r.avatar] + ": scheme " +
                         r.scheme->name + ", the first avatar's is " + scheme.name +
                         " (pass --scheme)");
      const int L = r.points;
      det.resize(2 * L);
      ref.resize(2 * L);
      all_visible.assign(L, 1);
      ++bd.frames;
      const bool oracle_closed = Closed(regions, r.oracle_xy, r.oracle_visibility, o.closure_px);
      bd.oracle_closed += oracle_closed ? 1 : 0;
      const bool found = detector.Detect(*r.image, det.data());
      if (found) {
        ++bd.found;
        ++avatar_found[r.avatar];
        const DetectorTimings& t = detector.last_timings();
        bd.face_ms += t.face_ms;
        bd.convert_ms += t.convert_ms;
        bd.fit_ms += t.fit_ms;
        bd.cnn_ms += t.cnn_ms;
        const auto t0 = Clock::now();
        RefineShape(shape_model, o.refine, det.data(), L, ref.data());
        const double rms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        bd.refine_ms += rms;
        const double base_ms = t.face_ms + t.convert_ms + t.fit_ms + t.cnn_ms;
        acc[0].ms += base_ms;
        acc[1].ms += base_ms + rms;
        aacc[0].ms += base_ms;
        aacc[1].ms += base_ms + rms;
        for (int v = 0; v < 2; ++v) {
          const float* p = v == 0 ? det.data() : ref.data();
          for (int i = 0; i < L; ++i) {
            const double dx = p[2 * i] - r.oracle_xy[2 * i],
                         dy = p[2 * i + 1] - r.oracle_xy[2 * i + 1];
            const double d2 = dx * dx + dy * dy;
            for (const std::string& reg : {scheme.landmark_regions[i], std::string("all")}) {
              for (Acc* a : {&acc[v], &aacc[v]}) {
                a->sq[reg] += d2;
                a->dist[reg] += std::sqrt(d2);
                a->n[reg] += 1;
              }
            }
          }
          const bool closed = Closed(regions, p, all_visible.data(), o.closure_px);
          for (Acc* a : {&acc[v], &aacc[v]}) {
            if (closed && oracle_closed) ++a->tp;
            if (closed && !oracle_closed) ++a->fp;
            if (!closed && oracle_closed) ++a->fn;
            if (!closed && !oracle_closed) ++a->tn;
          }
        }
      } else if (oracle_closed) {
        // A missed face cannot report a closure: it counts against recall.
        for (Acc* a : {&acc[0], &acc[1], &aacc[0], &aacc[1]}) ++a->fn;
      }
      if (progress) progress->Update(++done);
    });
    const double nf = std::max<long>(1, bd.found);
    bd.face_ms /= nf, bd.convert_ms /= nf, bd.fit_ms /= nf, bd.cnn_ms /= nf, bd.refine_ms /= nf;
    for (int v = 0; v < 2; ++v) {
      const std::string name = detector.id() + (v ? "+ceres" : "");
      bd.variants.push_back(VariantOf(name, acc[v], bd.found, names));
    }
    for (size_t a = 0; a < avatar_acc.size(); ++a) {
      std::vector<BenchVariant> per;
      for (int v = 0; v < 2; ++v)
        per.push_back(VariantOf(detector.id() + (v ? "+ceres" : ""), avatar_acc[a][v],
                                static_cast<double>(avatar_found[a]), names));
      bd.per_avatar.push_back(std::move(per));
    }
    res.distributions.push_back(bd);
  }
  if (progress) progress->Finish();

  // The tables: one section per distribution, then a summary.
  std::string t;
  std::string dist_names;
  for (const BenchDistribution& bd : res.distributions)
    dist_names += (dist_names.empty() ? "" : ", ") + bd.name;
  t += "bench-landmarks: model " + detector.model_hash() + ", evaluator " + o.evaluator + ", " +
       std::to_string(o.set.avatars.size()) + " identities x " +
       std::to_string(o.set.frames_per_avatar) + " held-out renders per distribution (" +
       dist_names + ")\n";
  for (const BenchDistribution& bd : res.distributions) {
    t += "\n## " + bd.name + ": " + std::to_string(bd.frames) + " renders (" +
         (from_file ? "" : "expression seed " + std::to_string(bd.expression_seed) + ", ") +
         "jitter seed " + std::to_string(bd.jitter_seed) + ")\n\n";
    t += "face found: " + std::to_string(bd.found) + " / " + std::to_string(bd.frames) + " = " +
         Fmt("%.2f%%", 100.0 * bd.found / std::max<long>(1, bd.frames)) + " (target >= 99%)\n";
    t += "oracle lip closure: " + std::to_string(bd.oracle_closed) + " closed / " +
         std::to_string(bd.frames - bd.oracle_closed) + " open frames (" +
         Fmt("%.1f%%", 100.0 * bd.oracle_closed / std::max<long>(1, bd.frames)) + " closed)\n\n";
    t += "RMSE vs oracle, pixels (960x640), found frames, all landmarks of each region\n\n";
    t += header({"detector"}, {"closure P", "closure R", "closure F1", "ms/frame"});
    for (const auto& b : bd.variants) {
      t += "| " + b.name;
      for (const auto& reg : names) t += " | " + Fmt("%.2f", b.rmse.at(reg));
      t += " | " + Fmt("%.3f", b.closure_precision) + " | " + Fmt("%.3f", b.closure_recall) +
           " | " + Fmt("%.3f", b.closure_f1) + " | " + Fmt("%.2f", b.ms_per_frame) + " |\n";
    }
    if (!from_file) {  // a file's rows are nobody's bar
      std::vector<std::string> target = {"target"};
      for (const auto& reg : names) target.push_back(Target(bd.distribution, reg));
      target.insert(target.end(), {"", "", ClosureTarget(bd.distribution), "<= 5"});
      t += Row(target);
    }
    t += "\n";
    t += "mean distance, pixels\n\n" + header({"detector"}, {});
    for (const auto& b : bd.variants) {
      t += "| " + b.name;
      for (const auto& reg : names) t += " | " + Fmt("%.2f", b.mean.at(reg));
      t += " |\n";
    }
    t += "\nper-frame cost, ms (one thread, mean over found frames): face " +
         Fmt("%.2f", bd.face_ms) + ", crop sRGB encode " + Fmt("%.2f", bd.convert_ms) +
         ", facemark fit " + Fmt("%.2f", bd.fit_ms) + ", cnn stages " + Fmt("%.2f", bd.cnn_ms) +
         ", ceres refine " + Fmt("%.2f", bd.refine_ms) + "\n";
  }
  t += "\n## summary: RMSE vs oracle (px) per distribution\n\n";
  t += header({"distribution", "detector"}, {"closure F1", "oracle closed", "face found"});
  for (const BenchDistribution& bd : res.distributions) {
    for (const auto& b : bd.variants) {
      t += "| " + bd.name + " | " + b.name;
      for (const auto& reg : names) t += " | " + Fmt("%.2f", b.rmse.at(reg));
      t += " | " + Fmt("%.3f", b.closure_f1) + " | " +
           Fmt("%.1f%%", 100.0 * bd.oracle_closed / std::max<long>(1, bd.frames)) + " | " +
           Fmt("%.1f%%", 100.0 * bd.found / std::max<long>(1, bd.frames)) + " |\n";
    }
  }
  if (o.set.avatars.size() > 1) {
    t += "\n## per avatar: RMSE vs oracle (px)\n\n";
    t += header({"distribution", "avatar", "detector"}, {"closure F1"});
    for (const BenchDistribution& bd : res.distributions)
      for (size_t a = 0; a < bd.per_avatar.size(); ++a)
        for (const auto& b : bd.per_avatar[a]) {
          t += "| " + bd.name + " | " + o.set.avatars[a] + " | " + b.name;
          for (const auto& reg : names) t += " | " + Fmt("%.2f", b.rmse.at(reg));
          t += " | " + Fmt("%.3f", b.closure_f1) + " |\n";
        }
  }
  res.table = t;
  return res;
}

}  // namespace ae
