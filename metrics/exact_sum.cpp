#include "metrics/exact_sum.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "decoder/error.h"

namespace ae {
namespace {

using U128 = unsigned __int128;

// 2^127 - 1, the largest raw magnitude FromString accepts.
constexpr U128 kRawMax = (static_cast<U128>(1) << 127) - 1;

std::string DoubleText(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

void ExactSum::ThrowOutOfRange(double v) {
  throw InternalError("ExactSum::Add: value " + DoubleText(v) + ": must be finite with |v| < 2^80");
}

double ExactSum::value() const {
  // The integer-to-double conversion rounds to nearest (IEEE 754), and the
  // scaling by 2^-40 is exact (no result is subnormal).
  return std::ldexp(static_cast<double>(raw_), -kFractionBits);
}

std::string ExactSum::ToString() const {
  U128 m = raw_ < 0 ? static_cast<U128>(0) - static_cast<U128>(raw_) : static_cast<U128>(raw_);
  char digits[48];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + static_cast<int>(m % 10));
    m /= 10;
  } while (m != 0);
  std::string s;
  s.reserve(n + 1);
  if (raw_ < 0) s += '-';
  while (n > 0) s += digits[--n];
  return s;
}

bool ExactSum::FromString(const std::string& text, ExactSum* out) {
  size_t i = 0;
  const bool negative = !text.empty() && text[0] == '-';
  if (negative) i = 1;
  if (i == text.size()) return false;
  U128 m = 0;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c < '0' || c > '9') return false;
    const int d = c - '0';
    if (m > (kRawMax - d) / 10) return false;
    m = m * 10 + d;
  }
  out->raw_ = negative ? -static_cast<__int128>(m) : static_cast<__int128>(m);
  return true;
}

}  // namespace ae
