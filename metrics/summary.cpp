#include "metrics/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "decoder/error.h"
#include "metrics/closure.h"
#include "metrics/exact_sum.h"

namespace ae {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kGeoCount = 4;

// Per-frame channels the point estimates and the bootstrap replicates are
// computed from, for R regions (SummaryOptions::regions). Exact sums:
// squared distances, distances (R each) and the four per-frame geometry
// values; integer counts: landmarks counted (R) and the frame-level closure
// confusion (tp, fp, fn). The statistics with intervals, in this order: per
// region mse, rmse, mean distance; frame-level F1, precision, recall; the
// four geometry means.
struct Channels {
  explicit Channels(int r)
      : regions(r),
        sq(0),
        dist(r),
        geo(2 * r),
        sums(2 * r + kGeoCount),
        count(0),
        tp(r),
        fp(r + 1),
        fn(r + 2),
        counts(r + 3),
        ci_region(0),
        ci_closure(3 * r),
        ci_geo(3 * r + 3),
        ci_stats(3 * r + 3 + kGeoCount) {}
  int regions;
  int sq, dist, geo, sums;                      // ExactSum channels
  int count, tp, fp, fn, counts;                // integer channels
  int ci_region, ci_closure, ci_geo, ci_stats;  // statistics with intervals
};

struct Totals {
  explicit Totals(const Channels& c) : sums(c.sums), counts(c.counts, 0) {}
  void Reset() {
    std::fill(sums.begin(), sums.end(), ExactSum());
    std::fill(counts.begin(), counts.end(), 0);
    frames = 0;
  }
  std::vector<ExactSum> sums;
  std::vector<int64_t> counts;
  long frames = 0;
};

// One sequence's per-frame channels as prefix sums: row t holds the sums over
// frames [0, t), so any block of frames is one row difference.
struct Prepared {
  const SequenceScore* score = nullptr;
  long frames = 0;
  std::vector<ExactSum> sums;   // (frames + 1) * Channels::sums
  std::vector<int64_t> counts;  // (frames + 1) * Channels::counts
};

std::string Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool Valid(double v) { return std::isfinite(v) && v >= 0 && v < 0x1p80; }

[[noreturn]] void BadValue(const SequenceScore& s, long t, const std::string& field, double v) {
  throw InputError("sequence '" + s.id + "' frame " + std::to_string(s.begin + t) + ": " + field +
                   " = " + Text(v) + ": must be finite, >= 0 and < 2^80");
}

Prepared Prepare(const SequenceScore& s, const Channels& ch,
                 const std::vector<std::string>& names) {
  if (s.end < s.begin || static_cast<long>(s.frames.size()) != s.end - s.begin)
    throw InputError("sequence '" + s.id + "' [" + std::to_string(s.begin) + ", " +
                     std::to_string(s.end) + "): " + std::to_string(s.frames.size()) +
                     " frame records for the range");
  Prepared p;
  p.score = &s;
  p.frames = static_cast<long>(s.frames.size());
  const size_t ns = static_cast<size_t>(ch.sums), nc = static_cast<size_t>(ch.counts);
  p.sums.resize(static_cast<size_t>(p.frames + 1) * ns);
  p.counts.resize(static_cast<size_t>(p.frames + 1) * nc);
  const int r_count = ch.regions;
  std::vector<double> values(ns);
  for (long t = 0; t < p.frames; ++t) {
    const FrameRecord& f = s.frames[t];
    if (f.regions() != r_count || f.dist_px.size() != f.sq_px2.size() ||
        f.count.size() != f.sq_px2.size() || f.excluded.size() != f.sq_px2.size())
      throw InputError("sequence '" + s.id + "' frame " + std::to_string(s.begin + t) + ": " +
                       std::to_string(f.regions()) + " regions in the record, " +
                       std::to_string(r_count) + " in the region list");
    const ExactSum* prev = &p.sums[t * ns];
    ExactSum* row = &p.sums[(t + 1) * ns];
    const int64_t* prev_count = &p.counts[t * nc];
    int64_t* count = &p.counts[(t + 1) * nc];
    for (int r = 0; r < r_count; ++r) {
      if (!Valid(f.sq_px2[r])) BadValue(s, t, names[r] + " sq_px2", f.sq_px2[r]);
      if (!Valid(f.dist_px[r])) BadValue(s, t, names[r] + " dist_px", f.dist_px[r]);
      if (f.count[r] < 0) BadValue(s, t, names[r] + " count", f.count[r]);
      if (f.excluded[r] < 0) BadValue(s, t, names[r] + " excluded", f.excluded[r]);
      values[ch.sq + r] = f.sq_px2[r];
      values[ch.dist + r] = f.dist_px[r];
      count[ch.count + r] = prev_count[ch.count + r] + f.count[r];
    }
    values[ch.geo + 0] = f.lve_max_sq_mm2;
    values[ch.geo + 1] = f.lve_max_mm;
    values[ch.geo + 2] = f.lve_centred_max_mm;
    values[ch.geo + 3] = f.mve_mm;
    static const char* const kGeoNames[kGeoCount] = {"lve_max_sq_mm2", "lve_max_mm",
                                                     "lve_centred_max_mm", "mve_mm"};
    for (int g = 0; g < kGeoCount; ++g)
      if (!Valid(values[ch.geo + g])) BadValue(s, t, kGeoNames[g], values[ch.geo + g]);
    for (size_t c = 0; c < ns; ++c) {
      row[c] = prev[c];
      row[c].Add(values[c]);
    }
    const bool gt = f.gt_closed != 0, pred = f.pred_closed != 0;
    count[ch.tp] = prev_count[ch.tp] + (gt && pred ? 1 : 0);
    count[ch.fp] = prev_count[ch.fp] + (!gt && pred ? 1 : 0);
    count[ch.fn] = prev_count[ch.fn] + (gt && !pred ? 1 : 0);
  }
  return p;
}

// Adds frames [begin, end) of `p` to `t`.
void AddRange(const Prepared& p, long begin, long end, Totals* t) {
  const size_t ns = t->sums.size(), nc = t->counts.size();
  const ExactSum* hi = &p.sums[end * ns];
  const ExactSum* lo = &p.sums[begin * ns];
  for (size_t c = 0; c < ns; ++c) {
    t->sums[c].Add(hi[c]);
    t->sums[c].Subtract(lo[c]);
  }
  const int64_t* chi = &p.counts[end * nc];
  const int64_t* clo = &p.counts[begin * nc];
  for (size_t c = 0; c < nc; ++c) t->counts[c] += chi[c] - clo[c];
  t->frames += end - begin;
}

void AddAll(const Prepared& p, Totals* t) { AddRange(p, 0, p.frames, t); }

void CiStats(const Channels& ch, const Totals& t, double* out) {
  for (int r = 0; r < ch.regions; ++r) {
    const int64_t n = t.counts[ch.count + r];
    const double mse = n > 0 ? t.sums[ch.sq + r].value() / static_cast<double>(n) : kNaN;
    out[ch.ci_region + 3 * r + 0] = mse;
    out[ch.ci_region + 3 * r + 1] = std::sqrt(mse);
    out[ch.ci_region + 3 * r + 2] =
        n > 0 ? t.sums[ch.dist + r].value() / static_cast<double>(n) : kNaN;
  }
  const PrecisionRecall pr = FromCounts(t.counts[ch.tp], t.counts[ch.fp], t.counts[ch.fn]);
  const bool frames = t.frames > 0;
  out[ch.ci_closure + 0] = frames ? pr.f1 : kNaN;
  out[ch.ci_closure + 1] = frames ? pr.precision : kNaN;
  out[ch.ci_closure + 2] = frames ? pr.recall : kNaN;
  for (int g = 0; g < kGeoCount; ++g)
    out[ch.ci_geo + g] =
        t.frames > 0 ? t.sums[ch.geo + g].value() / static_cast<double>(t.frames) : kNaN;
}

// splitmix64 (Steele, Lea & Flood 2014; Vigna's reference constants), with
// a uniform integer in [0, n) from the high 64 bits of a 64x64-bit product:
// the same stream on every platform and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t Below(uint64_t n) {
    return static_cast<uint64_t>((static_cast<unsigned __int128>(Next()) * n) >> 64);
  }

 private:
  uint64_t state_;
};

