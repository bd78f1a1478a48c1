// The trajectory stage's nonlinear program and its solve (blend_problem.hpp).
#include "blend_problem.hpp"

#include <nlopt.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../util/gauss_legendre.hpp"
#include "../util/parallel.hpp"
#include "../util/tanh.hpp"
#include "armplan/error.hpp"
#include "blend_terms.hpp"
#include "quintic_hermite.hpp"

namespace armplan::detail {
namespace {

constexpr double kPanel = 1.0;        // longest panel of a rest-to-rest segment [s]
constexpr int kWholeVariables = 200;  // above this, the route is optimised in windows
// Above this (and up to kWholeVariables), the whole problem goes to the Newton solver; SLSQP's
// dense subproblem costs little below it, and its quasi-Newton steps need fewer evaluations.
constexpr int kNewtonVariables = 100;
constexpr int kWindow = 8;              // segments per window
constexpr double kFeasible = 1e-4;      // a constraint within this of 0 counts as met
constexpr double kStartBlend = 0.5;     // every via's blend variable at the start
constexpr int kTwoStartVariables = 60;  // up to this, the whole problem also starts from blend 0
// The smoother retry's sharpness of the smooth maxima (sharp acceleration maxima, q̈ ∝ 1/h²,
// can make the optimiser's steps overshoot until it stops at an infeasible point).
constexpr double kRhoSmooth = 100.0;
constexpr double kRetryGain = 0.05;       // a sharp run saving less is retried smooth,
constexpr double kRetryViolation = 1e-2;  // and one that ends more infeasible

}  // namespace

BlendProblem::BlendProblem(const EdgeSimulator& sim, const TrajectoryOptions& options,
                           Eigen::MatrixXd waypoints, double time_cap, Eigen::VectorXd v0,
                           Eigen::VectorXd a0)
    : sim_(sim),
      options_(options),
      w_(std::move(waypoints)),
      n_(sim.model().dof()),
      time_cap_(time_cap),
      v0_(std::move(v0)),
      a0_(std::move(a0)),
      moving_(v0_.lpNorm<Eigen::Infinity>() > 0.0 || a0_.lpNorm<Eigen::Infinity>() > 0.0) {
  for (Eigen::Index k = 0; k + 1 < w_.cols(); ++k)
    h_rr_.push_back(
        quinticDuration(sim.model(), w_.col(k), w_.col(k + 1), sim.controller().min_duration));
  // Panels per segment from its rest-to-rest duration: fixed, so the objective is smooth in
  // the durations.
  for (const double h : h_rr_)
    panels_.push_back(std::clamp(static_cast<int>(std::ceil(h / kPanel)), 1, 8));
  for (int j = 0; j < n_; ++j) speed_scale_ += std::pow(sim.model().joint(j).limits.velocity, 2);
  speed_scale_ = std::sqrt(speed_scale_);
}

void BlendProblem::knots(const double* x, double velocity_scale, double time_scale,
                         Knots& out) const {
  const RobotModel& model = sim_.model();
  const int m = static_cast<int>(w_.cols()), S = segments();
  out.h.resize(static_cast<size_t>(S));
  for (int k = 0; k < S; ++k)
    out.h[static_cast<size_t>(k)] = time_scale * x[k] * h_rr_[static_cast<size_t>(k)];
  out.v.setZero(n_, m);
  out.a.setZero(n_, m);
  out.v.col(0) = v0_;  // a moving start keeps its state (the time scale is 1 then)
  out.a.col(0) = a0_;
  for (int k = 1; k + 1 < m; ++k)
    for (int j = 0; j < n_; ++j)
      out.v(j, k) = x[S + (k - 1) * n_ + j] * model.joint(j).limits.velocity / time_scale;
  out.blend.assign(static_cast<size_t>(m), 0.0);
  for (int k = 1; k + 1 < m; ++k) out.blend[static_cast<size_t>(k)] = x[blendIndex(k)];
  for (int k = 1; k + 1 < m; ++k)
    for (int j = 0; j < n_; ++j) out.a(j, k) = viaAcceleration(out, j, k);
  // A blend shrunk toward rest: the vias' velocities and accelerations scaled alike.
  out.v.middleCols(1, m - 2) *= velocity_scale;
  out.a.middleCols(1, m - 2) *= velocity_scale;
}

BlendProblem::ViaAccelerations BlendProblem::viaAccelerations(const Knots& kn, int j, int k) const {
  const double h0 = kn.h[static_cast<size_t>(k) - 1], h1 = kn.h[static_cast<size_t>(k)];
  const double in =
      6.0 * (w_(j, k - 1) - w_(j, k)) / (h0 * h0) + (2.0 * kn.v(j, k - 1) + 4.0 * kn.v(j, k)) / h0;
  const double out =
      6.0 * (w_(j, k + 1) - w_(j, k)) / (h1 * h1) - (4.0 * kn.v(j, k) + 2.0 * kn.v(j, k + 1)) / h1;
  return {(kn.v(j, k + 1) - kn.v(j, k - 1)) / (h0 + h1), 0.5 * (in + out)};
}

double BlendProblem::viaAcceleration(const Knots& kn, int j, int k) const {
  const ViaAccelerations a = viaAccelerations(kn, j, k);
  return a.central + kn.blend[static_cast<size_t>(k)] * (a.cubic - a.central);
}

SmoothTrajectory BlendProblem::build(const std::vector<double>& x, double velocity_scale,
                                     double time_scale) const {
  Knots kn;
  knots(x.data(), velocity_scale, moving_ ? 1.0 : time_scale, kn);
  std::vector<double> t{0.0};
  for (const double h : kn.h) t.push_back(t.back() + h);
  return {w_, kn.v, kn.a, std::move(t)};
}

double BlendProblem::coefficients(const Knots& kn, int k, Scratch& s) const {
  const double h = kn.h[static_cast<size_t>(k)];
  for (int j = 0; j < n_; ++j)
    quinticHermite(w_(j, k), kn.v(j, k), kn.a(j, k), w_(j, k + 1), kn.v(j, k + 1), kn.a(j, k + 1),
                   h, &s.coef[static_cast<size_t>(j) * 6]);
  return h;
}

double BlendProblem::regenerationFactor() const {
  return sim_.simulation().regeneration ? sim_.simulation().regeneration_efficiency : 0.0;
}

void BlendProblem::segment(const Knots& kn, int k, double t0, double lo, double hi, Scratch& s,
                           Segment& out) const {
  const RobotModel& model = sim_.model();
  const auto& gl = gaussLegendreRule<kEnergyNodes>();
  const double h = coefficients(kn, k, s), eta = regenerationFactor();
  // Smooth maxima (and a smooth minimum) over the samples, so that the optimiser's models of
  // the constraints hold between iterations.
  SoftMax vel(rho_), acc(rho_), elec(rho_), pos(rho_), slow(kRhoSharp);
  out = Segment{};
  auto at = [&](double u) {  // u in [0, 1]: the kinematics there, and their limit ratios
    for (int j = 0; j < n_; ++j) {
      quinticAt(&s.coef[static_cast<size_t>(j) * 6], u, h, s.q[j], s.qd[j], s.qdd[j]);
      const JointRatios r = jointRatios(model.joint(j).limits, s.q[j], s.qd[j], s.qdd[j]);
      vel.add(r.vel);
      acc.add(r.acc);
      pos.add(r.pos);
    }
    const double speed = s.qd.norm(), t = t0 + u * h;
    out.peak = std::max(out.peak, speed);
    if (t > lo && t < hi) slow.add(-speed / speed_scale_);
  };
  const int panels = panels_[static_cast<size_t>(k)];
  for (int i = 0; i < kEnergyNodes * panels; ++i) {
    const int g = i % kEnergyNodes;
    at(energyNode(i, panels, gl));
    sim_.motorCommands(s.dyn, s.q, s.qd, s.qdd, s.current, s.voltage);
    for (int j = 0; j < n_; ++j) {
      const MotorParams& mot = sim_.motors()[static_cast<size_t>(j)];
      const double p = s.voltage[j] * s.current[j];
      out.energy += 0.5 * h / panels * gl.w[static_cast<size_t>(g)] * (p >= 0.0 ? p : eta * p);
      if (mot.current_limit) elec.add(std::abs(s.current[j]) / *mot.current_limit);
      if (mot.voltage_limit) elec.add(std::abs(s.voltage[j]) / *mot.voltage_limit);
      if (const auto& e = model.joint(j).limits.effort)
        elec.add(std::abs(s.current[j]) * mot.gear_ratio * mot.torque_constant / *e);
    }
  }
  for (int i = 0; i <= kKinematicSamples; ++i) at(static_cast<double>(i) / kKinematicSamples);
  out.vel = vel.value(), out.acc = acc.value(), out.pos = pos.value();
  out.elec = elec.empty() ? 0.0 : elec.value();
  out.slowest = slow.empty() ? kInf : -slow.value() * speed_scale_;
}

void BlendProblem::assemble(const std::vector<Segment>& seg, double T, double* c) const {
  const double keep = 1.0 - options_.limit_margin;
  double peak = 0.0;
  for (const Segment& s : seg) peak = std::max(peak, s.peak);
  // The no-stop condition with a margin, relative to the peak speed.
  const double floor = options_.min_speed_fraction * 1.5 * peak;
  c[0] = T / time_cap_ - 1.0;
  for (int k = lo_; k <= hi_; ++k) {
    const Segment& s = seg[static_cast<size_t>(k)];
    double* r = c + 1 + 5 * (k - lo_);
    r[0] = s.vel - keep;
    r[1] = s.acc - keep;
    r[2] = s.elec - keep;
    r[3] = s.pos;
    r[4] = std::isfinite(s.slowest) ? (floor - s.slowest) / std::max(peak, 1e-9) : -1.0;
  }
  for (size_t i = 0; i < allow_.size(); ++i) c[i] -= allow_[i];
}

void BlendProblem::select(const std::vector<double>& x, int first, int last) {
  const int S = segments();
  if (static_cast<int>(x.size()) != allVariables() || first < 0 || last >= S || first > last)
    throw Error("BlendProblem::select: a window outside the route");
  full_ = x;
  elements_.assign(static_cast<size_t>(S), Element{});
  free_.clear();
  for (int k = first; k <= last; ++k) free_.push_back(k);
  for (int k = first + 1; k <= last; ++k) {  // the vias inside the window
    for (int j = 0; j < n_; ++j) free_.push_back(S + (k - 1) * n_ + j);
    free_.push_back(blendIndex(k));
  }
  lo_ = std::max(first - 1, 0), hi_ = std::min(last + 1, S - 1);
  // Every segment at x: the window's evaluations recompute [lo_, hi_] only.
  Scratch s(*this);
  knots(full_.data(), 1.0, 1.0, s.knots);
  double T = 0.0;
  for (const double h : s.knots.h) T += h;
  base_.resize(static_cast<size_t>(S));
  double t0 = 0.0;
  for (int k = 0; k < S; ++k) {
    segment(s.knots, k, t0, 0.1 * T, 0.9 * T, s, base_[static_cast<size_t>(k)]);
    t0 += s.knots.h[static_cast<size_t>(k)];
  }
  // The segments at the window's edges also depend on variables held outside it: their
  // constraints only must not get worse than at the start; the window's own must hold.
  allow_.clear();
  x_.clear();
  scale_ = 1.0;
  evaluateAt(freeValues(x).data(), false);
  allow_.assign(c_.size(), 0.0);
  for (int k = lo_; k <= hi_; ++k)
    if (k < first || k > last)
      for (int r = 0; r < 5; ++r) {
        const auto i = static_cast<size_t>(1 + 5 * (k - lo_) + r);
        allow_[i] = std::max(0.0, c_[i]);
      }
  x_.clear();
  has_gradient_ = false;
}

std::vector<double> BlendProblem::freeValues(const std::vector<double>& x) const {
  std::vector<double> out;
  for (const int i : free_) out.push_back(x[static_cast<size_t>(i)]);
  return out;
}

double BlendProblem::windowPass(Scratch& s, const double* xf, double lo, double hi) const {
  for (size_t p = 0; p < free_.size(); ++p) s.x[static_cast<size_t>(free_[p])] = xf[p];
  knots(s.x.data(), 1.0, 1.0, s.knots);
  double T = 0.0, t0 = 0.0;
  for (int k = 0; k < segments(); ++k) {
    if (k < lo_) t0 += s.knots.h[static_cast<size_t>(k)];
    T += s.knots.h[static_cast<size_t>(k)];
  }
  if (lo < 0.0) lo = 0.1 * T, hi = 0.9 * T;  // the no-stop window of this point
  for (int k = lo_; k <= hi_; ++k) {
    segment(s.knots, k, t0, lo, hi, s, s.seg[static_cast<size_t>(k)]);
    t0 += s.knots.h[static_cast<size_t>(k)];
  }
  return T;
}

void BlendProblem::evaluateAt(const double* x, bool gradient) {
  const int N = variables(), M = constraintCount();
  auto energy = [&](const std::vector<Segment>& seg, double T) {
    double e = options_.time_weight * T;
    for (int k = lo_; k <= hi_; ++k) e += seg[static_cast<size_t>(k)].energy;
    return e;
  };
  if (x_.size() != static_cast<size_t>(N) || !std::equal(x, x + N, x_.begin())) {
    ++evaluations_;
    x_.assign(x, x + N);
    Scratch s(*this);
    s.x = full_;
    s.seg = base_;
    T_ = windowPass(s, x, -1.0, -1.0);
    seg_ = s.seg;
    f_ = energy(seg_, T_);
    c_.resize(static_cast<size_t>(M));
    assemble(seg_, T_, c_.data());
    has_gradient_ = false;
  }
  if (!gradient || has_gradient_) return;
  ++evaluations_;
  const double lo = 0.1 * T_, hi = 0.9 * T_;  // the no-stop window, as at x_
  const int S = segments(), NA = allVariables();
  std::vector<double> all = full_;
  for (size_t p = 0; p < free_.size(); ++p) all[static_cast<size_t>(free_[p])] = x_[p];
  knots(all.data(), 1.0, 1.0, knots_);
  std::vector<double> start(static_cast<size_t>(S) + 1, 0.0);
  for (int k = 0; k < S; ++k)
    start[static_cast<size_t>(k) + 1] =
        start[static_cast<size_t>(k)] + knots_.h[static_cast<size_t>(k)];
  local_.resize(static_cast<size_t>(S));
  local_hess_.resize(static_cast<size_t>(S));
  local_curv_.resize(static_cast<size_t>(S));
  parallelFor(
      static_cast<size_t>(hi_ - lo_ + 1), 0,
      [&](const tbb::blocked_range<size_t>& r) {
        Scratch s(*this);
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const int k = lo_ + static_cast<int>(i);
          const auto ks = static_cast<size_t>(k);
          segmentGradient(knots_, k, start[ks], lo, hi, seg_[ks], s, local_[ks],
                          curvature_ ? &local_hess_[ks] : nullptr, local_curv_[ks].data());
        }
      },
      1);
  // Chained to the variables: rows of all variables, then the free ones'.
  std::vector<double> row(static_cast<size_t>(NA));
  auto take = [&](double factor, double* dst) {
    for (size_t p = 0; p < free_.size(); ++p) dst[p] = factor * row[static_cast<size_t>(free_[p])];
  };
  auto segmentRow = [&](int k, int r) {
    const LocalGradient& g = local_[static_cast<size_t>(k)];
    chain(knots_, k, &g(r, 0), static_cast<int>(g.rows()), row.data());
  };
  grad_.assign(static_cast<size_t>(N), 0.0);
  jac_.assign(static_cast<size_t>(M) * static_cast<size_t>(N), 0.0);
  std::fill(row.begin(), row.end(), 0.0);
  for (int k = 0; k < S; ++k)
    row[static_cast<size_t>(k)] += options_.time_weight * h_rr_[static_cast<size_t>(k)];
  for (int k = lo_; k <= hi_; ++k) segmentRow(k, 0);
  take(scale_, grad_.data());
  auto jacRow = [&](int c) {
    return jac_.data() + static_cast<size_t>(c) * static_cast<size_t>(N);
  };
  std::fill(row.begin(), row.end(), 0.0);
  for (int k = 0; k < S; ++k)
    row[static_cast<size_t>(k)] = h_rr_[static_cast<size_t>(k)] / time_cap_;
  take(1.0, jacRow(0));
  // The no-stop rows depend on the peak speed over all segments (the first of the largest).
  int top = 0;
  for (int k = 1; k < S; ++k)
    if (seg_[static_cast<size_t>(k)].peak > seg_[static_cast<size_t>(top)].peak) top = k;
  const double peak = seg_[static_cast<size_t>(top)].peak;
  std::vector<double> dpeak(static_cast<size_t>(NA), 0.0);
  if (top >= lo_ && top <= hi_) {
    std::fill(row.begin(), row.end(), 0.0);
    segmentRow(top, 6);
    dpeak = row;
  }
  const double F = options_.min_speed_fraction * 1.5;
  for (int k = lo_; k <= hi_; ++k) {
    const int c = 1 + 5 * (k - lo_);
    for (int r = 0; r < 4; ++r) {  // vel, acc, elec, pos
      std::fill(row.begin(), row.end(), 0.0);
      segmentRow(k, 1 + r);
      take(1.0, jacRow(c + r));
    }
    const double slowest = seg_[static_cast<size_t>(k)].slowest;
    if (!std::isfinite(slowest)) continue;
    std::fill(row.begin(), row.end(), 0.0);
    segmentRow(k, 5);
    // (F·peak − slowest) / max(peak, 1e-9)
    const double den = std::max(peak, 1e-9);
    for (int i = 0; i < NA; ++i) {
      const auto ii = static_cast<size_t>(i);
      row[ii] = peak > 1e-9 ? -row[ii] / den + slowest / (den * den) * dpeak[ii]
                            : (F * dpeak[ii] - row[ii]) / den;
    }
    take(1.0, jacRow(c + 4));
  }
  has_gradient_ = true;
  if (!curvature_) return;
  // The objective's Gauss–Newton Hessian: Σ_k Pₖᵀ·Hₖ·Pₖ with Pₖ = ∂θₖ/∂x (its rows by chain()).
  std::vector<int> at(static_cast<size_t>(NA), -1);
  for (size_t p = 0; p < free_.size(); ++p) at[static_cast<size_t>(free_[p])] = static_cast<int>(p);
  hess_.setZero(N, N);
  const int L = 1 + 4 * n_;
  Eigen::MatrixXd Pc, B;
  std::vector<double> unit(static_cast<size_t>(L));
  std::vector<int> cols;
  for (int k = lo_; k <= hi_; ++k) {
    // The variables segment k's θ depends on: durations k−1..k+1, the velocities of vias
    // k−1..k+2, the blends of vias k and k+1 (those free).
    cols.clear();
    auto use = [&](int v) {
      if (v >= 0 && v < NA && at[static_cast<size_t>(v)] >= 0) cols.push_back(v);
    };
    for (int q = k - 1; q <= k + 1; ++q)
      if (q >= 0 && q < S) use(q);
    for (int via = k - 1; via <= k + 2; ++via)
      if (via >= 1 && via <= S - 1)
        for (int j = 0; j < n_; ++j) use(S + (via - 1) * n_ + j);
    for (int via = k; via <= k + 1; ++via)
      if (via >= 1 && via <= S - 1) use(blendIndex(via));
    const auto E = static_cast<Eigen::Index>(cols.size());
    // Pₖ's rows by chain() of each unit θ-direction, on those variables.
    Pc.resize(L, E);
    for (int i = 0; i < L; ++i) {
      std::fill(unit.begin(), unit.end(), 0.0);
      unit[static_cast<size_t>(i)] = 1.0;
      std::fill(row.begin(), row.end(), 0.0);
      chain(knots_, k, unit.data(), 1, row.data());
      for (Eigen::Index c = 0; c < E; ++c)
        Pc(i, c) = row[static_cast<size_t>(cols[static_cast<size_t>(c)])];
    }
    B.noalias() = Pc.transpose() * local_hess_[static_cast<size_t>(k)] * Pc;
    // The element's curvature that the Gauss–Newton term misses (the torques' own curvature
    // weighted by the currents, the back-EMF terms, θ's curvature in x): a symmetric rank-one
    // secant correction from its successive gradients.
    Element& el = elements_[static_cast<size_t>(k)];
    Eigen::VectorXd xe(E), ge;
    for (Eigen::Index c = 0; c < E; ++c)
      xe[c] = all[static_cast<size_t>(cols[static_cast<size_t>(c)])];
    ge = scale_ * (Pc.transpose() * local_[static_cast<size_t>(k)].row(0).transpose());
    B *= scale_;
    if (el.x.size() == E && el.C.rows() == E) {
      const Eigen::VectorXd sx = xe - el.x;
      const Eigen::VectorXd r = ge - el.g - B * sx - el.C * sx;
      const double rs = r.dot(sx);
      if (std::abs(rs) > 1e-8 * r.norm() * sx.norm() && sx.norm() > 0.0)
        el.C += r * r.transpose() / rs;
    } else {
      el.C.setZero(E, E);
    }
    el.x = xe, el.g = ge;
    el.P = Pc;
    el.at.clear();
    for (const int v : cols) el.at.push_back(at[static_cast<size_t>(v)]);
    // The element's model, made positive semidefinite (its negative eigenvalues set to 0).
    if (el.C.any()) {  // (without a correction B is a Gauss–Newton sum: semidefinite)
      B += el.C;
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(B);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() < 0.0) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(B);
        B = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() *
            es.eigenvectors().transpose();
      }
    }
    for (size_t a = 0; a < cols.size(); ++a)
      for (size_t b = 0; b < cols.size(); ++b)
        hess_(at[static_cast<size_t>(cols[a])], at[static_cast<size_t>(cols[b])]) +=
            B(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }
}

