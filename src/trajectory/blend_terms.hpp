#pragma once
// Internal: what the blend problem's values (blend_problem.cpp) and their gradients
// (blend_gradient.cpp) share: the sampling, the smooth maxima, the limit ratios, the scratch.

#include <cmath>
#include <limits>
#include <vector>

#include "../robot/dynamics_batch.hpp"
#include "armplan/robot/model.hpp"
#include "blend_problem.hpp"
#include "quintic_hermite.hpp"

namespace armplan::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kEnergyNodes = 8;        // Gauss–Legendre nodes of the energy per panel
constexpr int kKinematicSamples = 16;  // uniform limit samples per segment besides the nodes
// The smooth maxima's sharpness (values are limit ratios). The no-stop speed's smooth minimum
// is always this sharp.
constexpr double kRhoSharp = 300.0;
constexpr double kStepQ = 1e-7;   // difference steps of the torques' Jacobians [rad|m]
constexpr double kStepQd = 1e-6;  // [rad/s|m/s] (exact up to it: quadratic in q̇)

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

/// A joint's limit ratios at a sample: |q̇|/v_max, |q̈|/a_max and the position's excursion
/// beyond its range over the range (negative inside), `above` when it is the upper limit's.
struct JointRatios {
  double vel = 0.0, acc = 0.0, pos = 0.0, range = 1.0;
  bool above = false;
};

inline JointRatios jointRatios(const JointLimits& l, double q, double qd, double qdd) {
  JointRatios r;
  r.vel = std::abs(qd) / l.velocity;
  r.acc = std::abs(qdd) / l.acceleration;
  r.range = std::max(l.upper - l.lower, 1e-9);
  const double above = q - l.upper, below = l.lower - q;
  r.above = above >= below;
  r.pos = std::max(above, below) / r.range;
  return r;
}

/// Where energy node `i` of a segment with `panels` Gauss–Legendre panels lies, in [0, 1].
inline double energyNode(int i, int panels, const Rule<kEnergyNodes>& gl) {
  const int panel = i / kEnergyNodes, g = i % kEnergyNodes;
  return (panel + 0.5 * (1.0 + gl.x[static_cast<size_t>(g)])) / panels;
}

struct BlendProblem::Scratch {
  Scratch(const Scratch&) = delete;  // `batch` points into `batch_storage`
  Scratch& operator=(const Scratch&) = delete;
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
        peak(1 + 4 * p.n_),
        Jt(p.n_, 1 + 4 * p.n_),
        wJt(p.n_, 1 + 4 * p.n_),
        dg(1 + 4 * p.n_),
        batch(batch_storage, p.n_),
        bq(static_cast<size_t>(p.n_ * kLanes)),
        bqd(bq.size()),
        bqdd(bq.size()),
        btau(bq.size()) {}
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
  Eigen::MatrixXd Jt, wJt;  // ∂τ/∂θ at a node, and its rows weighted for the Hessian
  Eigen::VectorXd dg;       // ∂g/∂θ of one term of the electrical maximum
  // The torques' difference states at a node as one batch (joint-major lanes).
  std::vector<double> batch_storage;
  DynamicsBatch batch;
  std::vector<double> bq, bqd, bqdd, btau;
  Knots knots;
  std::vector<Segment> seg;
  std::vector<double> x, c;
};

}  // namespace armplan::detail
