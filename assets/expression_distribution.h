// The three expression distributions the landmark detector is trained and
// benched on (issues 12 and 18), one selectable concept:
//
//   "plausible": ExpressionSampler, a few sparse plausible actions, in [0, 1];
//   "random":    what untrained, noisy or over-driven models output, a
//                mixture per draw:
//                  50%  every one of the 52 channels independently
//                       uniform in [0, 1);
//                  30%  a plausible draw + N(0, 0.15) on every channel;
//                  20%  a plausible draw x 1.5 (over-drive) + N(0, 0.05)
//                       on every channel;
//                the last two clamped to [-0.2, 1.5]: the decoder takes any
//                finite weight (decoder/decoder.h), and regression heads
//                without an output squashing produce small negative and
//                over-unity weights; -0.2 / 1.5 bound them to what such
//                models plausibly emit, the shapes stay faces;
//   "realistic": RealisticExpressions::Next(), capture-like motion.
//
// A mix assigns each frame of a set one distribution: exact counts from the
// shares (largest remainder), interleaved so every prefix of the frames is
// as close to the shares as possible. Deterministic, no random draws.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "assets/expression_sampler.h"
#include "assets/realistic_expressions.h"

namespace ae {

enum class ExpressionDistribution { kPlausible, kRandom, kRealistic };

// All three, in the enum's order.
const std::vector<ExpressionDistribution>& AllExpressionDistributions();
// "plausible", "random", "realistic".
const char* ExpressionDistributionName(ExpressionDistribution d);
// The inverse; an unknown name throws ae::Error(kUsage):
//   "<context> = 'x': unknown distribution (plausible, random or realistic)".
ExpressionDistribution ParseExpressionDistribution(const std::string& name,
                                                   const std::string& context);

// Draws 52 ARKit weights (assets/arkit.h order) from one distribution.
// kPlausible gives exactly ExpressionSampler(seed).Next(), draw for draw.
class DistributionSampler {
 public:
  DistributionSampler(ExpressionDistribution distribution, uint64_t seed);
  ~DistributionSampler();
  DistributionSampler(DistributionSampler&&) noexcept;
  DistributionSampler& operator=(DistributionSampler&&) noexcept;

  std::vector<float> Next();
  ExpressionDistribution distribution() const { return distribution_; }

 private:
  ExpressionDistribution distribution_;
  ExpressionSampler sampler_;                        // plausible draws and the mixture's
  std::unique_ptr<RealisticExpressions> realistic_;  // kRealistic only
};

// (distribution, share) pairs; shares are relative (normalised by their sum).
using DistributionMix = std::vector<std::pair<ExpressionDistribution, double>>;

// "plausible=0.4,random=0.3,realistic=0.3" ("NAME" alone = share 1). A bad
// item throws ae::Error(kUsage) naming `context`, the item and the rule.
DistributionMix ParseDistributionMix(const std::string& text, const std::string& context);
// The inverse ("plausible=0.4,random=0.3,realistic=0.3", shares as %g).
std::string FormatDistributionMix(const DistributionMix& mix);
// "" when valid, else the problem naming `field`: non-empty, shares finite
// and >= 0 with a positive sum, no distribution twice.
std::string ValidateDistributionMix(const DistributionMix& mix, const std::string& field);

// Frame f (0 .. frames-1) -> its distribution. Counts are the shares x frames
// rounded by largest remainder (ties: earlier in the mix); frame f goes to
// the distribution furthest behind its quota's pro-rata count at f + 1
// (ties: earlier in the mix). A mix of one distribution gives it everywhere.
// The mix must be valid (ValidateDistributionMix), else ae::Error(kUsage).
std::vector<ExpressionDistribution> AssignDistributions(const DistributionMix& mix, int frames);

}  // namespace ae