void BlendProblem::addConstraintCurvature(const double* w, Eigen::MatrixXd& H) const {
  const int L = 1 + 4 * n_;
  Eigen::MatrixXd A(L, L), B;
  for (int k = lo_; k <= hi_; ++k) {
    const Element& el = elements_[static_cast<size_t>(k)];
    A.setZero();
    bool any = false;
    for (int r = 0; r < 4; ++r) {
      const double wr = w[1 + 5 * (k - lo_) + r];
      if (wr > 0.0)
        A += wr * local_curv_[static_cast<size_t>(k)][static_cast<size_t>(r)], any = true;
    }
    if (!any) continue;
    B.noalias() = el.P.transpose() * A * el.P;
    for (size_t a = 0; a < el.at.size(); ++a)
      for (size_t b = 0; b < el.at.size(); ++b)
        if (el.at[a] >= el.at[b])
          H(el.at[a], el.at[b]) += B(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }
}

double BlendProblem::violation() const {
  double v = 0.0;
  for (const double c : c_) v = std::max(v, c);
  return v;
}

double BlendProblem::objective(const double* x, double* grad) {
  evaluateAt(x, grad != nullptr);
  if (grad) std::copy(grad_.begin(), grad_.end(), grad);
  return scale_ * f_;
}

void BlendProblem::constraints(double* c, const double* x, double* grad) {
  evaluateAt(x, grad != nullptr);
  std::copy(c_.begin(), c_.end(), c);
  if (grad) std::copy(jac_.begin(), jac_.end(), grad);
}

namespace {

double objectiveCallback(unsigned, const double* x, double* grad, void* data) {
  return static_cast<BlendProblem*>(data)->objective(x, grad);
}

void constraintCallback(unsigned, double* c, unsigned, const double* x, double* grad, void* data) {
  static_cast<BlendProblem*>(data)->constraints(c, x, grad);
}

}  // namespace

void BlendProblem::slsqp(std::vector<double>& x, const std::vector<double>& lower,
                         const std::vector<double>& upper) {
  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(x.size()));
  if (!opt) throw Error("trajectory stage: NLopt could not create its optimiser");
  // A constraint counts as met within kFeasible: the optimiser already keeps limit_margin from
  // every limit, and the dense checks of the result decide.
  const std::vector<double> tol(static_cast<size_t>(constraintCount()), kFeasible);
  nlopt_set_lower_bounds(opt, lower.data());
  nlopt_set_upper_bounds(opt, upper.data());
  nlopt_set_min_objective(opt, objectiveCallback, this);
  nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(constraintCount()),
                                   constraintCallback, this, tol.data());
  nlopt_set_maxeval(opt, options_.max_evaluations);
  nlopt_set_ftol_rel(opt, 1e-6);
  double f = 0.0;
  (void)nlopt_optimize(opt, x.data(), &f);
  nlopt_destroy(opt);
}

