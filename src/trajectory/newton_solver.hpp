#pragma once
// Internal: a solver for min f(x) s.t. c(x) <= 0, lower <= x <= upper, where the problem gives
// a positive semidefinite model of f's Hessian and of its constraints' curvature. The general
// constraints enter a Powell–Hestenes–Rockafellar augmented Lagrangian; each of its subproblems
// is minimised by Newton steps on the free variables (those at a bound that the gradient pushes
// past are held), with Levenberg damping, a bound on each step's length and an Armijo search
// along the projected path. Dense linear algebra: the problems it serves have at most a few
// hundred variables.

#include <Eigen/Core>
#include <vector>

namespace armplan::detail {

/// What the solver asks of a problem. evaluate() may be called again at the point it was last
/// called at, with derivatives: the problem caches what it can.
class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  [[nodiscard]] virtual int variables() const = 0;
  [[nodiscard]] virtual int constraintCount() const = 0;
  /// Evaluates the objective and the constraints at x, with `derivatives` also the gradient,
  /// the constraints' Jacobian and the Hessian approximation.
  virtual void evaluate(const double* x, bool derivatives) = 0;
  [[nodiscard]] virtual double value() const = 0;
  [[nodiscard]] virtual const double* constraintValues() const = 0;
  [[nodiscard]] virtual const double* gradient() const = 0;
  /// Constraint-major: constraintCount() × variables().
  [[nodiscard]] virtual const double* jacobian() const = 0;
  [[nodiscard]] virtual const Eigen::MatrixXd& hessian() const = 0;
  /// Adds Σ weights_i·(a positive semidefinite model of ∇²c_i) at the point of the last
  /// derivatives to the lower triangle of H.
  virtual void addConstraintCurvature(const double* /*weights*/, Eigen::MatrixXd& /*H*/) const {}
};

struct NewtonOptions {
  double feasibility = 1e-4;   ///< a constraint at most this above 0 counts as met
  double ftol = 1e-6;          ///< relative decrease below which a subproblem counts as solved
  double otol = 1e-4;          ///< relative change of f over a multiplier update that ends a
                               ///< feasible solve
  int max_evaluations = 3000;  ///< values and derivatives, each counting one
  double max_step = 0.1;       ///< the longest step, max |Δx_j| (the variables are O(1))
  double near_active = 0.01;   ///< a constraint above −this enters the penalty's curvature
};

struct NewtonResult {
  std::vector<double> x;   ///< the lowest feasible point found, else the least infeasible
  double value = 0.0;      ///< f there
  double violation = 0.0;  ///< max(0, max c) there
  int evaluations = 0;
};

/// Minimises from `x` (clamped into the bounds).
NewtonResult solveNewton(NewtonProblem& problem, const std::vector<double>& x,
                         const std::vector<double>& lower, const std::vector<double>& upper,
                         const NewtonOptions& options);

}  // namespace armplan::detail
