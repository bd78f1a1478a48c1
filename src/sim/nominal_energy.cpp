// The nominal edge energy: the power integral over an exactly tracked quintic reference, by
// panel-wise Legendre interpolation of the inverse-dynamics torque.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include "../util/gauss_legendre.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {
namespace {

using detail::gaussLegendre;
using detail::GaussLegendre;
using detail::kNodes;
constexpr int kInitialPanels = 4;  // [0, T] split before any refinement
constexpr int kMaxPanels = 512;    // refinement cap; beyond it the result is not exact
constexpr int kRootGrid = 32;      // sign-change search cells per panel

/// Σ_k c_k P_k(x) for the kNodes coefficients at c.
double series(const double* c, double x) {
  double p0 = 1.0, p1 = x, s = c[0] + c[1] * x;
  for (int k = 1; k + 1 < kNodes; ++k) {
    const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
    s += c[k + 1] * p2;
    p0 = p1;
    p1 = p2;
  }
  return s;
}

}  // namespace

NominalEnergy EdgeSimulator::nominalEnergy(EdgeWorkspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& q0,
                                           const Eigen::Ref<const Eigen::VectorXd>& q1,
                                           double tolerance) const {
  return nominalEnergy(ws, edgeReference(ws, q0, q1, "EdgeSimulator::nominalEnergy"), tolerance);
}

