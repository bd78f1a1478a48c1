#pragma once
// Internal: the pieces of the nominal energy's quadrature (nominal_energy.cpp): the Legendre
// tables of a 16-node panel, the interpolant in monomial form, the sign-change grid, the
// one-rule resolution test and a joint's electrical power at a batch of points.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "../util/gauss_legendre.hpp"
#include "../util/lane_kernel.hpp"

namespace armplan::detail {

constexpr int kRootGrid = 16;  // sign-change search cells per panel
constexpr int kGrid = kRootGrid + 1;
/// |q̇|/ε above which tanh(q̇/ε) is ±1 in double precision (1 − tanh(20) < 10^−17).
constexpr double kFlatFriction = 20.0;

/// The interpolant's Legendre coefficients from τ at the nodes: c_k = Σ_i M[k][i]·τ_i with
/// M[k][i] = (2k+1)/2·w_i·P_k(x_i), k-major (exact: GL16 integrates degree 31).
const std::array<double, kNodes * kNodes>& projection();

/// Σ_k c_k P_k as a polynomial in x: a_m = Σ_k c_k·A[k][m] (the series' terms decay, so the
/// monomial form loses nothing that matters on [−1, 1]).
void toMonomials(const double* c, double* a);

/// Σ_{m<kNodes} a_m·x^m by Estrin's scheme (pairs of coefficients joined by x, x², x⁴, x⁸: a
/// dependency chain of depth 4 where Horner's is 15).
ARMPLAN_LANE_INLINE double polynomialAt(const double* __restrict a, double x1) {
  static_assert(kNodes == 16, "Estrin's scheme below is written for 16 coefficients");
  const double x2 = x1 * x1, x4 = x2 * x2, x8 = x4 * x4;
  double b[8];
  for (int k = 0; k < 8; ++k) b[k] = a[2 * k] + a[2 * k + 1] * x1;
  const double c0 = b[0] + b[1] * x2, c1 = b[2] + b[3] * x2, c2 = b[4] + b[5] * x2,
               c3 = b[6] + b[7] * x2;
  return (c0 + c1 * x4) + (c2 + c3 * x4) * x8;
}

/// out[i] = polynomialAt(a, x[i]) at the kNodes points x, run across the points (vectorised).
void polynomialAtNodes(const double* a, const double* x, double* out);

/// The sign-change grid x_g = −1 + 2g/kRootGrid.
const std::array<double, kGrid>& gridPoints();

/// Legendre values at the sign-change grid x_g = −1 + 2g/kRootGrid, grid-major.
const std::array<double, kGrid * kNodes>& gridLegendre();

/// Sample points in [−1, 1], monotone, with what resolvedByOneRule needs of their spacing:
/// the inverse gaps 1/|x_i − x_{i−1}| and the widest gap (the ends' included).
template <int N>
struct SamplePoints {
  std::array<double, N> inv_dx{};
  double gap = 0.0;
  explicit SamplePoints(const double* points) {
    gap = std::max(1.0 - std::abs(points[0]), 1.0 - std::abs(points[N - 1]));
    for (int i = 1; i < N; ++i) {
      const double dx = std::abs(points[i] - points[i - 1]);
      inv_dx[static_cast<size_t>(i)] = 1.0 / dx;
      gap = std::max(gap, dx);
    }
  }
};

/// Whether one 16-node Gauss–Legendre rule integrates a joint's power on a piece
/// of half-length `hs` [s] where the joint's q̇ and q̈ were sampled at the points `at`. The power is
/// a polynomial in t but for the friction's tanh(q̇/ε), whose poles lie where q̇ = iπε(k + ½). Where
/// |q̇| >= kFlatFriction·ε on the whole piece the tanh is ±1 and the rule is exact (degree <= 30).
/// Otherwise the nearest pole is estimated from each sample's q̇, q̈ and a bound J on the jerk (from
/// the samples, with a 1.5 margin): q̇ moves by at most |q̈|·r + J·r²/2 within r of the sample, so no
/// pole lies closer than the r where that reaches hypot(q̇, πε/2). When every pole is at least 0.7
/// half-lengths from the piece, the rule's error is below ~10^−9 relative (Bernstein ellipse ρ
/// >= 1.9; ρ >= 3 for a pole beyond an end). This holds far from rest and on short pieces at rest
/// (|q̇| ≪ ε, tanh near linear); elsewhere (a joint starting, stopping or reversing) the piece is
/// split.
template <int N>
inline bool resolvedByOneRule(const SamplePoints<N>& at, const double* qd, const double* qdd,
                              double hs, double eps) {
  constexpr int count = N;
  double max_acc = 0.0, min_speed = std::numeric_limits<double>::infinity(), jerk = 0.0;
  double gap = at.gap;
  for (int i = 0; i < count; ++i) {
    max_acc = std::max(max_acc, std::abs(qdd[i]));
    min_speed = std::min(min_speed, std::abs(qd[i]));
    if (i > 0)
      jerk = std::max(jerk, std::abs(qdd[i] - qdd[i - 1]) * at.inv_dx[static_cast<size_t>(i)]);
  }
  jerk /= hs;
  gap *= hs;
  jerk *= 1.5;
  if (min_speed - 0.75 * gap * max_acc >= kFlatFriction * eps) return true;
  // No pole closer than r0 = 0.7·hs + gap/2 to any sample: r >= r0 at sample i is, squared
  // (both sides positive), hypot(q̇, πε/2)² >= (|q̈|·r0 + J·r0²/2)², no square roots needed.
  const double r0 = 0.7 * hs + 0.5 * gap, reach = 0.5 * jerk * r0 * r0;
  const double floor2 = 0.25 * M_PI * M_PI * eps * eps;
  bool resolved = true;
  for (int i = 0; i < count; ++i) {
    const double need = std::abs(qdd[i]) * r0 + reach;
    resolved &= qd[i] * qd[i] + floor2 >= need * need;
  }
  return resolved;
}

/// The sign-change grid and the Gauss–Legendre nodes as sample points.
const SamplePoints<kGrid>& gridSamples();

const SamplePoints<kNodes>& nodeSamples();

/// One joint's motor and friction constants in the power (per unit of the rigid-body torque).
struct JointPower {
  double inv_nkt = 0.0;     // 1 / (N·K_t) [A/(N·m)]
  double resistance = 0.0;  // [Ω]
  double ken = 0.0;         // N·K_e [V·s/rad]
  double viscous = 0.0, coulomb = 0.0;
  double inductance = 0.0;  // [H]; used when the current is not quasi-static
  double sign = 1.0;        // 1: the reference forward in time; −1: backward
};

/// Current i, voltage V and power p = V·i of one joint at `count` points where the rigid-body
/// torque is tau (dτ/dx = dtau, dynamic current only) and the reference has velocity qd and
/// acceleration qdd, run forward (k.sign 1) or backward in time (−1: q̇ and dτ/dx change sign,
/// τ and q̈ do not); the friction F_v·q̇ + F_c·tanh(q̇/ε) in closed form, tanh(u) =
/// sign(u)·(1 − e^−2|u|)/(1 + e^−2|u|), exactly ±1 in double precision where |u| >= 20.
/// Straight-line loops over the points (vectorised).
void jointPower(const JointPower& k, bool quasi, double inv_eps, double inv_h, int count,
                const double* tau, const double* dtau, const double* qd, const double* qdd,
                double* i, double* V, double* p);

/// jointPower at one point, in scalar code (the root finder's evaluations).
inline double jointPowerAt(const JointPower& k, bool quasi, double inv_eps, double inv_h,
                           double tau, double dtau, double qd, double qdd) {
  const double v = k.sign * qd;
  double f = v < 0.0 ? -1.0 : 1.0;  // tanh(q̇/ε)
  if (std::abs(v) * inv_eps < kFlatFriction) {
    const double e = std::exp(-2.0 * inv_eps * std::abs(v));
    f *= (1.0 - e) / (1.0 + e);
  }
  const double i = (tau + k.viscous * v + k.coulomb * f) * k.inv_nkt;
  double u = k.resistance * i + k.ken * v;
  if (!quasi)
    u += k.inductance * k.inv_nkt *
         (k.sign * dtau * inv_h + (k.viscous + k.coulomb * inv_eps * (1.0 - f * f)) * qdd);
  return u * i;
}

}  // namespace armplan::detail