struct Block {
  size_t sequence;
  long start, length;
};

// One replicate's blocks: per sequence (in canonical order) ceil(T / B)
// blocks of B frames starting at uniformly drawn frames, wrapping around the
// end, the last one truncated so the sequence contributes exactly T frames.
void DrawBlocks(const std::vector<long>& lengths, long block, SplitMix64* rng,
                std::vector<Block>* blocks) {
  blocks->clear();
  for (size_t s = 0; s < lengths.size(); ++s) {
    const long t_frames = lengths[s];
    for (long taken = 0; taken < t_frames;) {
      const long start = static_cast<long>(rng->Below(static_cast<uint64_t>(t_frames)));
      const long length = std::min(block, t_frames - taken);
      blocks->push_back({s, start, length});
      taken += length;
    }
  }
}

void AddBlocks(const std::vector<Prepared>& model, const std::vector<Block>& blocks, Totals* t) {
  for (const Block& b : blocks) {
    const Prepared& p = model[b.sequence];
    const long end = b.start + b.length;
    if (end <= p.frames) {
      AddRange(p, b.start, end, t);
    } else {
      AddRange(p, b.start, p.frames, t);
      AddRange(p, 0, end - p.frames, t);
    }
  }
}

// Replicate statistics for each model, out[m][stat * resamples + r], from
// the same draws for every model.
std::vector<std::vector<double>> Replicates(const std::vector<const std::vector<Prepared>*>& models,
                                            const Channels& ch, const BootstrapOptions& options) {
  const int resamples = options.resamples;
  std::vector<std::vector<double>> out(
      models.size(), std::vector<double>(static_cast<size_t>(ch.ci_stats) * resamples));
  if (resamples == 0 || models.empty()) return out;
  std::vector<long> lengths;
  for (const Prepared& p : *models[0]) lengths.push_back(p.frames);
  SplitMix64 rng(options.seed);
  std::vector<Block> blocks;
  std::vector<double> stats(ch.ci_stats);
  Totals t(ch);
  for (int r = 0; r < resamples; ++r) {
    DrawBlocks(lengths, options.block_frames, &rng, &blocks);
    for (size_t m = 0; m < models.size(); ++m) {
      t.Reset();
      AddBlocks(*models[m], blocks, &t);
      CiStats(ch, t, stats.data());
      for (int k = 0; k < ch.ci_stats; ++k)
        out[m][static_cast<size_t>(k) * resamples + r] = stats[k];
    }
  }
  return out;
}