NominalEnergy EdgeSimulator::nominalEnergy(EdgeWorkspace& ws, const JointReference& ref,
                                           double tolerance) const {
  const RobotModel& model = *model_;
  const int n = model.dof();
  checkSize(model, ref.dof(), "EdgeSimulator::nominalEnergy: the reference");
  if (!(tolerance > 0.0 && tolerance < 1.0))
    throw Error("EdgeSimulator::nominalEnergy: tolerance must be in (0, 1)");
  const GaussLegendre& gl = gaussLegendre();
  const bool quasi = electrical_ == ElectricalModel::QuasiStatic;
  const double eta = sim_.regeneration ? sim_.regeneration_efficiency : 0.0;

  NominalEnergy out;
  out.duration = ref.duration();
  const double T = out.duration;
  if (!(std::isfinite(T) && T > 0.0))
    throw Error("EdgeSimulator::nominalEnergy: the reference's duration must be finite and > 0");
  out.exact = controller_.law == ControlLaw::FeedforwardPD &&
              (quasi || controller_.inductance_feedforward) && !plant_;
  out.joint_energy = Eigen::VectorXd::Zero(n);

  const auto nn = static_cast<size_t>(n);
  const auto stride = static_cast<size_t>(kNodes);
  ws.coef.resize(nn * stride);
  ws.dcoef.resize(nn * stride);
  ws.node_tau.resize(nn * stride);
  // Initial panels: quarters of every smooth piece of [0, T] (between the reference's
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
  const double eps = model.spec().coulomb_epsilon;
  DynamicsTerms rigid;
  rigid.friction = false;

  // The torque scale that decides convergence: the largest |τ| over every panel seen so far.
  double tau_scale = 0.0;
  int accepted = 0;
  double tail_error = 0.0;
  while (!ws.panels.empty()) {
    const auto [a, b] = ws.panels.back();
    ws.panels.pop_back();
    const double c = 0.5 * (a + b), h = 0.5 * (b - a);
    for (int i = 0; i < kNodes; ++i) {
      ref.evaluate(c + h * gl.x[static_cast<size_t>(i)], ws.q_ref, ws.qd_ref, ws.qdd_ref);
      inverseDynamics(model, ws.dyn, ws.q_ref, ws.qd_ref, ws.qdd_ref, ws.tau, rigid);
      ++out.dynamics_calls;
      for (int j = 0; j < n; ++j) {
        ws.node_tau[static_cast<size_t>(j) * stride + static_cast<size_t>(i)] = ws.tau[j];
        tau_scale = std::max(tau_scale, std::abs(ws.tau[j]) + coulomb_[j]);
      }
    }
    // Legendre coefficients of the interpolant (exact: GL16 integrates degree 31).
    double worst_tail = 0.0;
    for (int j = 0; j < n; ++j) {
      double* cj = &ws.coef[static_cast<size_t>(j) * stride];
      const double* tj = &ws.node_tau[static_cast<size_t>(j) * stride];
      for (int k = 0; k < kNodes; ++k) {
        double s = 0.0;
        for (int i = 0; i < kNodes; ++i)
          s += gl.w[static_cast<size_t>(i)] * tj[i] * gl.P[static_cast<size_t>(i * kNodes + k)];
        cj[k] = 0.5 * (2.0 * k + 1.0) * s;
      }
      worst_tail = std::max(worst_tail, std::abs(cj[kNodes - 2]) + std::abs(cj[kNodes - 1]));
    }
    const double floor = std::numeric_limits<double>::min();
    if (worst_tail > tolerance * std::max(tau_scale, floor) &&
        accepted + static_cast<int>(ws.panels.size()) + 2 <= kMaxPanels) {
      ws.panels.emplace_back(c, b);
      ws.panels.emplace_back(a, c);
      continue;
    }
    if (worst_tail > tolerance * std::max(tau_scale, floor)) out.exact = false;
    ++accepted;
    tail_error += worst_tail;
    // Derivative coefficients: d/dx Σ c_k P_k = Σ_k (2k+1) (Σ_{m>k, m−k odd} c_m) P_k.
    for (int j = 0; j < n; ++j) {
      const double* cj = &ws.coef[static_cast<size_t>(j) * stride];
      double* dj = &ws.dcoef[static_cast<size_t>(j) * stride];
      for (int k = 0; k < kNodes; ++k) {
        double s = 0.0;
        for (int m = k + 1; m < kNodes; m += 2) s += cj[m];
        dj[k] = (2.0 * k + 1.0) * s;
      }
    }
    // Current, voltage and power of joint j on this panel at x in [-1, 1], where the reference
    // has velocity qd and acceleration qdd: the interpolated rigid-body torque plus friction.
    struct Electrical {
      double i, V, p;
    };
    auto power = [&](int j, double x, double qd, double qdd) {
      const MotorParams& mot = motors_[static_cast<size_t>(j)];
      const double th = std::tanh(qd / eps);
      const double tau = series(&ws.coef[static_cast<size_t>(j) * stride], x) + viscous_[j] * qd +
                         coulomb_[j] * th;
      const double i = tau / nkt_[j];
      double V = mot.resistance * i + ken_[j] * qd;
      if (!quasi) {
        const double dtau = series(&ws.dcoef[static_cast<size_t>(j) * stride], x) / h +
                            (viscous_[j] + coulomb_[j] * (1.0 - th * th) / eps) * qdd;
        V += mot.inductance * dtau / nkt_[j];
      }
      return Electrical{i, V, V * i};
    };
    // Joint j's velocity and acceleration alone (the quintic's in closed form).
    auto powerAt = [&](int j, double x) {
      double qd = 0.0, qdd = 0.0;
      ref.evaluateJoint(j, c + h * x, qd, qdd);
      return power(j, x, qd, qdd);
    };
    auto clipped = [eta](double p) { return p >= 0.0 ? p : eta * p; };
    for (int j = 0; j < n; ++j) {
      const MotorParams& mot = motors_[static_cast<size_t>(j)];
      // Sign changes of p_j on a grid of the interpolant, refined by bisection.
      double roots[2 * kRootGrid + 2];
      int nroots = 0;
      roots[nroots++] = -1.0;
      double x_prev = -1.0;
      double p_prev = powerAt(j, -1.0).p, p_scale = std::abs(p_prev);
      for (int g = 1; g <= kRootGrid; ++g) {
        const double x = -1.0 + 2.0 * g / kRootGrid;
        const auto [i, V, p] = powerAt(j, x);
        p_scale = std::max(p_scale, std::abs(p));
        if (mot.current_limit && std::abs(i) > *mot.current_limit)
          out.status = EdgeStatus::CurrentLimit;
        if (mot.voltage_limit && std::abs(V) > *mot.voltage_limit) out.exact = false;
        const auto& effort = model.joint(j).limits.effort;
        if (effort && std::abs(i * nkt_[j]) > *effort && out.status == EdgeStatus::Ok)
          out.status = EdgeStatus::TorqueLimit;
        if ((p > 0.0) != (p_prev > 0.0)) {
          double lo = x_prev, hi = x, plo = p_prev;
          for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
            const double mid = 0.5 * (lo + hi);
            const double pm = powerAt(j, mid).p;
            if ((pm > 0.0) == (plo > 0.0)) {
              lo = mid;
              plo = pm;
            } else {
              hi = mid;
            }
          }
          roots[nroots++] = 0.5 * (lo + hi);
        }
        x_prev = x;
        p_prev = p;
      }
      roots[nroots++] = 1.0;
      // ∫ clipped(p_j) over each piece between sign changes: adaptive GL16 on the closed form
      // (cheap: no dynamics), bisected where the friction term turns over.
      const double piece_tol = std::max(tolerance, 1e-9) * p_scale;
      auto gl16 = [&](double lo, double hi) {
        const double cm = 0.5 * (lo + hi), hm = 0.5 * (hi - lo);
        double sum = 0.0;
        for (int i = 0; i < kNodes; ++i)
          sum += gl.w[static_cast<size_t>(i)] *
                 clipped(powerAt(j, cm + hm * gl.x[static_cast<size_t>(i)]).p);
        return hm * sum;
      };
      auto adaptive = [&](auto&& self, double lo, double hi, double whole, int depth) -> double {
        const double mid = 0.5 * (lo + hi);
        const double left = gl16(lo, mid), right = gl16(mid, hi);
        if (depth >= 40 || std::abs(left + right - whole) <= piece_tol * (hi - lo))
          return left + right;
        return self(self, lo, mid, left, depth + 1) + self(self, mid, hi, right, depth + 1);
      };
      double e = 0.0;
      for (int r = 0; r + 1 < nroots; ++r) {
        const double lo = roots[r], hi = roots[r + 1];
        if (hi > lo) e += adaptive(adaptive, lo, hi, gl16(lo, hi), 0);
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
  out.error_estimate = dp_dtau * tail_error * T / std::max(accepted, 1);
  out.energy = out.ok() ? out.joint_energy.sum() : std::numeric_limits<double>::infinity();
  return out;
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
