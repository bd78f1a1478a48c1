// The trajectory stage's nonlinear program and its SLSQP solve (blend_problem.hpp).
#include "blend_problem.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../util/gauss_legendre.hpp"
#include "../util/parallel.hpp"
#include "../util/tanh.hpp"
#include "armplan/error.hpp"
#include "quintic_hermite.hpp"

namespace armplan::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kEnergyNodes = 8;        // Gauss–Legendre nodes of the energy per panel
constexpr double kPanel = 1.0;         // longest panel of a rest-to-rest segment [s]
constexpr int kKinematicSamples = 16;  // uniform limit samples per segment besides the nodes
constexpr int kWholeVariables = 200;   // above this, the route is optimised in windows
constexpr int kWindow = 8;             // segments per window
constexpr double kFeasible = 1e-4;     // a constraint within this of 0 counts as met
// The smooth maxima's sharpness (values are limit ratios): the sharp one, and the smoother
// retry (sharp acceleration maxima, q̈ ∝ 1/h², can make SLSQP's steps overshoot until it stops
// at an infeasible point). The no-stop speed's smooth minimum is always sharp.
constexpr double kRhoSharp = 300.0, kRhoSmooth = 100.0;
constexpr double kRetryGain = 0.05;       // a sharp run saving less is retried smooth,
constexpr double kRetryViolation = 1e-2;  // and one that ends more infeasible
constexpr double kStepQ = 1e-7;           // difference steps of the torques' Jacobians [rad|m]
constexpr double kStepQd = 1e-6;          // [rad/s|m/s] (exact up to it: quadratic in q̇)

/// A smooth upper bound of the maximum of the values added, by at most ln(count)/rho above it
/// (the Kreisselmeier–Steinhauser function, computed stably as the values stream in).
class SoftMax {
 public:
  explicit SoftMax(double rho) : rho_(rho) {}
  void add(double g) {
    if (g > m_) {
      s_ = s_ * std::exp(rho_ * (m_ - g)) + 1.0;
      m_ = g;
    } else if (g > m_ - 40.0 / rho_) {  // smaller terms are below e^−40 of the largest
      s_ += std::exp(rho_ * (g - m_));
    }
  }
  [[nodiscard]] bool empty() const { return s_ == 0.0; }
  [[nodiscard]] double value() const { return m_ + std::log(s_) / rho_; }

 private:
  double rho_, m_ = -kInf, s_ = 0.0;
};

/// ∂value/∂g of a SoftMax(rho) whose value is `value` for a term g (0 below e^−40).
inline double softMaxWeight(double g, double value, double rho) {
  return g > value - 40.0 / rho ? std::exp(rho * (g - value)) : 0.0;
}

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

struct BlendProblem::Scratch {
  explicit Scratch(const BlendProblem& p)
      : dyn(p.sim_.model()),
        q(p.n_),
        qd(p.n_),
        qdd(p.n_),
        current(p.n_),
        voltage(p.n_),
        coef(static_cast<size_t>(p.n_) * 6),
        partial(static_cast<size_t>(p.n_) * 15),
        tau(p.n_),
        tau_nf(p.n_),
        step(p.n_),
        lam_e(p.n_),
        lam_c(p.n_),
        dir_e(p.n_),
        dir_c(p.n_),
        Jq(p.n_, p.n_),
        Jqd(p.n_, p.n_),
        M(p.n_, p.n_),
        peak(1 + 4 * p.n_) {}
  Workspace dyn;
  Eigen::VectorXd q, qd, qdd, current, voltage;
  std::vector<double> coef;
  // The gradient's: ∂(q, q̇, q̈)_j / ∂(h, v0_j, a0_j, v1_j, a1_j) at a sample (15 per joint),
  // the torques and their Jacobians at a node, the energy's and the electrical maximum's
  // sensitivities to τ and (directly) to q̇, the peak speed's local gradient.
  std::vector<double> partial;
  Eigen::VectorXd tau, tau_nf, step, lam_e, lam_c, dir_e, dir_c;
  Eigen::MatrixXd Jq, Jqd, M;
  Eigen::VectorXd peak;
  Knots knots;
  std::vector<Segment> seg;
  std::vector<double> x, c;
};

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
      out.v(j, k) =
          velocity_scale * x[S + (k - 1) * n_ + j] * model.joint(j).limits.velocity / time_scale;
  for (int k = 1; k + 1 < m; ++k)
    out.a.col(k) = (out.v.col(k + 1) - out.v.col(k - 1)) /
                   (out.h[static_cast<size_t>(k) - 1] + out.h[static_cast<size_t>(k)]);
}

