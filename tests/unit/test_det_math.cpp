#include <catch2/catch.hpp>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "flex/common/det_math.hpp"

namespace {

// The distance in units in the last place: finite doubles are ordered like their bit patterns
// read as integers once the negative ones are mirrored below zero (-0.0 and +0.0 both map to 0).
std::int64_t ulps_between(double a, double b) {
  const auto key = [](double x) {
    const auto bits = std::bit_cast<std::int64_t>(x);
    return bits < 0 ? std::numeric_limits<std::int64_t>::min() - bits : bits;
  };
  const std::int64_t d = key(a) - key(b);  // no overflow: |a|, |b| far below the largest double here
  return d < 0 ? -d : d;
}

// The header's "a few ulp", made concrete. sqrt: Newton's iteration converged ends on the
// correctly rounded root or its neighbour. sinc: the series summed in double, its worst case over
// |x| <= 2 (4 ulp; before this test counted ulps it claimed 2, which sin and sinc do not meet).
// sin = x * sinc(x): sinc's relative error, which is up to twice as many ulp where the product
// falls in a lower binade than sinc, plus the product's rounding and the reference's: 2 * 4 + 1.
constexpr std::int64_t kSqrtUlps = 1, kSincUlps = 4, kSinUlps = 2 * kSincUlps + 1;

}  // namespace

TEST_CASE("ulps_between counts representable doubles", "[det_math]") {
  CHECK(ulps_between(1.0, std::nextafter(1.0, 2.0)) == 1);
  CHECK(ulps_between(1.0, std::nextafter(std::nextafter(1.0, 0.0), 0.0)) == 2);
  CHECK(ulps_between(-0.0, 0.0) == 0);
  CHECK(ulps_between(-std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::denorm_min()) == 2);
  CHECK(ulps_between(-1.5, -1.5) == 0);
}

TEST_CASE("deterministic sin, sinc and sqrt agree with <cmath> to a few ulp (sqrt 1, sinc 4, sin 9)", "[det_math]") {
  std::mt19937_64 rng(0x5eed0101);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  for (int i = 0; i < 20000; ++i) {
    const double x = angle(rng);
    INFO("x = " << x);
    CHECK(ulps_between(flex::det::sin(x), std::sin(x)) <= kSinUlps);
    if (x != 0.0) {
      // The reference quotient in long double, rounded once: a double sin(x) / x would add its
      // own rounding (up to an ulp) to the comparison.
      const auto reference = static_cast<double>(std::sin(static_cast<long double>(x)) / static_cast<long double>(x));
      CHECK(ulps_between(flex::det::sinc(x), reference) <= kSincUlps);
    }
  }
  std::uniform_real_distribution<double> exponent(-30.0, 30.0);
  for (int i = 0; i < 20000; ++i) {
    const double v = std::pow(10.0, exponent(rng));
    INFO("v = " << v);
    CHECK(ulps_between(flex::det::sqrt(v), std::sqrt(v)) <= kSqrtUlps);  // std::sqrt: correctly rounded
  }
  CHECK(flex::det::sqrt(0.0) == 0.0);
  CHECK(flex::det::sqrt(-1.0) == 0.0);
  CHECK(flex::det::sinc(1e-9) == 1.0);
}