double stoppingTime(const RobotModel& model, const Eigen::VectorXd& v) {
  double t = 0.0;
  for (int j = 0; j < model.dof(); ++j)
    t = std::max(t, std::abs(v[j]) / model.joint(j).limits.acceleration);
  return t;
}

void BlendProblem::start(std::vector<double>& x, std::vector<double>& lo,
                         std::vector<double>& hi) const {
  const RobotModel& model = sim_.model();
  const int S = segments(), N = allVariables();
  x.resize(static_cast<size_t>(N)), lo.resize(x.size()), hi.resize(x.size());
  for (int k = 0; k < S; ++k) {
    x[static_cast<size_t>(k)] = 1.0;
    lo[static_cast<size_t>(k)] = 0.2;
    hi[static_cast<size_t>(k)] = 2.0;
  }
  // From a moving start the first segment may also need the time to stop and turn.
  const double stop = stoppingTime(model, v0_);
  x[0] += 2.0 * stop / h_rr_[0];
  hi[0] += 4.0 * stop / h_rr_[0];
  for (int k = 1; k < S; ++k)
    for (int j = 0; j < n_; ++j) {
      const auto i = static_cast<size_t>(S + (k - 1) * n_ + j);
      const double v = (w_(j, k + 1) - w_(j, k - 1)) /
                       (h_rr_[static_cast<size_t>(k) - 1] + h_rr_[static_cast<size_t>(k)]);
      x[i] = std::clamp(0.5 * v / model.joint(j).limits.velocity, -0.9, 0.9);
      lo[i] = -1.0;
      hi[i] = 1.0;
    }
  for (int k = 1; k < S; ++k) {
    const auto i = static_cast<size_t>(blendIndex(k));
    x[i] = kStartBlend;
    lo[i] = 0.0;
    hi[i] = 1.0;
  }
}

