#pragma once
// Internal: tanh by one exp, for the friction model F_s·tanh(q̇/ε) evaluated in the dynamics,
// the RK4 plant and the nominal energy (glibc's tanh costs several times an exp).
#include <cmath>

namespace armplan::detail {

/// tanh(u) to 10^−16 absolute (what the friction term needs).
inline double tanhOneExp(double u) {
  const double e = std::exp(-2.0 * std::abs(u));
  return std::copysign((1.0 - e) / (1.0 + e), u);
}

}  // namespace armplan::detail