// Percentile interval from replicate values: the finite ones sorted, the
// nearest rank floor(q * (n - 1) + 0.5) for q = 0.025 and 0.975. No interval
// when fewer than half of the replicates are finite.
void Interval(const double* replicates, int resamples, MetricValue* m) {
  std::vector<double> finite;
  finite.reserve(resamples);
  for (int r = 0; r < resamples; ++r)
    if (std::isfinite(replicates[r])) finite.push_back(replicates[r]);
  if (finite.empty() || 2 * finite.size() < static_cast<size_t>(resamples)) return;
  std::sort(finite.begin(), finite.end());
  const double last = static_cast<double>(finite.size() - 1);
  m->has_ci = true;
  m->ci_low = finite[static_cast<size_t>(std::floor(0.025 * last + 0.5))];
  m->ci_high = finite[static_cast<size_t>(std::floor(0.975 * last + 0.5))];
}

// The sequences in canonical order (id, then begin), shards of one id merged
// first; `storage` keeps merged copies alive.
std::vector<const SequenceScore*> Canonical(const std::vector<const SequenceScore*>& sequences,
                                            std::vector<SequenceScore>* storage) {
  std::unordered_set<std::string> ids;
  bool shards = false;
  for (const SequenceScore* s : sequences) {
    if (s == nullptr) throw InternalError("Summarize: null sequence score");
    if (!ids.insert(s->id).second) shards = true;
  }
  std::vector<const SequenceScore*> out;
  if (shards) {
    std::vector<SequenceScore> copies;
    copies.reserve(sequences.size());
    for (const SequenceScore* s : sequences) copies.push_back(*s);
    *storage = MergeAll(copies);
    for (const SequenceScore& s : *storage) out.push_back(&s);
  } else {
    out = sequences;
  }
  std::sort(out.begin(), out.end(), [](const SequenceScore* a, const SequenceScore* b) {
    return a->id != b->id ? a->id < b->id : a->begin < b->begin;
  });
  return out;
}

struct Model {
  explicit Model(int regions) : channels(regions) {}
  Channels channels;
  std::vector<SequenceScore> storage;
  std::vector<const SequenceScore*> sequences;
  std::vector<Prepared> prepared;
};

void Build(const std::vector<const SequenceScore*>& sequences,
           const std::vector<std::string>& regions, Model* model) {
  model->sequences = Canonical(sequences, &model->storage);
  model->prepared.reserve(model->sequences.size());
  for (const SequenceScore* s : model->sequences)
    model->prepared.push_back(Prepare(*s, model->channels, regions));
}

MetricValue Value(const std::string& name, double value, const char* unit, const char* better) {
  MetricValue m;
  m.name = name;
  m.value = value;
  m.unit = unit;
  m.better = better;
  return m;
}

