#include "assets/demo/degradations.h"

#include <algorithm>
#include <cmath>

#include "assets/arkit.h"
#include "assets/demo/curve_util.h"
#include "assets/demo/demo_rng.h"
#include "decoder/error.h"

namespace ae::demo {
namespace {

void CheckRank2(const NpyArray& seq, const char* what) {
  if (seq.shape.size() != 2 || seq.data.size() != seq.shape[0] * seq.shape[1])
    throw InputError(std::string(what) + ": expected a (T, D) sequence");
}

std::vector<double> ColumnMeans(const NpyArray& seq) {
  const size_t t = seq.rows(), d = seq.cols();
  std::vector<double> mean(d, 0.0);
  for (size_t f = 0; f < t; ++f)
    for (size_t c = 0; c < d; ++c) mean[c] += seq.data[f * d + c];
  for (double& m : mean) m /= std::max<size_t>(t, 1);
  return mean;
}

}  // namespace

NpyArray CopySequence(const NpyArray& seq) {
  CheckRank2(seq, "copy");
  return seq;
}

NpyArray DelaySequence(const NpyArray& seq, int frames) {
  CheckRank2(seq, "delay");
  if (frames < 0) throw InputError("delay: negative delay " + std::to_string(frames));
  NpyArray out = seq;
  const size_t t = seq.rows(), d = seq.cols();
  for (size_t f = 0; f < t; ++f) {
    const size_t src = f < static_cast<size_t>(frames) ? 0 : f - frames;
    std::copy_n(&seq.data[src * d], d, &out.data[f * d]);
  }
  return out;
}

NpyArray SmoothSequence(const NpyArray& seq, double sigma_frames) {
  CheckRank2(seq, "smooth");
  NpyArray out = seq;
  const size_t t = seq.rows(), d = seq.cols();
  std::vector<float> col(t);
  for (size_t c = 0; c < d; ++c) {
    for (size_t f = 0; f < t; ++f) col[f] = seq.data[f * d + c];
    const std::vector<float> s = GaussianSmooth(col, sigma_frames);
    for (size_t f = 0; f < t; ++f) out.data[f * d + c] = s[f];
  }
  return out;
}

NpyArray AddNoise(const NpyArray& seq, double sigma, uint64_t seed) {
  CheckRank2(seq, "noise");
  NpyArray out = seq;
  DemoRng rng(seed);
  for (float& v : out.data) v = static_cast<float>(std::clamp(v + sigma * rng.Normal(), 0.0, 1.0));
  return out;
}

NpyArray AddRelativeNoise(const NpyArray& seq, double sigma, uint64_t seed) {
  CheckRank2(seq, "relative noise");
  const size_t t = seq.rows(), d = seq.cols();
  const std::vector<double> mean = ColumnMeans(seq);
  std::vector<double> sd(d, 0.0);
  for (size_t f = 0; f < t; ++f)
    for (size_t c = 0; c < d; ++c)
      sd[c] += (seq.data[f * d + c] - mean[c]) * (seq.data[f * d + c] - mean[c]);
  for (double& v : sd) v = std::sqrt(v / std::max<size_t>(t, 1));
  NpyArray out = seq;
  DemoRng rng(seed);
  for (size_t f = 0; f < t; ++f)
    for (size_t c = 0; c < d; ++c)
      out.data[f * d + c] = static_cast<float>(seq.data[f * d + c] + sigma * sd[c] * rng.Normal());
  return out;
}

std::vector<int> UpperFaceColumns() {
  std::vector<int> cols;
  const std::vector<std::string>& names = ae::assets::ArkitNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind("eye", 0) == 0 || names[i].rfind("brow", 0) == 0)
      cols.push_back(static_cast<int>(i));
  return cols;
}

