#pragma once
/// \file
/// Inlined sine and cosine of one angle, for the kinematics hot path.
/// Thread safety: pure functions.

#include <bit>
#include <cmath>
#include <cstdint>

#include "armplan/config.hpp"

namespace armplan {

struct ARMPLAN_API SinCos {
  double s;  ///< sin(x)
  double c;  ///< cos(x)
};

namespace detail {

/// sinCos' reduction and polynomials for |x| < 1e5: x = k·π/2 + r with k the nearest integer to
/// x·2/π (a double, and in the low mantissa bits of t), s = sin r and c = cos r. Straight-line
/// code, so that it also serves as the body of loops the compiler vectorises.
struct SinCosReduced {
  double s, c, k, t;
};

[[nodiscard]] inline SinCosReduced sinCosReduced(double x) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  // π/2 = kPio2a + kPio2b + kPio2c; kPio2a and kPio2b have short mantissas.
  constexpr double kPio2a = 1.57079625129699707031e0;
  constexpr double kPio2b = 7.54978941586159635335e-8;
  constexpr double kPio2c = 5.39030285815811905290e-15;
  constexpr double kRound = 6755399441055744.0;  // 1.5·2^52
  const double t = x * kTwoOverPi + kRound;
  const double k = t - kRound;
  const double r = ((x - k * kPio2a) - k * kPio2b) - k * kPio2c;
  const double z = r * r;
  const double ps = ((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                       2.75573136213857245213e-6) *
                          z -
                      1.98412698295895385996e-4) *
                         z +
                     8.33333333332211858878e-3) *
                        z -
                    1.66666666666666307295e-1;
  const double pc = ((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                       2.75573141792967388112e-7) *
                          z +
                      2.48015872888517045348e-5) *
                         z -
                     1.38888888888730564116e-3) *
                        z +
                    4.16666666666665929218e-2;
  return {r + r * z * ps, 1.0 - 0.5 * z + z * z * pc, k, t};
}

}  // namespace detail

/// sin(x) and cos(x) together for |x| < 1e5 rad: within 2.3e-16 absolute of std::sin /
/// std::cos, and within 2 ulp plus the range reduction's 1e-30·|x| (which matters only right
/// at the zeros), checked in test_robot; larger, infinite or NaN arguments fall
/// back to the C library. The C library's sincos is an out-of-line call that costs about as
/// much as the rest of a joint's forward kinematics; this is inlined and branch-light.
///
/// Method (Cephes): x = k·π/2 + r with k the nearest integer to x·2/π (rounded by adding
/// 1.5·2^52, which leaves k in the low mantissa bits: no libm call on baseline x86-64), r
/// reduced in three parts (Cody-Waite, exact products for |k| < 2^25), then minimax
/// polynomials of degree 13 (sin) and 14 (cos) on |r| ≤ π/4; k mod 4 picks signs and swaps.
[[nodiscard]] inline SinCos sinCos(double x) {
  if (!(std::abs(x) < 1e5)) return {std::sin(x), std::cos(x)};
  const detail::SinCosReduced r = detail::sinCosReduced(x);
  switch (std::bit_cast<std::uint64_t>(r.t) & 3u) {
    case 0:
      return {r.s, r.c};
    case 1:
      return {r.c, -r.s};
    case 2:
      return {-r.s, -r.c};
    default:
      return {-r.c, r.s};
  }
}

}  // namespace armplan