// Every metric of Summarize without intervals, in the header's order; `ci`
// receives, per metric, its index into the CiStats order or -1.
std::vector<MetricValue> PointMetrics(const Model& model, const std::vector<std::string>& names,
                                      long event_tolerance_frames, std::vector<int>* ci) {
  const Channels& ch = model.channels;
  Totals totals(ch);
  for (const Prepared& p : model.prepared) AddAll(p, &totals);
  std::vector<double> stats(ch.ci_stats);
  CiStats(ch, totals, stats.data());

  std::vector<int64_t> excluded(ch.regions, 0);
  long gt_missing = 0, pred_missing = 0;
  EventCounts events;
  ExactSum fdd_signed, fdd_abs;
  long fdd_frames = 0;
  for (const SequenceScore* s : model.sequences) {
    std::vector<uint8_t> gt_closed(s->frames.size()), pred_closed(s->frames.size());
    for (size_t t = 0; t < s->frames.size(); ++t) {
      const FrameRecord& f = s->frames[t];
      for (int r = 0; r < ch.regions; ++r) excluded[r] += f.excluded[r];
      if (!f.gt_found) ++gt_missing;
      if (!f.pred_found) ++pred_missing;
      gt_closed[t] = f.gt_closed != 0;
      pred_closed[t] = f.pred_closed != 0;
    }
    events.Add(MatchClosureEvents(ClosureRuns(gt_closed), ClosureRuns(pred_closed),
                                  event_tolerance_frames));
    const long n = s->dynamics.frames();
    const double sd = s->dynamics.Signed(), ad = s->dynamics.Absolute();
    if (n > 0 && std::isfinite(sd) && std::isfinite(ad)) {
      fdd_signed.Add(static_cast<double>(n) * sd);
      fdd_abs.Add(static_cast<double>(n) * ad);
      fdd_frames += n;
    }
  }
  PrecisionRecall event_pr = FromCounts(events.tp, events.fp, events.fn);
  if (totals.frames == 0) event_pr = {kNaN, kNaN, kNaN};
  const int64_t tp = totals.counts[ch.tp], fp = totals.counts[ch.fp], fn = totals.counts[ch.fn];

  std::vector<MetricValue> m;
  ci->clear();
  const auto add = [&](MetricValue v, int ci_index) {
    m.push_back(std::move(v));
    ci->push_back(ci_index);
  };
  for (int r = 0; r < ch.regions; ++r) {
    const int i = ch.ci_region + 3 * r;
    add(Value(names[r] + ".mse_px2", stats[i], "px^2", "lower"), i);
    add(Value(names[r] + ".rmse_px", stats[i + 1], "px", "lower"), i + 1);
    add(Value(names[r] + ".mean_dist_px", stats[i + 2], "px", "lower"), i + 2);
    add(Value(names[r] + ".excluded", static_cast<double>(excluded[r]), "landmarks", "none"), -1);
  }
  const int cc = ch.ci_closure, cg = ch.ci_geo;
  add(Value("lip_closure.f1", stats[cc], "1", "higher"), cc);
  add(Value("lip_closure.precision", stats[cc + 1], "1", "higher"), cc + 1);
  add(Value("lip_closure.recall", stats[cc + 2], "1", "higher"), cc + 2);
  add(Value("lip_closure.event_f1", event_pr.f1, "1", "higher"), -1);
  add(Value("lip_closure.event_precision", event_pr.precision, "1", "higher"), -1);
  add(Value("lip_closure.event_recall", event_pr.recall, "1", "higher"), -1);
  add(Value("lip_closure.gt_closed_frames", static_cast<double>(tp + fn), "frames", "none"), -1);
  add(Value("lip_closure.pred_closed_frames", static_cast<double>(tp + fp), "frames", "none"), -1);
  add(Value("geometry.lve_max_sq_mm2", stats[cg], "mm^2", "lower"), cg);
  add(Value("geometry.lve_max_mm", stats[cg + 1], "mm", "lower"), cg + 1);
  add(Value("geometry.lve_centred_max_mm", stats[cg + 2], "mm", "lower"), cg + 2);
  add(Value("geometry.mve_mm", stats[cg + 3], "mm", "lower"), cg + 3);
  const double fdd_n = static_cast<double>(fdd_frames);
  add(Value("geometry.fdd_mm", fdd_frames > 0 ? fdd_signed.value() / fdd_n : kNaN, "mm", "zero"),
      -1);
  add(Value("geometry.fdd_abs_mm", fdd_frames > 0 ? fdd_abs.value() / fdd_n : kNaN, "mm", "lower"),
      -1);
  add(Value("frames.scored", static_cast<double>(totals.frames), "frames", "none"), -1);
  add(Value("frames.gt_face_missing", static_cast<double>(gt_missing), "frames", "none"), -1);
  add(Value("frames.pred_face_missing", static_cast<double>(pred_missing), "frames", "none"), -1);
  return m;
}

