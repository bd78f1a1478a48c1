// The nominal edge energy: the power integral over an exactly tracked quintic reference, by
// panel-wise Legendre interpolation of the inverse-dynamics torque.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include <Eigen/Core>

#include "../robot/dynamics_batch.hpp"
#include "../util/gauss_legendre.hpp"
#include "../util/lane_kernel.hpp"
#include "../util/tanh.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {
namespace {

using detail::gaussLegendre;
using detail::GaussLegendre;
using detail::kNodes;
constexpr int kInitialPanels = 3;  // [0, T] split before any refinement
constexpr int kMaxPanels = 512;    // refinement cap; beyond it the result is not exact
constexpr int kRootGrid = 16;      // sign-change search cells per panel
constexpr int kGrid = kRootGrid + 1;
/// |q̇|/ε above which tanh(q̇/ε) is ±1 in double precision (1 − tanh(20) < 10^−17).
constexpr double kFlatFriction = 20.0;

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

template <int R, int C>
using RowMatrix = Eigen::Matrix<double, R, C, Eigen::RowMajor>;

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

/// Σ_k c_k P_k as a polynomial in x: a_m = Σ_k c_k·A[k][m] (the series' terms decay, so the
/// monomial form loses nothing that matters on [−1, 1]).
ARMPLAN_LANE_KERNEL void toMonomials(const double* __restrict c, double* __restrict a) {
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
ARMPLAN_LANE_KERNEL void polynomialAtNodes(const double* __restrict a, const double* __restrict x,
                                           double* __restrict out) {
  for (int i = 0; i < kNodes; ++i) out[i] = polynomialAt(a, x[i]);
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
bool resolvedByOneRule(const SamplePoints<N>& at, const double* qd, const double* qdd, double hs,
                       double eps) {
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
const SamplePoints<kGrid>& gridSamples() {
  static const SamplePoints<kGrid> t(gridPoints().data());
  return t;
}

const SamplePoints<kNodes>& nodeSamples() {
  static const SamplePoints<kNodes> t(gaussLegendre().x.data());
  return t;
}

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
ARMPLAN_LANE_KERNEL void jointPower(const JointPower& k, bool quasi, double inv_eps, double inv_h,
                                    int count, const double* __restrict tau,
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

/// jointPower at one point, in scalar code (the root finder's evaluations).
double jointPowerAt(const JointPower& k, bool quasi, double inv_eps, double inv_h, double tau,
                    double dtau, double qd, double qdd) {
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

/// Whether an edge's torques are taken from q1 → q0 run backward (q1 before q0 in lexicographic
/// order): a choice by the endpoints alone, so that both directions of an edge are priced from
/// the same inverse-dynamics calls whichever call prices them.
bool fromReverse(const Eigen::Ref<const Eigen::VectorXd>& q0,
                 const Eigen::Ref<const Eigen::VectorXd>& q1) {
  if (q0.size() != q1.size()) return false;  // edgeReference() refuses the sizes
  for (Eigen::Index j = 0; j < q0.size(); ++j)
    if (q0[j] != q1[j]) return q1[j] < q0[j];
  return false;
}

}  // namespace

NominalEnergy EdgeSimulator::nominalEnergy(EdgeWorkspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& q0,
                                           const Eigen::Ref<const Eigen::VectorXd>& q1,
                                           double tolerance) const {
  constexpr const char* who = "EdgeSimulator::nominalEnergy";
  NominalEnergy out;
  if (fromReverse(q0, q1))
    nominalEnergies(ws, edgeReference(ws, q1, q0, who), tolerance, nullptr, &out);
  else
    nominalEnergies(ws, edgeReference(ws, q0, q1, who), tolerance, &out, nullptr);
  return out;
}

std::array<NominalEnergy, 2> EdgeSimulator::nominalEnergyBothWays(
    EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q0,
    const Eigen::Ref<const Eigen::VectorXd>& q1, double tolerance) const {
  constexpr const char* who = "EdgeSimulator::nominalEnergyBothWays";
  std::array<NominalEnergy, 2> out;
  if (fromReverse(q0, q1))
    nominalEnergies(ws, edgeReference(ws, q1, q0, who), tolerance, &out[1], &out[0]);
  else
    nominalEnergies(ws, edgeReference(ws, q0, q1, who), tolerance, &out[0], &out[1]);
  return out;
}

NominalEnergy EdgeSimulator::nominalEnergy(EdgeWorkspace& ws, const JointReference& ref,
                                           double tolerance) const {
  NominalEnergy out;
  nominalEnergies(ws, ref, tolerance, &out, nullptr);
  return out;
}

void EdgeSimulator::nominalEnergies(EdgeWorkspace& ws, const JointReference& ref, double tolerance,
                                    NominalEnergy* forward, NominalEnergy* backward) const {
  const RobotModel& model = *model_;
  const int n = model.dof();
  checkSize(model, ref.dof(), "EdgeSimulator::nominalEnergy: the reference");
  if (!(tolerance > 0.0 && tolerance < 1.0))
    throw Error("EdgeSimulator::nominalEnergy: tolerance must be in (0, 1)");
  const GaussLegendre& gl = gaussLegendre();
  const bool quasi = electrical_ == ElectricalModel::QuasiStatic;
  const double eta = sim_.regeneration ? sim_.regeneration_efficiency : 0.0;

  const double T = ref.duration();
  if (!(std::isfinite(T) && T > 0.0))
    throw Error("EdgeSimulator::nominalEnergy: the reference's duration must be finite and > 0");
  // The motions priced: the reference forward and backward in time, from the same torques
  // (the rigid-body torque is even in q̇; friction, odd, is added in closed form).
  struct Way {
    NominalEnergy* out;
    double sign;
  };
  std::array<Way, 2> ways{};
  int nways = 0;
  if (forward) ways[static_cast<size_t>(nways++)] = {forward, 1.0};
  if (backward) ways[static_cast<size_t>(nways++)] = {backward, -1.0};
  const std::span<const Way> priced(ways.data(), static_cast<size_t>(nways));
  for (const Way& w : priced) {
    *w.out = NominalEnergy{};
    w.out->duration = T;
    w.out->exact = controller_.law == ControlLaw::FeedforwardPD &&
                   (quasi || controller_.inductance_feedforward) && !plant_;
    w.out->joint_energy = Eigen::VectorXd::Zero(n);
  }
  int dynamics_calls = 0;

  const auto nn = static_cast<size_t>(n);
  const auto stride = static_cast<size_t>(kNodes);
  ws.coef.resize(nn * stride);
  ws.dcoef.resize(nn * stride);
  // Per joint: the reference and τ at the panel's nodes (the batched dynamics' lanes), and
  // q̇ and q̈ on the sign-change grid.
  static_assert(kNodes == detail::kLanes, "one dynamics batch per panel");
  ws.node_q.resize(nn * stride);
  ws.node_qd.resize(nn * stride);
  ws.node_qdd.resize(nn * stride);
  ws.node_tau.resize(nn * stride);
  ws.sign_qd.resize(nn * static_cast<size_t>(kGrid));
  ws.sign_qdd.resize(nn * static_cast<size_t>(kGrid));
  detail::DynamicsBatch batch(ws.batch, n);
  ws.panel_values.resize(nn * static_cast<size_t>(2 * kGrid + kNodes));
  // Initial panels: thirds of every smooth piece of [0, T] (between the reference's
  // breakpoints). Friction is not interpolated (F_s·tanh(q̇/ε) turns over within a few
  // milliseconds where q̇ ≈ 0): it is added in closed form.
  ws.panels.clear();
  const std::span<const double> breaks = ref.breakpoints();
  for (size_t piece = breaks.size() + 1; piece-- > 0;) {
    const double lo = piece == 0 ? 0.0 : breaks[piece - 1];
    const double hi = piece == breaks.size() ? T : breaks[piece];
    for (int p = kInitialPanels - 1; p >= 0; --p)
      ws.panels.emplace_back(lo + (hi - lo) * p / kInitialPanels,
                             lo + (hi - lo) * (p + 1) / kInitialPanels);
  }
  const double eps = model.spec().coulomb_epsilon, inv_eps = 1.0 / eps;
  DynamicsTerms rigid;
  rigid.friction = false;

  // The torque scale that decides convergence: the largest |τ| over every panel seen so far.
  double tau_scale = 0.0;
  int accepted = 0;
  double tail_error = 0.0;
  while (!ws.panels.empty()) {
    const auto [a, b] = ws.panels.back();
    ws.panels.pop_back();
    const double c = 0.5 * (a + b), h = 0.5 * (b - a), inv_h = 1.0 / h;
    for (int i = 0; i < kNodes; ++i) {
      ref.evaluate(c + h * gl.x[static_cast<size_t>(i)], ws.q_ref, ws.qd_ref, ws.qdd_ref);
      for (int j = 0; j < n; ++j) {
        const size_t at = static_cast<size_t>(j) * stride + static_cast<size_t>(i);
        ws.node_q[at] = ws.q_ref[j];
        ws.node_qd[at] = ws.qd_ref[j];
        ws.node_qdd[at] = ws.qdd_ref[j];
      }
    }
    detail::batchInverseDynamics(model, batch, ws.node_q.data(), ws.node_qd.data(),
                                 ws.node_qdd.data(), ws.node_tau.data(), rigid);
    dynamics_calls += kNodes;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < kNodes; ++i)
        tau_scale = std::max(
            tau_scale,
            std::abs(ws.node_tau[static_cast<size_t>(j) * stride + static_cast<size_t>(i)]) +
                coulomb_[j]);
    // Legendre coefficients of the interpolant, all joints in one product.
    Eigen::Map<Eigen::MatrixXd> C(ws.coef.data(), kNodes, n);
    C.noalias() =
        Eigen::Map<const RowMatrix<kNodes, kNodes>>(projection().data())
            .lazyProduct(Eigen::Map<const Eigen::MatrixXd>(ws.node_tau.data(), kNodes, n));
    double worst_tail = 0.0;
    for (int j = 0; j < n; ++j)
      worst_tail = std::max(worst_tail, std::abs(C(kNodes - 2, j)) + std::abs(C(kNodes - 1, j)));
    const double floor = std::numeric_limits<double>::min();
    if (worst_tail > tolerance * std::max(tau_scale, floor) &&
        accepted + static_cast<int>(ws.panels.size()) + 2 <= kMaxPanels) {
      ws.panels.emplace_back(c, b);
      ws.panels.emplace_back(a, c);
      continue;
    }
    if (worst_tail > tolerance * std::max(tau_scale, floor))
      for (const Way& w : priced) w.out->exact = false;
    ++accepted;
    tail_error += worst_tail;
    // Derivative coefficients: d/dx Σ c_k P_k = Σ_k (2k+1) (Σ_{m>k, m−k odd} c_m) P_k.
    for (int j = 0; j < n && !quasi; ++j) {
      const double* cj = &ws.coef[static_cast<size_t>(j) * stride];
      double* dj = &ws.dcoef[static_cast<size_t>(j) * stride];
      for (int k = 0; k < kNodes; ++k) {
        double s = 0.0;
        for (int m = k + 1; m < kNodes; m += 2) s += cj[m];
        dj[k] = (2.0 * k + 1.0) * s;
      }
    }
    // τ and dτ/dx on the sign-change grid, dτ/dx at the nodes (τ there is node_tau).
    const Eigen::Map<const RowMatrix<kGrid, kNodes>> at_grid(gridLegendre().data());
    Eigen::Map<Eigen::MatrixXd> grid_tau(ws.panel_values.data(), kGrid, n);
    Eigen::Map<Eigen::MatrixXd> grid_dtau(ws.panel_values.data() + kGrid * nn, kGrid, n);
    Eigen::Map<Eigen::MatrixXd> node_dtau(ws.panel_values.data() + 2 * kGrid * nn, kNodes, n);
    const Eigen::Map<const Eigen::MatrixXd> D(ws.dcoef.data(), kNodes, n);
    grid_tau.noalias() = at_grid.lazyProduct(C);
    if (!quasi) {
      grid_dtau.noalias() = at_grid.lazyProduct(D);
      node_dtau.noalias() = Eigen::Map<const RowMatrix<kNodes, kNodes>>(gl.P.data()).lazyProduct(D);
    }
    // The reference's velocity and acceleration on the sign-change grid.
    double grid_t[kGrid];
    for (int g = 0; g < kGrid; ++g) grid_t[g] = c + h * gridPoints()[static_cast<size_t>(g)];
    for (int j = 0; j < n; ++j) {
      const size_t at = static_cast<size_t>(j) * static_cast<size_t>(kGrid);
      ref.evaluateJointBatch(j, grid_t, kGrid, &ws.sign_qd[at], &ws.sign_qdd[at]);
    }
    // Joint j's power anywhere on the panel (x in [−1, 1]): the interpolant in monomial form
    // (a, and its derivative da unless quasi-static) and the reference in closed form.
    auto powerAt = [&](const JointPower& k, int j, const double* a, const double* da, double x) {
      double qd = 0.0, qdd = 0.0;
      ref.evaluateJoint(j, c + h * x, qd, qdd);
      const double tau = polynomialAt(a, x), dtau = quasi ? 0.0 : polynomialAt(da, x);
      return jointPowerAt(k, quasi, inv_eps, inv_h, tau, dtau, qd, qdd);
    };
    auto clipped = [eta](double p) { return p >= 0.0 ? p : eta * p; };
    const auto& grid_x = gridPoints();
    for (const Way& way : priced)
      for (int j = 0; j < n; ++j) {
        NominalEnergy& out = *way.out;
        const MotorParams& mot = motors_[static_cast<size_t>(j)];
        const double* cj = &ws.coef[static_cast<size_t>(j) * stride];
        const double* qd_j = &ws.node_qd[static_cast<size_t>(j) * stride];
        const double* qdd_j = &ws.node_qdd[static_cast<size_t>(j) * stride];
        const double* qd_g = &ws.sign_qd[static_cast<size_t>(j) * static_cast<size_t>(kGrid)];
        const double* qdd_g = &ws.sign_qdd[static_cast<size_t>(j) * static_cast<size_t>(kGrid)];
        const JointPower jp{1.0 / nkt_[j], mot.resistance, ken_[j], viscous_[j],
                            coulomb_[j],   mot.inductance, way.sign};
        // The interpolant as a polynomial in x, formed on first use off the panel's nodes.
        double mono[kNodes], dmono[kNodes];
        bool have_mono = false;
        auto monomials = [&] {
          if (have_mono) return;
          toMonomials(cj, mono);
          for (int m = 0; m + 1 < kNodes; ++m) dmono[m] = (m + 1) * mono[m + 1];
          dmono[kNodes - 1] = 0.0;
          have_mono = true;
        };
        auto power = [&](double x) {
          monomials();
          return powerAt(jp, j, mono, dmono, x);
        };
        // The power at the panel's nodes (where the interpolant is the computed torque) and on
        // the sign-change grid, and the limits at both.
        double pn[kNodes], in[kNodes], vn[kNodes], pg[kGrid], ig[kGrid], vg[kGrid];
        jointPower(jp, quasi, inv_eps, inv_h, kGrid, &grid_tau(0, j),
                   quasi ? nullptr : &grid_dtau(0, j), qd_g, qdd_g, ig, vg, pg);
        double p_scale = 0.0;
        const auto& effort = model.joint(j).limits.effort;
        auto limits = [&](const double* i, const double* V, const double* p, int count) {
          for (int k = 0; k < count; ++k) {
            p_scale = std::max(p_scale, std::abs(p[k]));
            if (mot.current_limit && std::abs(i[k]) > *mot.current_limit)
              out.status = EdgeStatus::CurrentLimit;
            if (mot.voltage_limit && std::abs(V[k]) > *mot.voltage_limit) out.exact = false;
            if (effort && std::abs(i[k] * nkt_[j]) > *effort && out.status == EdgeStatus::Ok)
              out.status = EdgeStatus::TorqueLimit;
          }
        };
        limits(ig, vg, pg, kGrid);
        const bool smooth = resolvedByOneRule(gridSamples(), qd_g, qdd_g, h, eps);
        // The power at the nodes: the panel's integral where it is smooth; elsewhere only the
        // limits need it, and at quasi-static current a bound that clears them spares it
        // (|i| <= (|τ| + F_v·|q̇| + F_c)/(N·K_t), |V| <= R·|i| + N·K_e·|q̇|).
        const double* tau_n = &ws.node_tau[static_cast<size_t>(j) * stride];
        bool node_power = smooth || !quasi;
        for (int k = 0; k < kNodes && !node_power; ++k) {
          const double ib =
              (std::abs(tau_n[k]) + jp.viscous * std::abs(qd_j[k]) + jp.coulomb) * jp.inv_nkt;
          node_power = (mot.current_limit && ib > *mot.current_limit) ||
                       (effort && ib * nkt_[j] > *effort) ||
                       (mot.voltage_limit &&
                        mot.resistance * ib + ken_[j] * std::abs(qd_j[k]) > *mot.voltage_limit);
        }
        if (node_power) {
          jointPower(jp, quasi, inv_eps, inv_h, kNodes, tau_n, quasi ? nullptr : &node_dtau(0, j),
                     qd_j, qdd_j, in, vn, pn);
          limits(in, vn, pn, kNodes);
        }
        // Sign changes of p_j on the grid, located on the interpolant by regula falsi (Illinois).
        auto signChange = [&](double lo, double hi, double plo, double phi) {
          int side = 0;
          double x = 0.5 * (lo + hi);
          for (int it = 0; it < 100 && hi - lo > 1e-13; ++it) {
            x = (lo * phi - hi * plo) / (phi - plo);
            if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
            const double px = power(x);
            if (std::abs(px) * (hi - lo) <= 1e-15 * p_scale) return x;
            if ((px > 0.0) == (plo > 0.0)) {
              lo = x;
              plo = px;
              if (side == -1) phi *= 0.5;
              side = -1;
            } else {
              hi = x;
              phi = px;
              if (side == 1) plo *= 0.5;
              side = 1;
            }
          }
          return x;
        };
        double roots[3 * kGrid];
        int nroots = 0;
        roots[nroots++] = -1.0;
        for (int g = 1; g < kGrid; ++g)
          if ((pg[g] > 0.0) != (pg[g - 1] > 0.0))
            roots[nroots++] = signChange(grid_x[static_cast<size_t>(g) - 1],
                                         grid_x[static_cast<size_t>(g)], pg[g - 1], pg[g]);
        // A dip: p_j turning toward 0 between grid points without a sign change on the grid (a
        // pair of sign changes closer than a cell). At each local minimum of |p_j| on the grid
        // (ends included) the parabola through it and its neighbours predicts the extremum; where
        // that comes within half of the sampled |p_j| of 0, successive parabolic steps on the
        // interpolant look for the other sign, and the pair of sign changes around it is located.
        for (int g = 0; g < kGrid; ++g) {
          const double s = pg[g] > 0.0 ? 1.0 : -1.0;
          if (g > 0 && s * pg[g - 1] <= s * pg[g]) continue;
          if (g + 1 < kGrid && s * pg[g + 1] < s * pg[g]) continue;
          const int mid = std::clamp(g, 1, kGrid - 2);  // the parabola's centre sample
          if (s * pg[mid - 1] <= 0.0 || s * pg[mid] <= 0.0 || s * pg[mid + 1] <= 0.0) continue;
          // The dip lies within a cell of x_g, between grid points of p_j's sign.
          const int g_left = std::max(g - 1, 0), g_right = std::min(g + 1, kGrid - 1);
          const double xl = grid_x[static_cast<size_t>(g_left)],
                       xr = grid_x[static_cast<size_t>(g_right)];
          double xa = grid_x[static_cast<size_t>(mid) - 1], xb = grid_x[static_cast<size_t>(mid)],
                 xc = grid_x[static_cast<size_t>(mid) + 1];
          double fa = s * pg[mid - 1], fb = s * pg[mid], fc = s * pg[mid + 1];
          double best = s * pg[g], xbest = grid_x[static_cast<size_t>(g)];
          for (int it = 0; it < 8; ++it) {
            // The vertex of the parabola through (xa, fa), (xb, fb), (xc, fc).
            const double da = xa - xb, dc = xc - xb, ga = (fa - fb) / da, gc = (fc - fb) / dc;
            const double curv = (gc - ga) / (dc - da);  // half the second derivative
            if (!(curv > 0.0)) break;
            const double slope = ga - curv * da;  // at xb
            const double x = std::clamp(xb - 0.5 * slope / curv, xl, xr);
            if (it == 0 && fb - 0.25 * slope * slope / curv > 0.5 * best) break;  // no dip
            if (std::abs(x - xbest) < 1e-12) break;
            const double fx = s * power(x);
            if (fx <= 0.0) {  // the other sign: a sign change either side of x
              const double p_x = s * fx, p_best = s * best;
              if (x < xbest) {
                roots[nroots++] = signChange(xl, x, pg[g_left], p_x);
                roots[nroots++] = signChange(x, xbest, p_x, p_best);
              } else {
                roots[nroots++] = signChange(xbest, x, p_best, p_x);
                roots[nroots++] = signChange(x, xr, p_x, pg[g_right]);
              }
              break;
            }
            if (fx >= best) break;
            // The three points around the new best.
            if (x < xb) {
              xc = xb, fc = fb;
            } else {
              xa = xb, fa = fb;
            }
            xb = x, fb = fx;
            best = fx, xbest = x;
          }
        }
        std::sort(roots + 1, roots + nroots);
        roots[nroots++] = 1.0;
        // The panel's own nodes: GL16 on [−1, 1].
        auto onNodes = [&] {
          double sum = 0.0;
          for (int k = 0; k < kNodes; ++k) sum += gl.w[static_cast<size_t>(k)] * clipped(pn[k]);
          return sum;
        };
        // ∫ clipped(p_j) over each piece between sign changes: one GL16 where it resolves the
        // piece, else adaptive GL16 (cheap: no dynamics), bisected where the friction turns over.
        // ∫ clipped(p_j) over [lo, hi] by one 16-point rule, into *integral, if the rule resolves
        // the piece (resolvedByOneRule on the joint's q̇ and q̈ at the rule's points, which are
        // sampled first) or `resolved` says so; false (nothing integrated) otherwise.
        auto rule = [&](double lo, double hi, bool resolved, double* integral) {
          const double cm = 0.5 * (lo + hi), hm = 0.5 * (hi - lo);
          double xs[kNodes], at[kNodes], qd[kNodes], qdd[kNodes];
          for (int i = 0; i < kNodes; ++i) {
            xs[i] = cm + hm * gl.x[static_cast<size_t>(i)];
            at[i] = c + h * xs[i];
          }
          ref.evaluateJointBatch(j, at, kNodes, qd, qdd);
          if (!resolved && !resolvedByOneRule(nodeSamples(), qd, qdd, h * hm, eps)) return false;
          // τ (and dτ/dx) at the points.
          monomials();
          double ts[kNodes], ds[kNodes];
          polynomialAtNodes(mono, xs, ts);
          if (!quasi) polynomialAtNodes(dmono, xs, ds);
          double i[kNodes], V[kNodes], p[kNodes];
          jointPower(jp, quasi, inv_eps, inv_h, kNodes, ts, ds, qd, qdd, i, V, p);
          double sum = 0.0;
          for (int k = 0; k < kNodes; ++k) sum += gl.w[static_cast<size_t>(k)] * clipped(p[k]);
          *integral = hm * sum;
          return true;
        };
        // Bisection until every piece is resolved by one rule: where the friction turns over, the
        // pieces shrink toward it (a rest end, a reversal) and only resolved pieces are integrated.
        auto adaptive = [&](auto&& self, double lo, double hi, bool resolved, int depth) -> double {
          double v = 0.0;
          if (rule(lo, hi, resolved || depth >= 40, &v)) return v;
          const double mid = 0.5 * (lo + hi);
          return self(self, lo, mid, false, depth + 1) + self(self, mid, hi, false, depth + 1);
        };
        double e = 0.0;
        if (nroots == 2) {
          e = smooth ? onNodes()
                     : adaptive(adaptive, -1.0, 0.0, false, 1) +
                           adaptive(adaptive, 0.0, 1.0, false, 1);
        } else {
          for (int r = 0; r + 1 < nroots; ++r) {
            const double lo = roots[r], hi = roots[r + 1];
            if (hi > lo) e += adaptive(adaptive, lo, hi, smooth, 0);
          }
        }
        out.joint_energy[j] += h * e;
      }
  }
  // The tails bound the interpolants' error in τ; the energy's error follows through
  // δp ≈ (2R·i + K_e·N·q̇)·δi, bounded here by the largest |∂p/∂τ| times the panel lengths.
  double dp_dtau = 0.0;
  for (int j = 0; j < n; ++j) {
    const MotorParams& mot = motors_[static_cast<size_t>(j)];
    const double imax = tau_scale / nkt_[j];
    dp_dtau =
        std::max(dp_dtau, (2.0 * mot.resistance * imax + ken_[j] * model.joint(j).limits.velocity) /
                              nkt_[j]);
  }
  for (const Way& w : priced) {
    NominalEnergy& out = *w.out;
    out.dynamics_calls = dynamics_calls;
    out.error_estimate = dp_dtau * tail_error * T / std::max(accepted, 1);
    out.energy = out.ok() ? out.joint_energy.sum() : std::numeric_limits<double>::infinity();
  }
}

void EdgeSimulator::motorCommands(Workspace& dyn, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                  Eigen::Ref<Eigen::VectorXd> current,
                                  Eigen::Ref<Eigen::VectorXd> voltage) const {
  inverseDynamics(*model_, dyn, q, qd, qdd, current);  // τ, turned into currents below
  for (int j = 0; j < model_->dof(); ++j) {
    current[j] /= nkt_[j];
    voltage[j] = motors_[static_cast<size_t>(j)].resistance * current[j] + ken_[j] * qd[j];
  }
}

}  // namespace armplan
