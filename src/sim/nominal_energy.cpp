// The nominal edge energy: the power integral over an exactly tracked quintic reference, by
// panel-wise Legendre interpolation of the inverse-dynamics torque.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include <Eigen/Core>

#include "../robot/dynamics_batch.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "power_quadrature.hpp"

namespace armplan {
namespace {

using detail::gaussLegendre;
using detail::GaussLegendre;
using detail::gridLegendre;
using detail::gridPoints;
using detail::gridSamples;
using detail::JointPower;
using detail::jointPower;
using detail::jointPowerAt;
using detail::kGrid;
using detail::kNodes;
using detail::nodeSamples;
using detail::polynomialAt;
using detail::polynomialAtNodes;
using detail::projection;
using detail::resolvedByOneRule;
using detail::toMonomials;
constexpr int kInitialPanels = 3;  // [0, T] split before any refinement
constexpr int kMaxPanels = 512;    // refinement cap; beyond it the result is not exact

template <int R, int C>
using RowMatrix = Eigen::Matrix<double, R, C, Eigen::RowMajor>;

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
