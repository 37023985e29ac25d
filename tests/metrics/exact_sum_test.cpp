#include "metrics/exact_sum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "decoder/error.h"

namespace ae {
namespace {

std::vector<double> RandomValues(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-50, 40);
  std::vector<double> v(n);
  for (double& x : v) x = std::ldexp(mantissa(rng), exponent(rng));
  return v;
}

TEST(ExactSum, OrderAndSplitDoNotChangeTheSum) {
  std::vector<double> v = RandomValues(5000, 1);
  ExactSum forward;
  for (double x : v) forward.Add(x);

  std::reverse(v.begin(), v.end());
  ExactSum backward;
  for (double x : v) backward.Add(x);
  EXPECT_EQ(forward, backward);

  std::shuffle(v.begin(), v.end(), std::mt19937_64(2));
  ExactSum shuffled;
  for (double x : v) shuffled.Add(x);
  EXPECT_EQ(forward, shuffled);

  // Partial sums over uneven splits, merged in another order.
  for (size_t split : {size_t{1}, size_t{17}, size_t{2500}, size_t{4999}}) {
    ExactSum a, b, c;
    for (size_t i = 0; i < split; ++i) a.Add(v[i]);
    for (size_t i = split; i < v.size(); ++i) (i % 2 ? b : c).Add(v[i]);
    ExactSum merged;
    merged.Add(c);
    merged.Add(a);
    merged.Add(b);
    EXPECT_EQ(merged.ToString(), forward.ToString()) << "split " << split;
  }
  // The plain double sum is close to the exact one.
  double naive = 0, magnitude = 0;
  for (double x : v) naive += x, magnitude += std::fabs(x);
  EXPECT_NEAR(forward.value(), naive, 1e-12 * magnitude);
}

TEST(ExactSum, SubtractUndoesAdd) {
  const std::vector<double> v = RandomValues(100, 3);
  ExactSum total, first;
  for (size_t i = 0; i < v.size(); ++i) {
    total.Add(v[i]);
    if (i < 40) first.Add(v[i]);
  }
  ExactSum rest;
  for (size_t i = 40; i < v.size(); ++i) rest.Add(v[i]);
  total.Subtract(first);
  EXPECT_EQ(total, rest);
}

TEST(ExactSum, RawStringsAndNegativeValues) {
  ExactSum minus_one;
  minus_one.Add(-1.0);
  EXPECT_EQ(minus_one.ToString(), "-1099511627776");
  EXPECT_EQ(minus_one.value(), -1.0);
  EXPECT_EQ(ExactSum().ToString(), "0");

  ExactSum s;
  s.Add(2.5);
  s.Add(-4.0);
  EXPECT_EQ(s.value(), -1.5);
  EXPECT_EQ(s.ToString(), "-1649267441664");

  for (double x : {0.0, 1.0, -1.0, 1e-12, -3.75e20, 123456.789, -std::ldexp(1.0, 79)}) {
    ExactSum a;
    a.Add(x);
    ExactSum b;
    ASSERT_TRUE(ExactSum::FromString(a.ToString(), &b)) << a.ToString();
    EXPECT_EQ(a, b);
    EXPECT_EQ(b.ToString(), a.ToString());
  }
  const std::vector<double> v = RandomValues(1000, 4);
  ExactSum big;
  for (double x : v) big.Add(x * 1e9);
  ExactSum back;
  ASSERT_TRUE(ExactSum::FromString(big.ToString(), &back));
  EXPECT_EQ(back, big);
}

TEST(ExactSum, RoundsTiesToEven) {
  const auto raw = [](double v) {
    ExactSum s;
    s.Add(v);
    return s.ToString();
  };
  const double half = std::ldexp(1.0, -41);  // half a unit of 2^-40
  EXPECT_EQ(raw(half), "0");
  EXPECT_EQ(raw(3 * half), "2");
  EXPECT_EQ(raw(5 * half), "2");
  EXPECT_EQ(raw(-half), "0");
  EXPECT_EQ(raw(-3 * half), "-2");
  EXPECT_EQ(raw(std::ldexp(1.0, -42)), "0");
  EXPECT_EQ(raw(std::ldexp(3.0, -42)), "1");  // 0.75 units
  EXPECT_EQ(raw(std::ldexp(1.0, -40)), "1");
  EXPECT_EQ(raw(std::numeric_limits<double>::denorm_min()), "0");
}

// The rounding as first written (std::floor and the exact fractional part),
// which the inline Add must reproduce on every value.
__int128 ReferenceRaw(double v) {
  const double scaled = v * 0x1p40;
  if (std::fabs(scaled) >= 0x1p52) return static_cast<__int128>(scaled);
  const double floor = std::floor(scaled);
  const double frac = scaled - floor;
  int64_t r = static_cast<int64_t>(floor);
  if (frac > 0.5 || (frac == 0.5 && (r & 1) != 0)) ++r;
  return r;
}

TEST(ExactSum, AddRoundsAsTheFloorFormulaDoes) {
  std::vector<double> values = RandomValues(200000, 7);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> units(-(int64_t{1} << 53), int64_t{1} << 53);
  for (int i = 0; i < 100000; ++i) {
    // Exact ties and near-ties at every magnitude up to the 2^52 switch.
    const double k = static_cast<double>(units(rng) >> (i % 50));
    values.push_back(std::ldexp(k + 0.5, -40));
    values.push_back(std::ldexp(k, -41));
    values.push_back(std::nextafter(std::ldexp(k + 0.5, -40), 0.0));
  }
  for (double v : {0.0, -0.0, 1e-300, -1e-300, 0x1p12, -0x1p12, std::nextafter(0x1p12, 0.0),
                   -std::nextafter(0x1p12, 0.0), 0x1p79, -0x1p79})
    values.push_back(v);
  for (double v : values) {
    ExactSum s;
    s.Add(v);
    ExactSum want;
    const __int128 r = ReferenceRaw(v);
    want = ExactSum::FromParts(static_cast<int64_t>(r >> 64),
                               static_cast<int64_t>(static_cast<uint64_t>(r)));
    ASSERT_EQ(s.ToString(), want.ToString()) << "value " << v;
  }
}

TEST(ExactSum, ValueRoundsToNearestDouble) {
  // raw = 2^100 + 2^47 + 1: just above half an ulp of 2^100 (2^48), so the
  // nearest double is 2^100 + 2^48; the value is that times 2^-40.
  ExactSum s;
  ASSERT_TRUE(ExactSum::FromString("1267650600228229542234191560705", &s));
  EXPECT_EQ(s.value(), std::ldexp(1.0, 60) + std::ldexp(1.0, 8));
  ExactSum t;
  ASSERT_TRUE(ExactSum::FromString("1267650600228229542234191560704", &t));  // 2^100 + 2^47
  EXPECT_EQ(t.value(), std::ldexp(1.0, 60));                                 // tie to even
}

TEST(ExactSum, RejectsBadValuesAndStrings) {
  ExactSum s;
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        std::ldexp(1.0, 80), -std::ldexp(1.0, 80)}) {
    try {
      s.Add(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInternal);
    }
  }
  EXPECT_EQ(s, ExactSum());

  ExactSum out;
  out.Add(7.0);
  const ExactSum before = out;
  for (const char* bad : {"", "-", "+1", " 1", "1 ", "1.5", "0x10", "1e3", "--1",
                          "170141183460469231731687303715884105728"}) {
    EXPECT_FALSE(ExactSum::FromString(bad, &out)) << bad;
    EXPECT_EQ(out, before);
  }
  EXPECT_TRUE(ExactSum::FromString("170141183460469231731687303715884105727", &out));
  EXPECT_EQ(out.ToString(), "170141183460469231731687303715884105727");
  EXPECT_TRUE(ExactSum::FromString("-170141183460469231731687303715884105727", &out));
  EXPECT_EQ(out.ToString(), "-170141183460469231731687303715884105727");
}

TEST(ExactSum, PartsRoundTrip) {
  ExactSum s;
  s.Add(-123456.5);
  const ExactSum back = ExactSum::FromParts(s.high(), s.low());
  EXPECT_EQ(back, s);
}

}  // namespace
}  // namespace ae
