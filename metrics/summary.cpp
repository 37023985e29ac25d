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
constexpr int kR = kMetricRegionCount;

// Per-frame channels the point estimates and the bootstrap replicates are
// computed from. Exact sums: squared distances, distances (per region) and
// the four per-frame geometry values; integer counts: landmarks counted (per
// region) and the frame-level closure confusion.
constexpr int kSqChannel = 0;
constexpr int kDistChannel = kR;
constexpr int kGeoChannel = 2 * kR;
constexpr int kGeoCount = 4;
constexpr int kSumChannels = 2 * kR + kGeoCount;
constexpr int kCountChannel = 0;
constexpr int kTpChannel = kR;
constexpr int kFpChannel = kR + 1;
constexpr int kFnChannel = kR + 2;
constexpr int kCountChannels = kR + 3;

// The statistics with intervals, in this order: per region mse, rmse, mean
// distance; frame-level F1, precision, recall; the four geometry means.
constexpr int kCiRegion = 0;
constexpr int kCiClosure = 3 * kR;
constexpr int kCiGeo = 3 * kR + 3;
constexpr int kCiStats = 3 * kR + 3 + kGeoCount;

struct Totals {
  ExactSum sums[kSumChannels];
  int64_t counts[kCountChannels] = {};
  long frames = 0;
};

