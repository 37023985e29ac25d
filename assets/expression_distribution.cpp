#include "assets/expression_distribution.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "assets/arkit.h"
#include "decoder/coefficient_file.h"
#include "decoder/error.h"

namespace ae {
namespace {

// The "random" mixture (header): shares of the three kinds of draw, the
// noise of the noisy and over-driven kinds, the over-drive gain and the
// clamp range.
constexpr double kUniformShare = 0.5, kNoisyShare = 0.3;
constexpr double kNoisySd = 0.15, kOverdriveSd = 0.05, kOverdriveGain = 1.5;
constexpr double kRandomMin = -0.2, kRandomMax = 1.5;

}  // namespace

const std::vector<ExpressionDistribution>& AllExpressionDistributions() {
  static const std::vector<ExpressionDistribution> all = {ExpressionDistribution::kPlausible,
                                                          ExpressionDistribution::kRandom,
                                                          ExpressionDistribution::kRealistic};
  return all;
}

const char* ExpressionDistributionName(ExpressionDistribution d) {
  switch (d) {
    case ExpressionDistribution::kPlausible:
      return "plausible";
    case ExpressionDistribution::kRandom:
      return "random";
    case ExpressionDistribution::kRealistic:
      return "realistic";
  }
  return "?";
}

ExpressionDistribution ParseExpressionDistribution(const std::string& name,
                                                   const std::string& context) {
  for (ExpressionDistribution d : AllExpressionDistributions())
    if (name == ExpressionDistributionName(d)) return d;
  throw UsageError(context + " = '" + name +
                   "': unknown distribution (plausible, random or realistic)");
}

DistributionSampler::DistributionSampler(ExpressionDistribution distribution, uint64_t seed)
    : distribution_(distribution), sampler_(seed) {
  // The realistic stream gets its own generator; sampler_ stays unused.
  if (distribution_ == ExpressionDistribution::kRealistic)
    realistic_ = std::make_unique<RealisticExpressions>(seed);
}

DistributionSampler::~DistributionSampler() = default;
DistributionSampler::DistributionSampler(DistributionSampler&&) noexcept = default;
DistributionSampler& DistributionSampler::operator=(DistributionSampler&&) noexcept = default;

std::vector<float> DistributionSampler::Next() {
  switch (distribution_) {
    case ExpressionDistribution::kPlausible:
      return sampler_.Next();
    case ExpressionDistribution::kRealistic:
      return realistic_->Next();
    case ExpressionDistribution::kRandom:
      break;
  }
  const double kind = sampler_.Uniform();
  std::vector<float> w;
  if (kind < kUniformShare) {
    w.resize(assets::kArkitCount);
    for (float& v : w) v = static_cast<float>(sampler_.Uniform());
    return w;
  }
  w = sampler_.Next();
  const bool noisy = kind < kUniformShare + kNoisyShare;
  for (float& v : w) {
    const double g = sampler_.Normal();
    const double x = noisy ? v + kNoisySd * g : kOverdriveGain * v + kOverdriveSd * g;
    v = static_cast<float>(std::clamp(x, kRandomMin, kRandomMax));
  }
  return w;
}

DistributionMix ParseDistributionMix(const std::string& text, const std::string& context) {
  DistributionMix mix;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t eq = item.find('=');
    const std::string name = item.substr(0, eq);
    double share = 1.0;
    if (eq != std::string::npos) {
      const std::string value = item.substr(eq + 1);
      char* end = nullptr;
      share = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(share) || share < 0)
        throw UsageError(context + " item '" + item +
                         "': the share must be a finite number >= 0 (NAME=SHARE)");
    }
    mix.emplace_back(ParseExpressionDistribution(name, context + " item '" + item + "': name"),
                     share);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (std::string p = ValidateDistributionMix(mix, context); !p.empty()) throw UsageError(p);
  return mix;
}

std::string FormatDistributionMix(const DistributionMix& mix) {
  std::string s;
  for (const auto& [d, share] : mix)
    s += (s.empty() ? "" : ",") + std::string(ExpressionDistributionName(d)) + "=" +
         FormatNumber(share);
  return s;
}

std::string ValidateDistributionMix(const DistributionMix& mix, const std::string& field) {
  if (mix.empty()) return field + ": empty: name at least one distribution";
  double sum = 0;
  for (size_t i = 0; i < mix.size(); ++i) {
    const auto& [d, share] = mix[i];
    const std::string name = ExpressionDistributionName(d);
    if (!(std::isfinite(share) && share >= 0))
      return field + " share of " + name + " = " + FormatNumber(share) + ": must be >= 0";
    for (size_t j = 0; j < i; ++j)
      if (mix[j].first == d) return field + ": " + name + " appears twice";
    sum += share;
  }
  if (!(sum > 0)) return field + " = " + FormatDistributionMix(mix) + ": shares sum to 0";
  return "";
}

std::vector<ExpressionDistribution> AssignDistributions(const DistributionMix& mix, int frames) {
  if (std::string p = ValidateDistributionMix(mix, "mix"); !p.empty()) throw UsageError(p);
  const size_t n = mix.size();
  double sum = 0;
  for (const auto& m : mix) sum += m.second;
  // Largest remainder: floors first, then one more for the largest
  // fractional parts (ties: earlier in the mix).
  std::vector<long> quota(n);
  std::vector<double> frac(n);
  long given = 0;
  for (size_t i = 0; i < n; ++i) {
    const double exact = mix[i].second / sum * frames;
    quota[i] = static_cast<long>(std::floor(exact));
    frac[i] = exact - quota[i];
    given += quota[i];
  }
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return frac[a] > frac[b]; });
  for (size_t k = 0; given < frames; ++k, ++given) ++quota[order[k % n]];
  // Interleave: frame f goes to the distribution with the largest deficit
  // quota * (f + 1) / frames - assigned (integer arithmetic: exact).
  std::vector<ExpressionDistribution> out(frames);
  std::vector<long> assigned(n, 0);
  for (int f = 0; f < frames; ++f) {
    size_t best = n;
    long best_num = 0;
    for (size_t i = 0; i < n; ++i) {
      if (assigned[i] >= quota[i]) continue;
      const long num = quota[i] * (f + 1) - assigned[i] * frames;  // deficit x frames
      if (best == n || num > best_num) best = i, best_num = num;
    }
    out[f] = mix[best].first;
    ++assigned[best];
  }
  return out;
}

}  // namespace ae
