#pragma once
// Internal: tanh by one exp, for the friction model F_s·tanh(q̇/ε) evaluated in the dynamics,
// the RK4 plant and the nominal energy (glibc's tanh costs several times an exp), and the exp
// of the nominal energy's vectorised friction loops.
#include <bit>
#include <cmath>
#include <cstdint>

namespace armplan::detail {

/// tanh(u) to 10^−16 absolute (what the friction term needs).
inline double tanhOneExp(double u) {
  const double e = std::exp(-2.0 * std::abs(u));
  return std::copysign((1.0 - e) / (1.0 + e), u);
}

/// e^x for x in [−40.1, 0] (the friction's e^−2|u|, its argument clamped by the caller where
/// tanh is ±1 anyway), within 2 ulp (test_sim), in straight-line code that vectorises: x = k·ln 2 +
/// r with |r| <= ln 2 / 2 (k by the 1.5·2^52 rounding trick, ln 2 in two parts), e^r by its Taylor
/// series to r^13 (truncation below 10^−17 relative), and 2^k built in the exponent bits.
inline double expNonPositive(double x) {
  constexpr double kLog2e = 1.4426950408889634074, kRound = 6755399441055744.0;  // 1.5·2^52
  constexpr double kLn2Hi = 6.93147180369123816490e-1, kLn2Lo = 1.90821492927058770002e-10;
  const double t = x * kLog2e + kRound;
  const double k = t - kRound;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  // Σ r^m/m! for m <= 13 by Horner's scheme.
  const double e =
      1.0 +
      r * (1.0 +
           r * (1.0 / 2 +
                r * (1.0 / 6 +
                     r * (1.0 / 24 +
                          r * (1.0 / 120 +
                               r * (1.0 / 720 +
                                    r * (1.0 / 5040 +
                                         r * (1.0 / 40320 +
                                              r * (1.0 / 362880 +
                                                   r * (1.0 / 3628800 +
                                                        r * (1.0 / 39916800 +
                                                             r * (1.0 / 479001600 +
                                                                  r * (1.0 /
                                                                       6227020800.0)))))))))))));
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(t) - std::bit_cast<std::uint64_t>(kRound);
  return e * std::bit_cast<double>((bits + 1023u) << 52);
}

}  // namespace armplan::detail
