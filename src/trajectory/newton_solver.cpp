// The augmented-Lagrangian Newton solver (newton_solver.hpp).
#include "newton_solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace armplan::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kArmijo = 1e-4;
constexpr int kBacktracks = 3;  // halvings of a step before more damping
constexpr int kInner = 25;      // Newton steps per subproblem
constexpr int kOuter = 30;      // multiplier updates
constexpr double kMu0 = 10.0;   // the initial penalty
constexpr double kMuGrowth = 10.0;
constexpr double kMuMax = 1e8;
constexpr double kDampStart = 1e-6, kDampMin = 1e-10, kDampMax = 1e8;
constexpr double kDampOuter = 1e-2;  // the most damping a new subproblem starts with
constexpr int kStalled = 5;          // infeasible multiplier updates without 10 % less violation

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

NewtonResult solveNewton(NewtonProblem& p, const std::vector<double>& x0,
                         const std::vector<double>& lower, const std::vector<double>& upper,
                         const NewtonOptions& o) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const int N = p.variables(), M = p.constraintCount();
  const Eigen::Map<const VectorXd> lo(lower.data(), N), hi(upper.data(), N);
  VectorXd x = Eigen::Map<const VectorXd>(x0.data(), N).cwiseMax(lo).cwiseMin(hi);
  VectorXd lambda = VectorXd::Zero(M), w = VectorXd::Zero(M), c(M), ct(M);
  VectorXd g(N), d(N), xt(N), gx(N), gf, df;
  MatrixXd H(N, N), Hf, A, Hx(N, N);
  RowMajor Jx(M, N);
  std::vector<int> free;
  NewtonResult best;
  best.value = kInf, best.violation = kInf;
  int evaluations = 0;
  double mu = kMu0, f = 0.0;
  auto violation = [&](const VectorXd& cv) { return std::max(0.0, cv.maxCoeff()); };
  // The augmented Lagrangian of the value fv and the constraints cv.
  auto merit = [&](double fv, const VectorXd& cv) {
    double L = fv;
    for (int i = 0; i < M; ++i) {
      const double s = std::max(0.0, lambda[i] + mu * cv[i]);
      L += (s * s - lambda[i] * lambda[i]) / (2.0 * mu);
    }
    return L;
  };
  auto consider = [&](const VectorXd& at, double fv, const VectorXd& cv) {
    const double v = violation(cv);
    const bool met = v <= o.feasibility;
    if (met ? best.violation > o.feasibility || fv < best.value : v < best.violation) {
      best.x.assign(at.data(), at.data() + N);
      best.value = fv, best.violation = v;
    }
  };
  // The derivatives at x, kept: the problem's last point moves with the line search.
  auto derivatives = [&] {
    p.evaluate(x.data(), true);
    ++evaluations;
    gx = Eigen::Map<const VectorXd>(p.gradient(), N);
    Jx = Eigen::Map<const RowMajor>(p.jacobian(), M, N);
    Hx = p.hessian();
  };
  p.evaluate(x.data(), false);
  ++evaluations;
  f = p.value();
  c = Eigen::Map<const VectorXd>(p.constraintValues(), M);
  consider(x, f, c);
  derivatives();
  double damping = kDampStart, last_violation = violation(c), least_violation = kInf;
  int stalled = 0;
  double radius = o.max_step;  // the longest step now: shrinks with each failed search
  for (int outer = 0; outer < kOuter && evaluations < o.max_evaluations; ++outer) {
    const double f_outer = f;
    double L = merit(f, c);
    bool moved = false;
    for (int inner = 0; inner < kInner && evaluations < o.max_evaluations; ++inner) {
      // The augmented Lagrangian's gradient and Hessian model at x: the objective's, the
      // constraints' curvature weighted by their multipliers, and the penalty's Gauss–Newton
      // term for the active and the nearly active constraints (a step can activate those).
      g = gx;
      H = Hx;
      for (int i = 0; i < M; ++i) {
        w[i] = std::max(0.0, lambda[i] + mu * c[i]);
        if (w[i] <= 0.0 && c[i] <= -o.near_active) continue;
        g += w[i] * Jx.row(i).transpose();
        H.selfadjointView<Eigen::Lower>().rankUpdate(Jx.row(i).transpose(), mu);
      }
      p.addConstraintCurvature(w.data(), H);
      // The free variables: those not at a bound that the gradient pushes past.
      free.clear();
      for (int j = 0; j < N; ++j)
        if (!((x[j] <= lo[j] && g[j] > 0.0) || (x[j] >= hi[j] && g[j] < 0.0))) free.push_back(j);
      const int F = static_cast<int>(free.size());
      if (F == 0) break;
      gf.resize(F);
      Hf.resize(F, F);
      for (int a = 0; a < F; ++a) {
        const int ia = free[static_cast<size_t>(a)];
        gf[a] = g[ia];
        for (int b = 0; b <= a; ++b) Hf(a, b) = H(ia, free[static_cast<size_t>(b)]);
      }
      if (gf.lpNorm<Eigen::Infinity>() <= 1e-12) break;
      bool accepted = false;
      double Lt = L, ft = f, alpha = 1.0;
      while (!accepted && damping <= kDampMax && evaluations < o.max_evaluations) {
        A = Hf;
        for (int a = 0; a < F; ++a) A(a, a) += damping * (std::abs(Hf(a, a)) + 1e-8);
        const Eigen::LLT<MatrixXd, Eigen::Lower> llt(A);
        if (llt.info() != Eigen::Success) {
          damping *= 4.0;
          continue;
        }
        df = -llt.solve(gf);
        d.setZero();
        for (int a = 0; a < F; ++a) d[free[static_cast<size_t>(a)]] = df[a];
        const double len = d.lpNorm<Eigen::Infinity>();
        if (len > radius) d *= radius / len;
        alpha = 1.0;
        for (int b = 0; b < kBacktracks && evaluations < o.max_evaluations; ++b, alpha *= 0.5) {
          xt = (x + alpha * d).cwiseMax(lo).cwiseMin(hi);
          p.evaluate(xt.data(), false);
          ++evaluations;
          ft = p.value();
          ct = Eigen::Map<const VectorXd>(p.constraintValues(), M);
          Lt = merit(ft, ct);
          if (std::isfinite(Lt) && Lt <= L + kArmijo * g.dot(xt - x)) {
            accepted = true;
            break;
          }
        }
        if (!accepted) {  // more damping, and a radius below the shortest step tried
          damping *= 4.0;
          radius = 0.5 * alpha * d.lpNorm<Eigen::Infinity>();
          if (radius < 1e-14) break;
        }
      }
      if (!accepted) break;
      const double decrease = L - Lt;
      x = xt, f = ft, c = ct, L = Lt;
      consider(x, f, c);
      moved = true;
      // Less damping after a full step, more after a shortened one.
      damping = alpha == 1.0 ? std::max(damping * 0.3, kDampMin) : damping * 2.0;
      if (alpha == 1.0) radius = std::min(2.0 * radius, o.max_step);
      derivatives();
      if (decrease <= o.ftol * std::max(1.0, std::abs(L))) break;
    }
    damping = std::min(damping, kDampOuter);
    radius = o.max_step;
    const double v = violation(c);
    for (int i = 0; i < M; ++i) lambda[i] = std::max(0.0, lambda[i] + mu * c[i]);
    // Feasible and settled (or no step lowers the Lagrangian); an infeasible point goes on
    // with the new multipliers until it stalls.
    if (v <= o.feasibility && outer > 0 &&
        (!moved || std::abs(f - f_outer) <= o.otol * std::max(1.0, std::abs(f))))
      break;
    if (v > o.feasibility && v > 0.25 * last_violation) mu = std::min(mu * kMuGrowth, kMuMax);
    last_violation = v;
    // Infeasible and no longer getting less so: a point the constraints cannot leave.
    if (v > o.feasibility) {
      stalled = v < 0.9 * least_violation ? 0 : stalled + 1;
      least_violation = std::min(least_violation, v);
      if (stalled >= kStalled) break;
    }
  }
  best.evaluations = evaluations;
  return best;
}

}  // namespace armplan::detail
