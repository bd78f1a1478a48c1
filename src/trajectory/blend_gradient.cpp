// The blend problem's analytic gradients (blend_problem.hpp): each segment's outputs by its own
// parameters, and their chain to the optimiser's variables.
#include <algorithm>
#include <cmath>

#include "../robot/dynamics_batch.hpp"
#include "../util/gauss_legendre.hpp"
#include "../util/tanh.hpp"
#include "blend_problem.hpp"
#include "blend_terms.hpp"
#include "quintic_hermite.hpp"

namespace armplan::detail {
namespace {

/// The unit quintics (h = 1) whose coefficients are linear in d = p1 − p0, h·v0, h²·a0, h·v1
/// and h²·a1: their values and s-derivatives at s give every partial of q, q̇, q̈.
struct UnitQuintics {
  UnitQuintics() {
    quinticHermite(0, 0, 0, 1, 0, 0, 1.0, c[0]);
    quinticHermite(0, 1, 0, 0, 0, 0, 1.0, c[1]);
    quinticHermite(0, 0, 1, 0, 0, 0, 1.0, c[2]);
    quinticHermite(0, 0, 0, 0, 1, 0, 1.0, c[3]);
    quinticHermite(0, 0, 0, 0, 0, 1, 1.0, c[4]);
  }
  double c[5][6];
};

}  // namespace

void BlendProblem::segmentGradient(const Knots& kn, int k, double t0, double lo, double hi,
                                   const Segment& at, Scratch& s, LocalGradient& g,
                                   Eigen::MatrixXd* hess, Eigen::MatrixXd* curv) const {
  static const UnitQuintics unit;
  const RobotModel& model = sim_.model();
  const auto& gl = gaussLegendreRule<kEnergyNodes>();
  const int n = n_;
  const auto ks = static_cast<size_t>(k);
  const double h = coefficients(kn, k, s), eta = regenerationFactor();
  g.setZero(7, 1 + 4 * n);
  if (hess) {
    hess->setZero(1 + 4 * n, 1 + 4 * n);
    for (int r = 0; r < 4; ++r) curv[r].setZero(1 + 4 * n, 1 + 4 * n);
  }
  // curv[r] += ρ·w·∇g∇gᵀ of one term g of constraint r's smooth maximum, ∇g sparse (joint j).
  auto sparse = [&](int r, int j, double w, double c, const double* d) {
    if (w <= 0.0 || !hess) return;
    const int idx[5] = {0, 1 + j, 1 + n + j, 1 + 2 * n + j, 1 + 3 * n + j};
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < 5; ++b) curv[r](idx[a], idx[b]) += rho_ * w * c * c * d[a] * d[b];
  };
  // Row `r` += cq·∂q_j + cqd·∂q̇_j + cqdd·∂q̈_j (θ's columns: h, then v0, a0, v1, a1 by joint).
  auto add = [&](int r, int j, double cq, double cqd, double cqdd) {
    const double* d = &s.partial[static_cast<size_t>(j) * 15];
    g(r, 0) += cq * d[0] + cqd * d[5] + cqdd * d[10];
    for (int p = 1; p < 5; ++p)
      g(r, 1 + (p - 1) * n + j) += cq * d[p] + cqd * d[5 + p] + cqdd * d[10 + p];
  };
  double best = -1.0;
  auto sample = [&](double u) {  // kinematics, their partials and the kinematic maxima's terms
    double b[5][3];
    for (int i = 0; i < 5; ++i) quinticAt(unit.c[i], u, 1.0, b[i][0], b[i][1], b[i][2]);
    double speed2 = 0.0;
    for (int j = 0; j < n; ++j) {
      quinticAt(&s.coef[static_cast<size_t>(j) * 6], u, h, s.q[j], s.qd[j], s.qdd[j]);
      const double d = w_(j, k + 1) - w_(j, k);
      const double v0 = kn.v(j, k), a0 = kn.a(j, k), v1 = kn.v(j, k + 1), a1 = kn.a(j, k + 1);
      double* pq = &s.partial[static_cast<size_t>(j) * 15];
      double* pqd = pq + 5;
      double* pqdd = pq + 10;
      pq[0] = v0 * b[1][0] + 2.0 * h * a0 * b[2][0] + v1 * b[3][0] + 2.0 * h * a1 * b[4][0];
      pq[1] = h * b[1][0], pq[2] = h * h * b[2][0], pq[3] = h * b[3][0], pq[4] = h * h * b[4][0];
      pqd[0] = -d * b[0][1] / (h * h) + a0 * b[2][1] + a1 * b[4][1];
      pqd[1] = b[1][1], pqd[2] = h * b[2][1], pqd[3] = b[3][1], pqd[4] = h * b[4][1];
      pqdd[0] = -2.0 * d * b[0][2] / (h * h * h) - (v0 * b[1][2] + v1 * b[3][2]) / (h * h);
      pqdd[1] = b[1][2] / h, pqdd[2] = b[2][2], pqdd[3] = b[3][2] / h, pqdd[4] = b[4][2];
      const JointLimits& l = model.joint(j).limits;
      const JointRatios r = jointRatios(l, s.q[j], s.qd[j], s.qdd[j]);
      const double sv = s.qd[j] >= 0.0 ? 1.0 : -1.0, sa = s.qdd[j] >= 0.0 ? 1.0 : -1.0;
      const double wv = softMaxWeight(r.vel, at.vel, rho_), wa = softMaxWeight(r.acc, at.acc, rho_);
      add(1, j, 0.0, wv * sv / l.velocity, 0.0);
      add(2, j, 0.0, 0.0, wa * sa / l.acceleration);
      const double wp = softMaxWeight(r.pos, at.pos, rho_) / r.range;
      add(4, j, r.above ? wp : -wp, 0.0, 0.0);
      sparse(0, j, wv, 1.0 / l.velocity, pqd);
      sparse(1, j, wa, 1.0 / l.acceleration, pqdd);
      sparse(3, j, wp * r.range, 1.0 / r.range, pq);
      speed2 += s.qd[j] * s.qd[j];
    }
    const double speed = std::sqrt(speed2), t = t0 + u * h;
    if (speed > 0.0 && t > lo && t < hi) {  // slowest = −speed_scale·softmax(−‖q̇‖/speed_scale)
      const double w = softMaxWeight(-speed / speed_scale_, -at.slowest / speed_scale_, kRhoSharp);
      for (int j = 0; j < n; ++j) add(5, j, 0.0, w * s.qd[j] / speed, 0.0);
    }
    if (speed > best) {  // the peak speed: the first sample of the largest
      best = speed;
      s.peak.setZero();
      for (int j = 0; j < n && speed > 0.0; ++j) {
        const double* d = &s.partial[static_cast<size_t>(j) * 15 + 5];
        const double c = s.qd[j] / speed;
        s.peak[0] += c * d[0];
        for (int p = 1; p < 5; ++p) s.peak[1 + (p - 1) * n + j] += c * d[p];
      }
    }
  };
  const int panels = panels_[ks];
  const DynamicsTerms no_friction{true, false, true};
  for (int i = 0; i < kEnergyNodes * panels; ++i) {
    const int gi = i % kEnergyNodes;
    sample(energyNode(i, panels, gl));
    // τ and its Jacobians: ∂τ/∂q and ∂τ/∂q̇ by forward differences (the latter without the
    // friction, which is quadratic in q̇ then, the friction's added exactly), ∂τ/∂q̈ = D(q).
    inverseDynamics(model, s.dyn, s.q, s.qd, s.qdd, s.tau);
    if (2 * n + 1 <= kLanes) {
      // One batch: lane 0 the node, lanes 1..n a step in q_c, lanes n+1..2n a step in q̇_c,
      // all without the friction (a function of q̇ alone: it cancels from the q differences),
      // the rest of the lanes the node again.
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < kLanes; ++l) {
          const auto at = static_cast<size_t>(j * kLanes + l);
          s.bq[at] = s.q[j] + (l == 1 + j ? kStepQ : 0.0);
          s.bqd[at] = s.qd[j] + (l == 1 + n + j ? kStepQd : 0.0);
          s.bqdd[at] = s.qdd[j];
        }
      batchInverseDynamics(model, s.batch, s.bq.data(), s.bqd.data(), s.bqdd.data(), s.btau.data(),
                           no_friction);
      for (int c = 0; c < n; ++c)
        for (int i = 0; i < n; ++i) {
          const double base = s.btau[static_cast<size_t>(i * kLanes)];
          s.Jq(i, c) = (s.btau[static_cast<size_t>(i * kLanes + 1 + c)] - base) / kStepQ;
          s.Jqd(i, c) = (s.btau[static_cast<size_t>(i * kLanes + 1 + n + c)] - base) / kStepQd;
        }
    } else {
      inverseDynamics(model, s.dyn, s.q, s.qd, s.qdd, s.tau_nf, no_friction);
      for (int c = 0; c < n; ++c) {
        s.step = s.q;
        s.step[c] += kStepQ;
        inverseDynamics(model, s.dyn, s.step, s.qd, s.qdd, s.current, no_friction);
        s.Jq.col(c) = (s.current - s.tau_nf) / kStepQ;
        s.step = s.qd;
        s.step[c] += kStepQd;
        inverseDynamics(model, s.dyn, s.q, s.step, s.qdd, s.current, no_friction);
        s.Jqd.col(c) = (s.current - s.tau_nf) / kStepQd;
      }
    }
    for (int c = 0; c < n; ++c) {  // the friction's derivative, exactly
      const JointSpec& js = model.joint(c);
      double df = js.viscous_friction;
      if (js.coulomb_friction > 0.0) {
        const double eps = model.spec().coulomb_epsilon, th = detail::tanhOneExp(s.qd[c] / eps);
        df += js.coulomb_friction * (1.0 - th * th) / eps;
      }
      s.Jqd(c, c) += df;
    }
    massMatrix(model, s.dyn, s.q, s.M, true);
    const double wg = 0.5 / panels * gl.w[static_cast<size_t>(gi)], W = h * wg;
    double power = 0.0;
    for (int j = 0; j < n; ++j) {
      const MotorParams& mot = sim_.motors()[static_cast<size_t>(j)];
      const double nkt = mot.torquePerAmp(), ken = mot.voltsPerJointSpeed(), R = mot.resistance;
      const double I = s.tau[j] / nkt, V = R * I + ken * s.qd[j], p = V * I;
      const double clip = p >= 0.0 ? 1.0 : eta;
      power += clip * p;
      s.lam_e[j] = W * clip * (2.0 * R * I + ken * s.qd[j]) / nkt;
      s.dir_e[j] = W * clip * ken * I;
      s.lam_c[j] = 0.0, s.dir_c[j] = 0.0;
      const double si = I >= 0.0 ? 1.0 : -1.0, sV = V >= 0.0 ? 1.0 : -1.0;
      if (mot.current_limit) {
        const double w = softMaxWeight(std::abs(I) / *mot.current_limit, at.elec, rho_);
        s.lam_c[j] += w * si / (*mot.current_limit * nkt);
      }
      if (mot.voltage_limit) {
        const double w = softMaxWeight(std::abs(V) / *mot.voltage_limit, at.elec, rho_);
        s.lam_c[j] += w * sV * R / (*mot.voltage_limit * nkt);
        s.dir_c[j] += w * sV * ken / *mot.voltage_limit;
      }
      if (const auto& e = model.joint(j).limits.effort) {
        const double w = softMaxWeight(std::abs(I) * nkt / *e, at.elec, rho_);
        s.lam_c[j] += w * si / *e;
      }
    }
    g(0, 0) += wg * power;
    if (hess) {
      // The Gauss–Newton Hessian of the copper losses W·clip·R·I²: Jθᵀ·diag(2·W·clip·R/(n·kt)²)·Jθ
      // with Jθ = ∂τ/∂θ = ∂τ/∂q·∂q/∂θ + ∂τ/∂q̇·∂q̇/∂θ + D·∂q̈/∂θ.
      s.Jt.setZero();
      for (int j = 0; j < n; ++j) {
        const double* d = &s.partial[static_cast<size_t>(j) * 15];
        for (int i = 0; i < n; ++i) {
          const double a = s.Jq(i, j), b = s.Jqd(i, j), c = s.M(i, j);
          s.Jt(i, 0) += a * d[0] + b * d[5] + c * d[10];
          for (int p = 1; p < 5; ++p)
            s.Jt(i, 1 + (p - 1) * n + j) += a * d[p] + b * d[5 + p] + c * d[10 + p];
        }
      }
      for (int j = 0; j < n; ++j) {
        const MotorParams& mot = sim_.motors()[static_cast<size_t>(j)];
        const double nkt = mot.torquePerAmp(), I = s.tau[j] / nkt;
        const double p = (mot.resistance * I + mot.voltsPerJointSpeed() * s.qd[j]) * I;
        s.wJt.row(j) =
            (2.0 * W * (p >= 0.0 ? 1.0 : eta) * mot.resistance / (nkt * nkt)) * s.Jt.row(j);
      }
      hess->noalias() += s.Jt.transpose() * s.wJt;
      // The electrical maximum's terms: ∇g = c·Jθ(j) (+ the back-EMF's ken·∂q̇_j/∂θ).
      for (int j = 0; j < n; ++j) {
        const MotorParams& mot = sim_.motors()[static_cast<size_t>(j)];
        const double nkt = mot.torquePerAmp(), ken = mot.voltsPerJointSpeed(), R = mot.resistance;
        const double I = s.tau[j] / nkt, V = R * I + ken * s.qd[j];
        auto term = [&](double w, double cI, double cqd) {
          if (w <= 0.0) return;
          s.dg = cI * s.Jt.row(j).transpose();
          const double* d = &s.partial[static_cast<size_t>(j) * 15 + 5];
          s.dg[0] += cqd * d[0];
          for (int p = 1; p < 5; ++p) s.dg[1 + (p - 1) * n + j] += cqd * d[p];
          curv[2].noalias() += (rho_ * w) * s.dg * s.dg.transpose();
        };
        if (mot.current_limit)
          term(softMaxWeight(std::abs(I) / *mot.current_limit, at.elec, rho_),
               1.0 / (*mot.current_limit * nkt), 0.0);
        if (mot.voltage_limit)
          term(softMaxWeight(std::abs(V) / *mot.voltage_limit, at.elec, rho_),
               R / (*mot.voltage_limit * nkt), ken / *mot.voltage_limit);
        if (const auto& e = model.joint(j).limits.effort)
          term(softMaxWeight(std::abs(I) * nkt / *e, at.elec, rho_), 1.0 / *e, 0.0);
      }
    }
    // γ = λᵀ·∂τ/∂(q, q̇, q̈) (+ the direct q̇ terms), for the energy and the electrical maximum.
    for (int j = 0; j < n; ++j) {
      add(0, j, s.Jq.col(j).dot(s.lam_e), s.Jqd.col(j).dot(s.lam_e) + s.dir_e[j],
          s.M.col(j).dot(s.lam_e));
      add(3, j, s.Jq.col(j).dot(s.lam_c), s.Jqd.col(j).dot(s.lam_c) + s.dir_c[j],
          s.M.col(j).dot(s.lam_c));
    }
  }
  for (int i = 0; i <= kKinematicSamples; ++i) sample(static_cast<double>(i) / kKinematicSamples);
  g.row(6) = s.peak.transpose();
  // ∇²KS = ρ·(Σ w·∇g∇gᵀ − ∇KS∇KSᵀ) + Σ w·∇²g: its first part (positive semidefinite).
  if (hess)
    for (int r = 0; r < 4; ++r) curv[r].noalias() -= rho_ * g.row(1 + r).transpose() * g.row(1 + r);
}