// One sequence's per-frame channels as prefix sums: row t holds the sums over
// frames [0, t), so any block of frames is one row difference.
struct Prepared {
  const SequenceScore* score = nullptr;
  long frames = 0;
  std::vector<ExactSum> sums;   // (frames + 1) * kSumChannels
  std::vector<int64_t> counts;  // (frames + 1) * kCountChannels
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

Prepared Prepare(const SequenceScore& s) {
  if (s.end < s.begin || static_cast<long>(s.frames.size()) != s.end - s.begin)
    throw InputError("sequence '" + s.id + "' [" + std::to_string(s.begin) + ", " +
                     std::to_string(s.end) + "): " + std::to_string(s.frames.size()) +
                     " frame records for the range");
  Prepared p;
  p.score = &s;
  p.frames = static_cast<long>(s.frames.size());
  p.sums.resize(static_cast<size_t>(p.frames + 1) * kSumChannels);
  p.counts.resize(static_cast<size_t>(p.frames + 1) * kCountChannels);
  const std::array<std::string, kR>& names = MetricRegionNames();
  for (long t = 0; t < p.frames; ++t) {
    const FrameRecord& f = s.frames[t];
    const ExactSum* prev = &p.sums[t * kSumChannels];
    ExactSum* row = &p.sums[(t + 1) * kSumChannels];
    const int64_t* prev_count = &p.counts[t * kCountChannels];
    int64_t* count = &p.counts[(t + 1) * kCountChannels];
    double values[kSumChannels];
    for (int r = 0; r < kR; ++r) {
      if (!Valid(f.sq_px2[r])) BadValue(s, t, names[r] + " sq_px2", f.sq_px2[r]);
      if (!Valid(f.dist_px[r])) BadValue(s, t, names[r] + " dist_px", f.dist_px[r]);
      if (f.count[r] < 0) BadValue(s, t, names[r] + " count", f.count[r]);
      if (f.excluded[r] < 0) BadValue(s, t, names[r] + " excluded", f.excluded[r]);
      values[kSqChannel + r] = f.sq_px2[r];
      values[kDistChannel + r] = f.dist_px[r];
      count[kCountChannel + r] = prev_count[kCountChannel + r] + f.count[r];
    }
    values[kGeoChannel + 0] = f.lve_max_sq_mm2;
    values[kGeoChannel + 1] = f.lve_max_mm;
    values[kGeoChannel + 2] = f.lve_centred_max_mm;
    values[kGeoChannel + 3] = f.mve_mm;
    static const char* const kGeoNames[kGeoCount] = {"lve_max_sq_mm2", "lve_max_mm",
                                                     "lve_centred_max_mm", "mve_mm"};
    for (int g = 0; g < kGeoCount; ++g)
      if (!Valid(values[kGeoChannel + g])) BadValue(s, t, kGeoNames[g], values[kGeoChannel + g]);
    for (int c = 0; c < kSumChannels; ++c) {
      row[c] = prev[c];
      row[c].Add(values[c]);
    }
    const bool gt = f.gt_closed != 0, pred = f.pred_closed != 0;
    count[kTpChannel] = prev_count[kTpChannel] + (gt && pred ? 1 : 0);
    count[kFpChannel] = prev_count[kFpChannel] + (!gt && pred ? 1 : 0);
    count[kFnChannel] = prev_count[kFnChannel] + (gt && !pred ? 1 : 0);
  }
  return p;
}

// Adds frames [begin, end) of `p` to `t`.
void AddRange(const Prepared& p, long begin, long end, Totals* t) {
  const ExactSum* hi = &p.sums[end * kSumChannels];
  const ExactSum* lo = &p.sums[begin * kSumChannels];
  for (int c = 0; c < kSumChannels; ++c) {
    t->sums[c].Add(hi[c]);
    t->sums[c].Subtract(lo[c]);
  }
  const int64_t* chi = &p.counts[end * kCountChannels];
  const int64_t* clo = &p.counts[begin * kCountChannels];
  for (int c = 0; c < kCountChannels; ++c) t->counts[c] += chi[c] - clo[c];
  t->frames += end - begin;
}

void AddAll(const Prepared& p, Totals* t) { AddRange(p, 0, p.frames, t); }

void CiStats(const Totals& t, double* out) {
  for (int r = 0; r < kR; ++r) {
    const int64_t n = t.counts[kCountChannel + r];
    const double mse = n > 0 ? t.sums[kSqChannel + r].value() / static_cast<double>(n) : kNaN;
    out[kCiRegion + 3 * r + 0] = mse;
    out[kCiRegion + 3 * r + 1] = std::sqrt(mse);
    out[kCiRegion + 3 * r + 2] =
        n > 0 ? t.sums[kDistChannel + r].value() / static_cast<double>(n) : kNaN;
  }
  const PrecisionRecall pr =
      FromCounts(t.counts[kTpChannel], t.counts[kFpChannel], t.counts[kFnChannel]);
  const bool frames = t.frames > 0;
  out[kCiClosure + 0] = frames ? pr.f1 : kNaN;
  out[kCiClosure + 1] = frames ? pr.precision : kNaN;
  out[kCiClosure + 2] = frames ? pr.recall : kNaN;
  for (int g = 0; g < kGeoCount; ++g)
    out[kCiGeo + g] =
        t.frames > 0 ? t.sums[kGeoChannel + g].value() / static_cast<double>(t.frames) : kNaN;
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
                                            const BootstrapOptions& options) {
  const int resamples = options.resamples;
  std::vector<std::vector<double>> out(
      models.size(), std::vector<double>(static_cast<size_t>(kCiStats) * resamples));
  if (resamples == 0 || models.empty()) return out;
  std::vector<long> lengths;
  for (const Prepared& p : *models[0]) lengths.push_back(p.frames);
  SplitMix64 rng(options.seed);
  std::vector<Block> blocks;
  double stats[kCiStats];
  for (int r = 0; r < resamples; ++r) {
    DrawBlocks(lengths, options.block_frames, &rng, &blocks);
    for (size_t m = 0; m < models.size(); ++m) {
      Totals t;
      AddBlocks(*models[m], blocks, &t);
      CiStats(t, stats);
      for (int k = 0; k < kCiStats; ++k) out[m][static_cast<size_t>(k) * resamples + r] = stats[k];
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
  std::vector<SequenceScore> storage;
  std::vector<const SequenceScore*> sequences;
  std::vector<Prepared> prepared;
};

void Build(const std::vector<const SequenceScore*>& sequences, Model* model) {
  model->sequences = Canonical(sequences, &model->storage);
  model->prepared.reserve(model->sequences.size());
  for (const SequenceScore* s : model->sequences) model->prepared.push_back(Prepare(*s));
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
std::vector<MetricValue> PointMetrics(const Model& model, long event_tolerance_frames,
                                      std::vector<int>* ci) {
  Totals totals;
  for (const Prepared& p : model.prepared) AddAll(p, &totals);
  double stats[kCiStats];
  CiStats(totals, stats);

  int64_t excluded[kR] = {};
  long gt_missing = 0, pred_missing = 0;
  EventCounts events;
  ExactSum fdd_signed, fdd_abs;
  long fdd_frames = 0;
  for (const SequenceScore* s : model.sequences) {
    std::vector<uint8_t> gt_closed(s->frames.size()), pred_closed(s->frames.size());
    for (size_t t = 0; t < s->frames.size(); ++t) {
      const FrameRecord& f = s->frames[t];
      for (int r = 0; r < kR; ++r) excluded[r] += f.excluded[r];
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
  const int64_t tp = totals.counts[kTpChannel], fp = totals.counts[kFpChannel],
                fn = totals.counts[kFnChannel];

  std::vector<MetricValue> m;
  ci->clear();
  const auto add = [&](MetricValue v, int ci_index) {
    m.push_back(std::move(v));
    ci->push_back(ci_index);
  };
  const std::array<std::string, kR>& names = MetricRegionNames();
  for (int r = 0; r < kR; ++r) {
    const int i = kCiRegion + 3 * r;
    add(Value(names[r] + ".mse_px2", stats[i], "px^2", "lower"), i);
    add(Value(names[r] + ".rmse_px", stats[i + 1], "px", "lower"), i + 1);
    add(Value(names[r] + ".mean_dist_px", stats[i + 2], "px", "lower"), i + 2);
    add(Value(names[r] + ".excluded", static_cast<double>(excluded[r]), "landmarks", "none"), -1);
  }
  add(Value("lip_closure.f1", stats[kCiClosure], "1", "higher"), kCiClosure);
  add(Value("lip_closure.precision", stats[kCiClosure + 1], "1", "higher"), kCiClosure + 1);
  add(Value("lip_closure.recall", stats[kCiClosure + 2], "1", "higher"), kCiClosure + 2);
  add(Value("lip_closure.event_f1", event_pr.f1, "1", "higher"), -1);
  add(Value("lip_closure.event_precision", event_pr.precision, "1", "higher"), -1);
  add(Value("lip_closure.event_recall", event_pr.recall, "1", "higher"), -1);
  add(Value("lip_closure.gt_closed_frames", static_cast<double>(tp + fn), "frames", "none"), -1);
  add(Value("lip_closure.pred_closed_frames", static_cast<double>(tp + fp), "frames", "none"), -1);
  add(Value("geometry.lve_max_sq_mm2", stats[kCiGeo], "mm^2", "lower"), kCiGeo);
  add(Value("geometry.lve_max_mm", stats[kCiGeo + 1], "mm", "lower"), kCiGeo + 1);
  add(Value("geometry.lve_centred_max_mm", stats[kCiGeo + 2], "mm", "lower"), kCiGeo + 2);
  add(Value("geometry.mve_mm", stats[kCiGeo + 3], "mm", "lower"), kCiGeo + 3);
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
  return bootstrap.Validate();
}

std::vector<MetricValue> Summarize(const std::vector<const SequenceScore*>& sequences,
                                   const SummaryOptions& options) {
  CheckOptions(options);
  Model model;
  Build(sequences, &model);
  std::vector<int> ci;
  std::vector<MetricValue> metrics = PointMetrics(model, options.event_tolerance_frames, &ci);
  const int resamples = options.bootstrap.resamples;
  if (resamples > 0) {
    const std::vector<std::vector<double>> reps = Replicates({&model.prepared}, options.bootstrap);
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
  Model ma, mb;
  Build(a, &ma);
  Build(b, &mb);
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
  const std::vector<MetricValue> va = PointMetrics(ma, options.event_tolerance_frames, &ci_a);
  const std::vector<MetricValue> vb = PointMetrics(mb, options.event_tolerance_frames, &ci_b);
  const int resamples = options.bootstrap.resamples;
  std::vector<std::vector<double>> reps;
  if (resamples > 0) reps = Replicates({&ma.prepared, &mb.prepared}, options.bootstrap);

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
