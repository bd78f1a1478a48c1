// The trajectory stage's Newton solver against exact optima: seeded random convex quadratic
// programs (the oracle enumerates every active set and keeps the KKT point), and a nonlinear
// constraint whose curvature the problem models.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "../src/trajectory/newton_solver.hpp"

using namespace armplan::detail;

namespace {

/// min ½xᵀQx + cᵀx s.t. A·x <= b (the bounds are the solver's).
class Qp final : public NewtonProblem {
 public:
  Qp(Eigen::MatrixXd Q, Eigen::VectorXd c, Eigen::MatrixXd A, Eigen::VectorXd b)
      : Q_(std::move(Q)), c_(std::move(c)), A_(std::move(A)), b_(std::move(b)) {}
  int variables() const override { return static_cast<int>(c_.size()); }
  int constraintCount() const override { return static_cast<int>(b_.size()); }
  void evaluate(const double* x, bool derivatives) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, variables());
    f_ = 0.5 * v.dot(Q_ * v) + c_.dot(v);
    g_ = A_ * v - b_;
    if (derivatives) {
      grad_ = Q_ * v + c_;
      jac_ = A_;  // row-major copy below
      J_.resize(static_cast<size_t>(A_.size()));
      for (Eigen::Index i = 0; i < A_.rows(); ++i)
        for (Eigen::Index j = 0; j < A_.cols(); ++j)
          J_[static_cast<size_t>(i * A_.cols() + j)] = A_(i, j);
    }
  }
  double value() const override { return f_; }
  const double* constraintValues() const override { return g_.data(); }
  const double* gradient() const override { return grad_.data(); }
  const double* jacobian() const override { return J_.data(); }
  const Eigen::MatrixXd& hessian() const override { return Q_; }

 private:
  Eigen::MatrixXd Q_;
  Eigen::VectorXd c_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_, g_, grad_;
  Eigen::MatrixXd jac_;
  std::vector<double> J_;
  double f_ = 0.0;
};

/// The exact optimum of a strictly convex QP with A·x <= b and lo <= x <= hi: the KKT point
/// among all active sets (feasible, multipliers >= 0).
Eigen::VectorXd exactQp(const Eigen::MatrixXd& Q, const Eigen::VectorXd& c,
                        const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                        const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(c.size()), m = static_cast<int>(b.size());
  // Every constraint as a row g·x <= h: the general ones, then x <= hi, then −x <= −lo.
  Eigen::MatrixXd G(m + 2 * n, n);
  Eigen::VectorXd h(m + 2 * n);
  G << A, Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
  h << b, hi, -lo;
  const int R = static_cast<int>(h.size());
  Eigen::VectorXd best;
  double best_f = std::numeric_limits<double>::infinity();
  for (int set = 0; set < (1 << R); ++set) {
    std::vector<int> act;
    for (int r = 0; r < R; ++r)
      if (set & (1 << r)) act.push_back(r);
    if (static_cast<int>(act.size()) > n) continue;
    const int k = static_cast<int>(act.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs(n + k);
    K.topLeftCorner(n, n) = Q;
    rhs.head(n) = -c;
    for (int a = 0; a < k; ++a) {
      K.block(0, n + a, n, 1) = G.row(act[static_cast<size_t>(a)]).transpose();
      K.block(n + a, 0, 1, n) = G.row(act[static_cast<size_t>(a)]);
      rhs[n + a] = h[act[static_cast<size_t>(a)]];
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + k) continue;
    const Eigen::VectorXd z = lu.solve(rhs);
    const Eigen::VectorXd x = z.head(n);
    if ((G * x - h).maxCoeff() > 1e-9 || (k > 0 && z.tail(k).minCoeff() < -1e-9)) continue;
    const double f = 0.5 * x.dot(Q * x) + c.dot(x);
    if (f < best_f) best_f = f, best = x;
  }
  return best;
}

/// min x + y s.t. x² + y² <= 1, x >= −0.5: the optimum (−0.5, −√0.75).
class Disc final : public NewtonProblem {
 public:
  int variables() const override { return 2; }
  int constraintCount() const override { return 1; }
  void evaluate(const double* x, bool) override {
    f_ = x[0] + x[1];
    c_ = x[0] * x[0] + x[1] * x[1] - 1.0;
    grad_[0] = grad_[1] = 1.0;
    jac_[0] = 2.0 * x[0], jac_[1] = 2.0 * x[1];
  }
  double value() const override { return f_; }
  const double* constraintValues() const override { return &c_; }
  const double* gradient() const override { return grad_; }
  const double* jacobian() const override { return jac_; }
  const Eigen::MatrixXd& hessian() const override { return zero_; }
  void addConstraintCurvature(const double* w, Eigen::MatrixXd& H) const override {
    H(0, 0) += 2.0 * w[0];
    H(1, 1) += 2.0 * w[0];
  }

 private:
  double f_ = 0.0, c_ = 0.0, grad_[2] = {}, jac_[2] = {};
  Eigen::MatrixXd zero_ = Eigen::MatrixXd::Zero(2, 2);
};

}  // namespace

TEST(NewtonSolver, RandomConvexQuadraticProgramsReachTheirExactOptima) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int active = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 3, m = 1 + trial % 3;
    Eigen::MatrixXd B(n, n), A(m, n);
    Eigen::VectorXd c(n), b(m), lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) B(i, j) = u(rng);
      c[i] = 2.0 * u(rng);
      lo[i] = -1.0 - 0.5 * std::abs(u(rng));
      hi[i] = 1.0 + 0.5 * std::abs(u(rng));
    }
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = u(rng);
      b[i] = 0.3 * std::abs(u(rng));
    }
    const Eigen::MatrixXd Q = B * B.transpose() + 0.2 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd exact = exactQp(Q, c, A, b, lo, hi);
    ASSERT_EQ(exact.size(), n) << "trial " << trial;  // x = 0 is feasible: b >= 0
    Qp qp(Q, c, A, b);
    NewtonOptions o;
    o.feasibility = 1e-9;
    o.ftol = 1e-14;
    o.otol = 1e-14;
    o.otol = 1e-14;
    o.max_step = 10.0;
    std::vector<double> x0(static_cast<size_t>(n), 0.0), l(lo.data(), lo.data() + n),
        h(hi.data(), hi.data() + n);
    const NewtonResult r = solveNewton(qp, x0, l, h, o);
    const Eigen::Map<const Eigen::VectorXd> x(r.x.data(), n);
    EXPECT_LE(r.violation, 1e-9) << "trial " << trial;
    EXPECT_LE((x - exact).lpNorm<Eigen::Infinity>(), 1e-5)
        << "trial " << trial << ": " << x.transpose() << " vs " << exact.transpose();
    active += (A * exact - b).maxCoeff() > -1e-9;
  }
  EXPECT_GT(active, 20);  // the general constraints bind on many of them
}

TEST(NewtonSolver, ANonlinearConstraintWithItsCurvature) {
  Disc p;
  NewtonOptions o;
  o.feasibility = 1e-9;
  o.ftol = 1e-14;
  o.otol = 1e-14;
  const NewtonResult r = solveNewton(p, {0.3, 0.2}, {-0.5, -2.0}, {2.0, 2.0}, o);
  EXPECT_LE(r.violation, 1e-9);
  EXPECT_NEAR(r.x[0], -0.5, 1e-6);
  EXPECT_NEAR(r.x[1], -std::sqrt(0.75), 1e-6);
}