void BlendProblem::chain(const Knots& kn, int k, const double* d, int stride, double* out) const {
  const RobotModel& model = sim_.model();
  const int S = segments(), m = S + 1;
  auto dh = [&](int seg, double v) { out[seg] += v * h_rr_[static_cast<size_t>(seg)]; };
  auto dv = [&](int via, int j, double v) {
    if (via >= 1 && via <= m - 2) out[S + (via - 1) * n_ + j] += v * model.joint(j).limits.velocity;
  };
  auto da = [&](int via, int j, double v) {  // viaAcceleration's derivatives
    if (via < 1 || via > m - 2) return;
    const double h0 = kn.h[static_cast<size_t>(via) - 1], h1 = kn.h[static_cast<size_t>(via)];
    const double w0 = w_(j, via - 1) - w_(j, via), w1 = w_(j, via + 1) - w_(j, via);
    const double v0 = kn.v(j, via - 1), vk = kn.v(j, via), v1 = kn.v(j, via + 1);
    const double b = kn.blend[static_cast<size_t>(via)];
    const ViaAccelerations a = viaAccelerations(kn, j, via);
    out[blendIndex(via)] += v * (a.cubic - a.central);
    // The central difference (v_{via+1} − v_{via−1}) / (h_{via−1} + h_via), weight 1 − b.
    const double D = h0 + h1, c = (1.0 - b) * v;
    dv(via + 1, j, c / D);
    dv(via - 1, j, -c / D);
    dh(via - 1, -c * a.central / D);
    dh(via, -c * a.central / D);
    // The cubic Hermite segments' mean acceleration, weight b.
    const double e = b * v;
    dv(via - 1, j, e / h0);
    dv(via, j, e * (2.0 / h0 - 2.0 / h1));
    dv(via + 1, j, -e / h1);
    dh(via - 1, -e * (6.0 * w0 / (h0 * h0 * h0) + (v0 + 2.0 * vk) / (h0 * h0)));
    dh(via, e * (-6.0 * w1 / (h1 * h1 * h1) + (2.0 * vk + v1) / (h1 * h1)));
  };
  dh(k, d[0]);
  for (int j = 0; j < n_; ++j) {
    dv(k, j, d[stride * (1 + j)]);
    da(k, j, d[stride * (1 + n_ + j)]);
    dv(k + 1, j, d[stride * (1 + 2 * n_ + j)]);
    da(k + 1, j, d[stride * (1 + 3 * n_ + j)]);
  }
}

}  // namespace armplan::detail