SmoothTrajectory BlendProblem::build(const std::vector<double>& x, double velocity_scale,
                                     double time_scale) const {
  Knots kn;
  knots(x.data(), velocity_scale, moving_ ? 1.0 : time_scale, kn);
  std::vector<double> t{0.0};
  for (const double h : kn.h) t.push_back(t.back() + h);
  return {w_, kn.v, kn.a, std::move(t)};
}

void BlendProblem::segment(const Knots& kn, int k, double t0, double lo, double hi, Scratch& s,
                           Segment& out) const {
  const RobotModel& model = sim_.model();
  const auto& gl = gaussLegendreRule<kEnergyNodes>();
  const double h = kn.h[static_cast<size_t>(k)];
  for (int j = 0; j < n_; ++j)
    quinticHermite(w_(j, k), kn.v(j, k), kn.a(j, k), w_(j, k + 1), kn.v(j, k + 1), kn.a(j, k + 1),
                   h, &s.coef[static_cast<size_t>(j) * 6]);
  const double eta =
      sim_.simulation().regeneration ? sim_.simulation().regeneration_efficiency : 0.0;
  // Smooth maxima (and a smooth minimum) over the samples, so that SLSQP's linearisations of
  // the constraints hold between iterations.
  SoftMax vel(rho_), acc(rho_), elec(rho_), pos(rho_), slow(kRhoSharp);
  out = Segment{};
  auto at = [&](double u) {  // u in [0, 1]: the kinematics there, and their limit ratios
    for (int j = 0; j < n_; ++j) {
      quinticAt(&s.coef[static_cast<size_t>(j) * 6], u, h, s.q[j], s.qd[j], s.qdd[j]);
      const JointLimits& l = model.joint(j).limits;
      vel.add(std::abs(s.qd[j]) / l.velocity);
      acc.add(std::abs(s.qdd[j]) / l.acceleration);
      const double range = std::max(l.upper - l.lower, 1e-9);
      pos.add(std::max(s.q[j] - l.upper, l.lower - s.q[j]) / range);
    }
    const double speed = s.qd.norm(), t = t0 + u * h;
    out.peak = std::max(out.peak, speed);
    if (t > lo && t < hi) slow.add(-speed / speed_scale_);
  };
  const int panels = panels_[static_cast<size_t>(k)];
  for (int i = 0; i < kEnergyNodes * panels; ++i) {
    const int panel = i / kEnergyNodes, g = i % kEnergyNodes;
    at((panel + 0.5 * (1.0 + gl.x[static_cast<size_t>(g)])) / panels);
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

void BlendProblem::segmentGradient(const Knots& kn, int k, double t0, double lo, double hi,
                                   const Segment& at, Scratch& s, LocalGradient& g) const {
  static const UnitQuintics unit;
  const RobotModel& model = sim_.model();
  const auto& gl = gaussLegendreRule<kEnergyNodes>();
  const int n = n_;
  const auto ks = static_cast<size_t>(k);
  const double h = kn.h[ks];
  for (int j = 0; j < n; ++j)
    quinticHermite(w_(j, k), kn.v(j, k), kn.a(j, k), w_(j, k + 1), kn.v(j, k + 1), kn.a(j, k + 1),
                   h, &s.coef[static_cast<size_t>(j) * 6]);
  const double eta =
      sim_.simulation().regeneration ? sim_.simulation().regeneration_efficiency : 0.0;
  g.setZero(7, 1 + 4 * n);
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
      const double sv = s.qd[j] >= 0.0 ? 1.0 : -1.0, sa = s.qdd[j] >= 0.0 ? 1.0 : -1.0;
      add(1, j, 0.0, softMaxWeight(std::abs(s.qd[j]) / l.velocity, at.vel, rho_) * sv / l.velocity,
          0.0);
      add(2, j, 0.0, 0.0,
          softMaxWeight(std::abs(s.qdd[j]) / l.acceleration, at.acc, rho_) * sa / l.acceleration);
      const double range = std::max(l.upper - l.lower, 1e-9);
      const double above = s.q[j] - l.upper, below = l.lower - s.q[j];
      const double wp = softMaxWeight(std::max(above, below) / range, at.pos, rho_) / range;
      add(4, j, above >= below ? wp : -wp, 0.0, 0.0);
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
    const int panel = i / kEnergyNodes, gi = i % kEnergyNodes;
    sample((panel + 0.5 * (1.0 + gl.x[static_cast<size_t>(gi)])) / panels);
    // τ and its Jacobians: ∂τ/∂q and ∂τ/∂q̇ by forward differences (the latter without the
    // friction, which is quadratic in q̇ then, the friction's added exactly), ∂τ/∂q̈ = D(q).
    inverseDynamics(model, s.dyn, s.q, s.qd, s.qdd, s.tau);
    for (int c = 0; c < n; ++c) {
      s.step = s.q;
      s.step[c] += kStepQ;
      inverseDynamics(model, s.dyn, s.step, s.qd, s.qdd, s.current);
      s.Jq.col(c) = (s.current - s.tau) / kStepQ;
    }
    inverseDynamics(model, s.dyn, s.q, s.qd, s.qdd, s.tau_nf, no_friction);
    for (int c = 0; c < n; ++c) {
      s.step = s.qd;
      s.step[c] += kStepQd;
      inverseDynamics(model, s.dyn, s.q, s.step, s.qdd, s.current, no_friction);
      s.Jqd.col(c) = (s.current - s.tau_nf) / kStepQd;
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
      const double nkt = mot.gear_ratio * mot.torque_constant;
      const double ken = mot.gear_ratio * mot.back_emf_constant, R = mot.resistance;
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
}

void BlendProblem::chain(const Knots& kn, int k, const double* d, int stride, double* out) const {
  const RobotModel& model = sim_.model();
  const int S = segments(), m = S + 1;
  auto dh = [&](int seg, double v) { out[seg] += v * h_rr_[static_cast<size_t>(seg)]; };
  auto dv = [&](int via, int j, double v) {
    if (via >= 1 && via <= m - 2) out[S + (via - 1) * n_ + j] += v * model.joint(j).limits.velocity;
  };
  auto da = [&](int via, int j,
                double v) {  // a_via = (v_{via+1} − v_{via−1}) / (h_{via−1} + h_via)
    if (via < 1 || via > m - 2) return;
    const double D = kn.h[static_cast<size_t>(via) - 1] + kn.h[static_cast<size_t>(via)];
    dv(via + 1, j, v / D);
    dv(via - 1, j, -v / D);
    dh(via - 1, -v * kn.a(j, via) / D);
    dh(via, -v * kn.a(j, via) / D);
  };
  dh(k, d[0]);
  for (int j = 0; j < n_; ++j) {
    dv(k, j, d[stride * (1 + j)]);
    da(k, j, d[stride * (1 + n_ + j)]);
    dv(k + 1, j, d[stride * (1 + 2 * n_ + j)]);
    da(k + 1, j, d[stride * (1 + 3 * n_ + j)]);
  }
}

void BlendProblem::select(const std::vector<double>& x, int first, int last) {
  const int S = segments();
  if (static_cast<int>(x.size()) != S + (S - 1) * n_ || first < 0 || last >= S || first > last)
    throw Error("BlendProblem::select: a window outside the route");
  full_ = x;
  free_.clear();
  for (int k = first; k <= last; ++k) free_.push_back(k);
  for (int k = first + 1; k <= last; ++k)  // the vias inside the window
    for (int j = 0; j < n_; ++j) free_.push_back(S + (k - 1) * n_ + j);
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
  const int S = segments(), NA = S + (S - 1) * n_;
  std::vector<double> all = full_;
  for (size_t p = 0; p < free_.size(); ++p) all[static_cast<size_t>(free_[p])] = x_[p];
  knots(all.data(), 1.0, 1.0, knots_);
  std::vector<double> start(static_cast<size_t>(S) + 1, 0.0);
  for (int k = 0; k < S; ++k)
    start[static_cast<size_t>(k) + 1] =
        start[static_cast<size_t>(k)] + knots_.h[static_cast<size_t>(k)];
  local_.resize(static_cast<size_t>(S));
  parallelFor(
      static_cast<size_t>(hi_ - lo_ + 1), 0,
      [&](const tbb::blocked_range<size_t>& r) {
        Scratch s(*this);
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const int k = lo_ + static_cast<int>(i);
          const auto ks = static_cast<size_t>(k);
          segmentGradient(knots_, k, start[ks], lo, hi, seg_[ks], s, local_[ks]);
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

double stoppingTime(const RobotModel& model, const Eigen::VectorXd& v) {
  double t = 0.0;
  for (int j = 0; j < model.dof(); ++j)
    t = std::max(t, std::abs(v[j]) / model.joint(j).limits.acceleration);
  return t;
}

void BlendProblem::start(std::vector<double>& x, std::vector<double>& lo,
                         std::vector<double>& hi) const {
  const RobotModel& model = sim_.model();
  const int S = segments(), N = S + (S - 1) * n_;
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
}

std::vector<double> BlendProblem::optimise() {
  const int S = segments();
  std::vector<double> x, lo, hi;
  start(x, lo, hi);
  if (S < 2) return x;
  // The whole problem while SLSQP's dense subproblem is small; beyond that, windows of kWindow
  // segments, half overlapping, swept twice.
  const bool windows = S + (S - 1) * n_ > kWholeVariables;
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
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (int first = 0; first < S; first += stride) {
      const int last = std::min(first + width - 1, S - 1);
      // Sharp maxima first; if SLSQP ends clearly infeasible or saves less than kRetryGain on the
      // rest-to-rest chain, once more from the same start with smoother ones, which it follows
      // more easily (they are more conservative, so the start may violate them a little); the
      // better run is kept.
      std::vector<double> keep;
      double keep_f = kInf, keep_v = kInf, f0 = 0.0;
      for (const double rho : {kRhoSharp, kRhoSmooth}) {
        rho_ = rho;
        select(x, first, last);
        std::vector<double> xf = freeValues(x), lf = freeValues(lo), hf = freeValues(hi);
        evaluateAt(xf.data(), false);
        scale_ = 1.0 / std::max(std::abs(f_), 1e-9);
        f0 = f_;
        const double v0 = violation();
        nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(xf.size()));
        if (!opt) throw Error("trajectory stage: NLopt could not create its optimiser");
        // A constraint counts as met within 1e-4: the optimiser already keeps limit_margin from
        // every limit, and the dense checks of the result decide.
        std::vector<double> tol(static_cast<size_t>(constraintCount()), kFeasible);
        nlopt_set_lower_bounds(opt, lf.data());
        nlopt_set_upper_bounds(opt, hf.data());
        nlopt_set_min_objective(opt, objectiveCallback, this);
        nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(constraintCount()),
                                         constraintCallback, this, tol.data());
        nlopt_set_maxeval(opt, options_.max_evaluations);
        nlopt_set_ftol_rel(opt, 1e-6);
        double f = 0.0;
        // A run that stops early leaves xf at its start or its best point; the checks decide.
        (void)nlopt_optimize(opt, xf.data(), &f);
        nlopt_destroy(opt);
        evaluateAt(xf.data(), false);
        const double v = violation();
        // A run counts if it ends feasible (or less infeasible) and no worse than its start.
        const bool counts = v <= kFeasible ? f_ <= f0 || v0 > kFeasible : v < v0;
        const bool better = v <= kFeasible ? keep_v > kFeasible || f_ < keep_f : v < keep_v;
        if (counts && better) keep = xf, keep_f = f_, keep_v = v;
        if (keep_v <= kRetryViolation && keep_f <= (1.0 - kRetryGain) * f_rr) break;
      }
      if (!keep.empty())
        for (size_t p = 0; p < free_.size(); ++p) x[static_cast<size_t>(free_[p])] = keep[p];
      if (last == S - 1) break;
    }
  return x;
}

}  // namespace armplan::detail