void CheckOptions(const SummaryOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw UsageError(problem);
}

}  // namespace

std::string BootstrapOptions::Validate() const {
  if (resamples < 0 || resamples > 100000)
    return "bootstrap.resamples = " + std::to_string(resamples) + ": must be in [0, 100000]";
  if (block_frames < 1)
    return "bootstrap.block_frames = " + std::to_string(block_frames) + ": must be >= 1";
  return "";
}

std::string SummaryOptions::Validate() const {
  if (event_tolerance_frames < 0)
    return "event_tolerance_frames = " + std::to_string(event_tolerance_frames) + ": must be >= 0";
  if (std::string p = RegionListProblem(regions); !p.empty()) return "regions: " + p;
  return bootstrap.Validate();
}

std::vector<MetricValue> Summarize(const std::vector<const SequenceScore*>& sequences,
                                   const SummaryOptions& options) {
  CheckOptions(options);
  Model model(static_cast<int>(options.regions.size()));
  Build(sequences, options.regions, &model);
  std::vector<int> ci;
  std::vector<MetricValue> metrics =
      PointMetrics(model, options.regions, options.event_tolerance_frames, &ci);
  const int resamples = options.bootstrap.resamples;
  if (resamples > 0) {
    const std::vector<std::vector<double>> reps =
        Replicates({&model.prepared}, model.channels, options.bootstrap);
    for (size_t i = 0; i < metrics.size(); ++i)
      if (ci[i] >= 0)
        Interval(&reps[0][static_cast<size_t>(ci[i]) * resamples], resamples, &metrics[i]);
  }
  if (!options.closure_measured)
    for (MetricValue& m : metrics)
      if (m.name.compare(0, 12, "lip_closure.") == 0) {
        m.value = kNaN;
        m.has_ci = false;
      }
  return metrics;
}

std::vector<MetricValue> PairedDifference(const std::vector<const SequenceScore*>& a,
                                          const std::vector<const SequenceScore*>& b,
                                          const SummaryOptions& options) {
  CheckOptions(options);
  const int regions = static_cast<int>(options.regions.size());
  Model ma(regions), mb(regions);
  Build(a, options.regions, &ma);
  Build(b, options.regions, &mb);
  if (ma.sequences.size() != mb.sequences.size())
    throw InputError("paired difference: model A has " + std::to_string(ma.sequences.size()) +
                     " sequences, model B " + std::to_string(mb.sequences.size()));
  for (size_t i = 0; i < ma.sequences.size(); ++i) {
    const SequenceScore& x = *ma.sequences[i];
    const SequenceScore& y = *mb.sequences[i];
    if (x.id != y.id || x.begin != y.begin || x.end != y.end)
      throw InputError("paired difference: model A has sequence '" + x.id + "' [" +
                       std::to_string(x.begin) + ", " + std::to_string(x.end) +
                       ") where model B has '" + y.id + "' [" + std::to_string(y.begin) + ", " +
                       std::to_string(y.end) + ")");
  }
  std::vector<int> ci_a, ci_b;
  const std::vector<MetricValue> va =
      PointMetrics(ma, options.regions, options.event_tolerance_frames, &ci_a);
  const std::vector<MetricValue> vb =
      PointMetrics(mb, options.regions, options.event_tolerance_frames, &ci_b);
  const int resamples = options.bootstrap.resamples;
  std::vector<std::vector<double>> reps;
  if (resamples > 0)
    reps = Replicates({&ma.prepared, &mb.prepared}, ma.channels, options.bootstrap);

  std::vector<MetricValue> out;
  std::vector<double> diff(resamples);
  for (size_t i = 0; i < va.size(); ++i) {
    if (ci_a[i] < 0) continue;
    MetricValue m = va[i];
    m.value = vb[i].value - va[i].value;
    if (resamples > 0) {
      const size_t offset = static_cast<size_t>(ci_a[i]) * resamples;
      for (int r = 0; r < resamples; ++r) diff[r] = reps[1][offset + r] - reps[0][offset + r];
      Interval(diff.data(), resamples, &m);
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace ae
