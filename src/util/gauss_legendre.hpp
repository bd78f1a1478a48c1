#pragma once
// Internal: the 16-node Gauss–Legendre rule on [−1, 1] with the Legendre polynomials at its
// nodes, shared by the nominal energy and the trajectory stage's energy.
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

/// Nodes and weights by Newton's method on P_m (converges from the Chebyshev guesses).
inline const GaussLegendre& gaussLegendre() {
  static const GaussLegendre g = [] {
    GaussLegendre r;
    const int m = kNodes;
    for (int i = 0; i < m; ++i) {
      double x = std::cos(M_PI * (i + 0.75) / (m + 0.5));
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int k = 1; k < m; ++k) {
          const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
          p0 = p1;
          p1 = p2;
        }
        dp = m * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      r.x[static_cast<size_t>(i)] = x;
      r.w[static_cast<size_t>(i)] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    for (int i = 0; i < m; ++i)
      legendre(r.x[static_cast<size_t>(i)], &r.P[static_cast<size_t>(i * m)]);
    return r;
  }();
  return g;
}

}  // namespace armplan::detail