NpyArray FreezeUpperFace(const NpyArray& seq) {
  CheckRank2(seq, "frozen upper face");
  if (seq.cols() != static_cast<size_t>(ae::assets::kArkitCount))
    throw InputError("frozen upper face: " + std::to_string(seq.cols()) + " columns, expected " +
                     std::to_string(ae::assets::kArkitCount) + " ARKit coefficients");
  NpyArray out = seq;
  const std::vector<double> mean = ColumnMeans(seq);
  const size_t d = seq.cols();
  for (int c : UpperFaceColumns())
    for (size_t f = 0; f < seq.rows(); ++f) out.data[f * d + c] = static_cast<float>(mean[c]);
  return out;
}

NpyArray MeanFace(const NpyArray& seq) {
  CheckRank2(seq, "mean face");
  NpyArray out = seq;
  const std::vector<double> mean = ColumnMeans(seq);
  const size_t d = seq.cols();
  for (size_t f = 0; f < seq.rows(); ++f)
    for (size_t c = 0; c < d; ++c) out.data[f * d + c] = static_cast<float>(mean[c]);
  return out;
}

const std::vector<DemoModel>& DemoModels() {
  static const std::vector<DemoModel> models = [] {
    std::vector<DemoModel> m;
    m.push_back({"copy", "the ground truth itself",
                 [](const NpyArray& s, int) { return CopySequence(s); }});
    for (int ms : {40, 80, 160})
      m.push_back({"delay_" + std::to_string(ms) + "ms",
                   "ground truth " + std::to_string(ms / 10) + " frames late",
                   [ms](const NpyArray& s, int) { return DelaySequence(s, ms / 10); }});
    for (int sigma : {2, 4, 8})
      m.push_back({"smooth_s" + std::to_string(sigma),
                   "temporal Gaussian, sigma " + std::to_string(sigma) + " frames",
                   [sigma](const NpyArray& s, int) { return SmoothSequence(s, sigma); }});
    const struct {
      const char* name;
      double sigma;
    } noise[] = {{"noise_0.02", 0.02}, {"noise_0.05", 0.05}, {"noise_0.10", 0.10}};
    for (size_t i = 0; i < 3; ++i) {
      const double sigma = noise[i].sigma;
      const uint64_t base = 0x6E6F697365000000ull + (i << 16);  // "noise"
      m.push_back({noise[i].name, "additive Gaussian noise, clamped to [0, 1]",
                   [sigma, base](const NpyArray& s, int seq) {
                     return AddNoise(s, sigma, base + static_cast<uint64_t>(seq));
                   }});
    }
    m.push_back({"frozen_upper", "eye* and brow* held at their sequence means",
                 [](const NpyArray& s, int) { return FreezeUpperFace(s); }});
    m.push_back({"mean_face", "every coefficient at its sequence mean",
                 [](const NpyArray& s, int) { return MeanFace(s); }});
    return m;
  }();
  return models;
}

const std::vector<DemoModel>& CodeDemoModels() {
  static const std::vector<DemoModel> models = [] {
    std::vector<DemoModel> m;
    for (const DemoModel& d : DemoModels())
      if (d.name == "copy" || d.name.rfind("delay_", 0) == 0 || d.name.rfind("smooth_", 0) == 0)
        m.push_back(d);
    const struct {
      const char* name;
      double sigma;
    } noise[] = {{"noise_0.25", 0.25}, {"noise_0.50", 0.50}, {"noise_1.00", 1.00}};
    for (size_t i = 0; i < 3; ++i) {
      const double sigma = noise[i].sigma;
      const uint64_t base = 0x636F646500000000ull + (i << 16);  // "code"
      m.push_back({noise[i].name,
                   "additive Gaussian noise, sigma in units of each code dimension's deviation",
                   [sigma, base](const NpyArray& s, int seq) {
                     return AddRelativeNoise(s, sigma, base + static_cast<uint64_t>(seq));
                   }});
    }
    m.push_back({"mean_face", "every code dimension at its sequence mean",
                 [](const NpyArray& s, int) { return MeanFace(s); }});
    return m;
  }();
  return models;
}

}  // namespace ae::demo
