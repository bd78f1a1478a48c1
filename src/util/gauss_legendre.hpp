#pragma once
// Internal: Gauss–Legendre rules on [−1, 1]; the 16-node one with the Legendre polynomials at
// its nodes for the nominal energy, smaller ones for the trajectory stage's optimiser.
#include <array>
#include <cmath>

namespace armplan::detail {

constexpr int kNodes = 16;  // Gauss–Legendre nodes per panel (interpolant degree 15)

struct GaussLegendre {
  std::array<double, kNodes> x{}, w{};
  // P_k(x_i) for k < kNodes, node-major.
  std::array<double, kNodes * kNodes> P{};
};

inline void legendre(double x, double* P) {
  P[0] = 1.0;
  P[1] = x;
  for (int k = 1; k + 1 < kNodes; ++k)
    P[k + 1] = ((2.0 * k + 1.0) * x * P[k] - k * P[k - 1]) / (k + 1.0);
}

/// An M-node Gauss–Legendre rule on [−1, 1].
template <int M>
struct Rule {
  std::array<double, M> x{}, w{};
};

/// Nodes and weights by Newton's method on P_M (converges from the Chebyshev guesses).
template <int M>
Rule<M> computeRule() {
  Rule<M> r;
  for (int i = 0; i < M; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (M + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 1; k < M; ++k) {
        const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
        p0 = p1;
        p1 = p2;
      }
      dp = M * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    r.x[static_cast<size_t>(i)] = x;
    r.w[static_cast<size_t>(i)] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return r;
}

/// The M-node rule, computed once.
template <int M>
const Rule<M>& gaussLegendreRule() {
  static const Rule<M> r = computeRule<M>();
  return r;
}

/// The 16-node rule with the Legendre polynomials at its nodes.
inline const GaussLegendre& gaussLegendre() {
  static const GaussLegendre g = [] {
    GaussLegendre r;
    const Rule<kNodes>& rule = gaussLegendreRule<kNodes>();
    r.x = rule.x;
    r.w = rule.w;
    for (int i = 0; i < kNodes; ++i)
      legendre(r.x[static_cast<size_t>(i)], &r.P[static_cast<size_t>(i * kNodes)]);
    return r;
  }();
  return g;
}

}  // namespace armplan::detail
