// The pieces of the nominal energy's quadrature: tables built once, and the lane kernels
// behind the entry points (each kernel compiled for the baseline and for AVX2).
#include "power_quadrature.hpp"

#include "../util/tanh.hpp"

namespace armplan::detail {
namespace {

/// The monomial coefficients of the Legendre polynomials: P_k(x) = Σ_m A[k][m]·x^m, k-major.
const std::array<double, kNodes * kNodes>& legendreMonomials() {
  static const std::array<double, kNodes* kNodes> a = [] {
    std::array<double, kNodes * kNodes> out{};
    out[0] = 1.0;           // P_0
    out[kNodes + 1] = 1.0;  // P_1
    for (int k = 1; k + 1 < kNodes; ++k)
      for (int m = 0; m < kNodes; ++m) {
        const double up = m > 0 ? out[static_cast<size_t>(k * kNodes + m - 1)] : 0.0;
        out[static_cast<size_t>((k + 1) * kNodes + m)] =
            ((2.0 * k + 1.0) * up - k * out[static_cast<size_t>((k - 1) * kNodes + m)]) / (k + 1.0);
      }
    return out;
  }();
  return a;
}

// The kernels of toMonomials, polynomialAtNodes and jointPower (documented in the header).
ARMPLAN_LANE_KERNEL void toMonomialsLanes(const double* __restrict c, double* __restrict a) {
  const auto& A = legendreMonomials();
  // Even and odd k summed apart: two dependency chains of half the length.
  double even[kNodes] = {}, odd[kNodes] = {};
  for (int k = 0; k < kNodes; k += 2)
    for (int m = 0; m < kNodes; ++m) {
      even[m] += c[k] * A[static_cast<size_t>(k * kNodes + m)];
      odd[m] += c[k + 1] * A[static_cast<size_t>((k + 1) * kNodes + m)];
    }
  for (int m = 0; m < kNodes; ++m) a[m] = even[m] + odd[m];
}

ARMPLAN_LANE_KERNEL void polynomialAtNodesLanes(const double* __restrict a,
                                                const double* __restrict x,
                                                double* __restrict out) {
  for (int i = 0; i < kNodes; ++i) out[i] = polynomialAt(a, x[i]);
}

ARMPLAN_LANE_KERNEL void jointPowerLanes(const JointPower& k, bool quasi, double inv_eps,
                                         double inv_h, int count, const double* __restrict tau,
                                         const double* __restrict dtau, const double* __restrict qd,
                                         const double* __restrict qdd, double* __restrict i,
                                         double* __restrict V, double* __restrict p) {
  const double sign = k.sign;
  double min_speed = std::numeric_limits<double>::infinity();
  for (int m = 0; m < count; ++m) min_speed = std::min(min_speed, std::abs(qd[m]));
  double* f = p;  // tanh(q̇/ε), then the power
  if (min_speed * inv_eps >= kFlatFriction) {
    for (int m = 0; m < count; ++m) f[m] = sign * qd[m] < 0.0 ? -1.0 : 1.0;
  } else {
    // |q̇| capped at 20ε (the cap a run-time value, so the compiler cannot fold the capped
    // lanes into a branch).
    const double cap = kFlatFriction / inv_eps;
    for (int m = 0; m < count; ++m) {
      const double v = sign * qd[m];
      const double e = detail::expNonPositive(-2.0 * inv_eps * std::min(std::abs(v), cap));
      const double t = (1.0 - e) / (1.0 + e);
      f[m] = v < 0.0 ? -t : t;
    }
  }
  const double ki = k.inv_nkt, kv = k.viscous, kc = k.coulomb, kr = k.resistance, ke = k.ken;
  if (quasi) {
    for (int m = 0; m < count; ++m) {
      const double v = sign * qd[m];
      const double cur = (tau[m] + kv * v + kc * f[m]) * ki;
      const double u = kr * cur + ke * v;
      i[m] = cur;
      V[m] = u;
      p[m] = u * cur;
    }
  } else {
    const double kl = k.inductance * ki, kf = kc * inv_eps;
    for (int m = 0; m < count; ++m) {
      const double v = sign * qd[m];
      const double cur = (tau[m] + kv * v + kc * f[m]) * ki;
      const double u = kr * cur + ke * v +
                       kl * (sign * dtau[m] * inv_h + (kv + kf * (1.0 - f[m] * f[m])) * qdd[m]);
      i[m] = cur;
      V[m] = u;
      p[m] = u * cur;
    }
  }
}

}  // namespace

/// The interpolant's Legendre coefficients from τ at the nodes: c_k = Σ_i M[k][i]·τ_i with
/// M[k][i] = (2k+1)/2·w_i·P_k(x_i), k-major (exact: GL16 integrates degree 31).
const std::array<double, kNodes * kNodes>& projection() {
  static const std::array<double, kNodes* kNodes> m = [] {
    const GaussLegendre& gl = gaussLegendre();
    std::array<double, kNodes * kNodes> out{};
    for (int k = 0; k < kNodes; ++k)
      for (int i = 0; i < kNodes; ++i)
        out[static_cast<size_t>(k * kNodes + i)] = 0.5 * (2.0 * k + 1.0) *
                                                   gl.w[static_cast<size_t>(i)] *
                                                   gl.P[static_cast<size_t>(i * kNodes + k)];
    return out;
  }();
  return m;
}

/// The sign-change grid x_g = −1 + 2g/kRootGrid.
const std::array<double, kGrid>& gridPoints() {
  static const std::array<double, kGrid> t = [] {
    std::array<double, kGrid> out{};
    for (int g = 0; g < kGrid; ++g) out[static_cast<size_t>(g)] = -1.0 + 2.0 * g / kRootGrid;
    return out;
  }();
  return t;
}

/// Legendre values at the sign-change grid x_g = −1 + 2g/kRootGrid, grid-major.
const std::array<double, kGrid * kNodes>& gridLegendre() {
  static const std::array<double, kGrid* kNodes> t = [] {
    std::array<double, kGrid * kNodes> out{};
    for (int g = 0; g < kGrid; ++g)
      detail::legendre(-1.0 + 2.0 * g / kRootGrid, &out[static_cast<size_t>(g * kNodes)]);
    return out;
  }();
  return t;
}

/// The sign-change grid and the Gauss–Legendre nodes as sample points.
const SamplePoints<kGrid>& gridSamples() {
  static const SamplePoints<kGrid> t(gridPoints().data());
  return t;
}

const SamplePoints<kNodes>& nodeSamples() {
  static const SamplePoints<kNodes> t(gaussLegendre().x.data());
  return t;
}

void toMonomials(const double* c, double* a) {
  toMonomialsLanes(c, a);
}

void polynomialAtNodes(const double* a, const double* x, double* out) {
  polynomialAtNodesLanes(a, x, out);
}

void jointPower(const JointPower& k, bool quasi, double inv_eps, double inv_h, int count,
                const double* tau, const double* dtau, const double* qd, const double* qdd,
                double* i, double* V, double* p) {
  jointPowerLanes(k, quasi, inv_eps, inv_h, count, tau, dtau, qd, qdd, i, V, p);
}

}  // namespace armplan::detail