std::vector<std::vector<double>> BlendProblem::optimise() {
  const int S = segments();
  std::vector<double> x, lo, hi;
  start(x, lo, hi);
  if (S < 2) return {x};
  // The whole problem while the dense linear algebra is small; beyond that, windows of kWindow
  // segments, half overlapping, swept twice.
  const bool windows = allVariables() > kWholeVariables;
  const bool newton = !windows && allVariables() > kNewtonVariables;
  curvature_ = newton;
  const int sweeps = windows ? 2 : 1, width = windows ? kWindow : S;
  const int stride = windows ? kWindow / 2 : S;
  // The rest-to-rest chain's objective (every duration factor 1, every via at rest) on the
  // whole problem from rest: the reference of a run's gain (windows retry infeasible ends only).
  double f_rr = kInf;
  if (!windows && !moving_) {
    std::vector<double> chain = x;
    std::fill(chain.begin(), chain.begin() + S, 1.0);
    std::fill(chain.begin() + S, chain.end(), 0.0);
    rho_ = kRhoSharp;
    select(chain, 0, S - 1);
    evaluateAt(freeValues(chain).data(), false);
    f_rr = f_;
  }
  // One window's runs on `point` (all variables), its result kept in it; returns the
  // violation it ends with.
  auto window = [&](std::vector<double>& point, int first, int last) {
    // Sharp maxima first; if the optimiser ends clearly infeasible or saves less than kRetryGain on
    // the rest-to-rest chain, once more from the same start with smoother ones, which it follows
    // more easily (they are more conservative, so the start may violate them a little); the
    // better run is kept.
    std::vector<double> keep;
    double keep_f = kInf, keep_v = kInf, f0 = 0.0, start_v = kInf;
    for (const double rho : {kRhoSharp, kRhoSmooth}) {
      rho_ = rho;
      select(point, first, last);
      std::vector<double> xf = freeValues(point), lf = freeValues(lo), hf = freeValues(hi);
      evaluateAt(xf.data(), false);
      scale_ = 1.0 / std::max(std::abs(f_), 1e-9);
      f0 = f_;
      const double v0 = violation();
      start_v = std::min(start_v, v0);
      // A run that stops early returns its best point (or, for SLSQP, its start); the checks
      // decide.
      if (newton)
        xf = solveNewton(*this, xf, lf, hf,
                         NewtonOptions{kFeasible, 1e-6, 1e-4, options_.max_evaluations})
                 .x;
      else
        slsqp(xf, lf, hf);
      evaluateAt(xf.data(), false);
      const double v = violation();
      // A run counts if it ends feasible (or less infeasible) and no worse than its start.
      const bool counts = v <= kFeasible ? f_ <= f0 || v0 > kFeasible : v < v0;
      const bool better = v <= kFeasible ? keep_v > kFeasible || f_ < keep_f : v < keep_v;
      if (counts && better) keep = xf, keep_f = f_, keep_v = v;
      if (keep_v <= kRetryViolation && keep_f <= (1.0 - kRetryGain) * f_rr) break;
    }
    if (!keep.empty())
      for (size_t p = 0; p < free_.size(); ++p) point[static_cast<size_t>(free_[p])] = keep[p];
    return keep.empty() ? start_v : keep_v;
  };
  // A small whole problem also runs from every via's blend at 0 (the accelerations from the
  // velocities alone): the optimiser can end in a local optimum, or stop short of feasibility, from
  // either start, and the checks of the two results decide.
  std::vector<std::vector<double>> out{x};
  if (!windows && allVariables() <= kTwoStartVariables) {
    out.push_back(x);
    for (int k = 1; k < S; ++k) out.back()[static_cast<size_t>(blendIndex(k))] = 0.0;
  }
  for (std::vector<double>& point : out)
    for (int sweep = 0; sweep < sweeps; ++sweep)
      for (int first = 0; first < S; first += stride) {
        const int last = std::min(first + width - 1, S - 1);
        // A window that stays clearly infeasible: once more, twice as wide around it.
        if (window(point, first, last) > kRetryViolation && windows)
          (void)window(point, std::max(first - kWindow / 2, 0),
                       std::min(last + kWindow / 2, S - 1));
        if (last == S - 1) break;
      }
  return out;
}

}  // namespace armplan::detail
