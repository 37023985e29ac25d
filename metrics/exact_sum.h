// Exactly mergeable sums: the accumulator behind every statistic that must
// combine across frame ranges, shards and sequences bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

namespace ae {

// A sum of doubles kept as a 128-bit fixed-point integer with 2^-40
// resolution (~9.1e-13). Each added value is rounded once to the nearest
// multiple of 2^-40 (ties to even); after that, addition is integer addition,
// so the result does not depend on the order of the terms or on how they were
// split into partial sums. Range: |sum| < 2^86 (~7.7e25), far beyond any
// squared pixel or millimetre error we accumulate.
class ExactSum {
 public:
  static constexpr int kFractionBits = 40;

  // `v` must be finite with |v| < 2^80; otherwise throws ae::Error(kInternal).
  // The rounding does not depend on the floating-point rounding mode. Inline:
  // the geometry metrics add four values per upper-face vertex and frame.
  void Add(double v) {
    if (!(std::fabs(v) < 0x1p80)) ThrowOutOfRange(v);  // also NaN
    // Scaling by a power of two is exact. From 2^52 on every double is an
    // integer; below, the rounding is done by hand (floor from the exact
    // truncation, and the exact fractional part), so it is ties-to-even
    // whatever the rounding mode.
    const double scaled = v * 0x1p40;
    if (std::fabs(scaled) >= 0x1p52) {
      raw_ += static_cast<__int128>(scaled);
      return;
    }
    // Branch-free (the fractions are random, so branches mispredict).
    int64_t r = static_cast<int64_t>(scaled);  // towards zero, exact
    double floor = static_cast<double>(r);     // exact: |r| < 2^52
    const bool above = floor > scaled;         // a negative non-integer
    r -= above;
    floor -= above ? 1.0 : 0.0;
    const double frac = scaled - floor;  // in [0, 1]; 1 only by rounding a tiny negative
    r += (frac > 0.5) | ((frac == 0.5) & ((r & 1) != 0));
    raw_ += r;
  }
  void Add(const ExactSum& other) { raw_ += other.raw_; }
  // Removes a partial sum added before, exactly (e.g. a prefix-sum difference).
  void Subtract(const ExactSum& other) { raw_ -= other.raw_; }
  // The sum, rounded to the nearest double.
  double value() const;
  bool operator==(const ExactSum& o) const { return raw_ == o.raw_; }
  bool operator!=(const ExactSum& o) const { return raw_ != o.raw_; }

  // The raw integer (sum x 2^40) in decimal, e.g. "-1099511627776" for -1.
  std::string ToString() const;
  // Parses ToString()'s format (an optional '-' and decimal digits, |raw| <
  // 2^127); false on anything else, leaving `out` unchanged.
  static bool FromString(const std::string& text, ExactSum* out);
  // The raw integer as two's-complement halves, for binary storage (.npy
  // int64 pairs): raw = high * 2^64 + (uint64)low.
  int64_t high() const { return static_cast<int64_t>(raw_ >> 64); }
  int64_t low() const { return static_cast<int64_t>(static_cast<uint64_t>(raw_)); }
  static ExactSum FromParts(int64_t high, int64_t low) {
    ExactSum s;
    const unsigned __int128 u =
        (static_cast<unsigned __int128>(static_cast<uint64_t>(high)) << 64) |
        static_cast<uint64_t>(low);
    s.raw_ = static_cast<__int128>(u);
    return s;
  }

 private:
  [[noreturn]] static void ThrowOutOfRange(double v);
  __int128 raw_ = 0;
};

}  // namespace ae
