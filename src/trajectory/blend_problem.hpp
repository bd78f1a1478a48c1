#pragma once
// Internal: the trajectory stage's nonlinear program. Through fixed waypoints w (dof × m), a C²
// piecewise quintic whose decision variables are each segment's duration (a factor of its
// rest-to-rest duration), each via waypoint's velocity (a fraction of the joint's limit) and
// each via's blend b: its acceleration is c + b·(m − c), c the central difference of its
// neighbours' velocities, m the mean of the accelerations there of the two cubic Hermite
// segments through it (positions and velocities at the via and its neighbours). Minimises the
// motors' electrical energy (8-node Gauss–Legendre panels, one per second of the segment's
// rest-to-rest duration, up to 8; the power clipped by the
// regeneration setting) + w_T·T under the kinematic, electrical, position, duration and no-stop
// constraints: with NLopt's SLSQP up to 100 variables and in windows, with solveNewton
// (newton_solver.hpp) on whole problems of 101-200 variables. The gradients are analytic: each
// segment's outputs are differentiated by its own parameters θ (duration, velocities and
// accelerations at both ends; the torques' Jacobians at the energy nodes by differences of the
// inverse dynamics, the friction's exactly), in parallel over the segments (each by itself, so the
// result does not depend on the threads), then chained to the variables. The Hessian model is per
// segment: the Gauss–Newton term of its copper losses, Jθᵀ·diag(2·R/(n·kt)²)·Jθ over its energy
// nodes, plus a symmetric rank-one secant correction from its successive gradients (what the
// torques' own curvature, the back-EMF terms and θ's curvature in the variables add), made positive
// semidefinite; the limits' smooth maxima add their positive semidefinite curvature
// ρ·(Σ w·∇g∇gᵀ − ∇c∇cᵀ) over their samples.
// A long route (over 200 variables) is optimised in overlapping windows of segments, swept
// twice, so that SLSQP's dense subproblem stays small.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "armplan/robot/dynamics.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/trajectory/smooth_trajectory.hpp"
#include "armplan/trajectory/trajectory_stage.hpp"
#include "newton_solver.hpp"

namespace armplan::detail {

/// The longest time any joint needs to stop from velocity v at its acceleration limit [s].
double stoppingTime(const RobotModel& model, const Eigen::VectorXd& v);

class BlendProblem final : public NewtonProblem {
 public:
  /// `time_cap` bounds the duration [s]; the start has velocity `v0` and acceleration `a0`
  /// (zero: rest), the end is at rest.
  BlendProblem(const EdgeSimulator& sim, const TrajectoryOptions& options,
               Eigen::MatrixXd waypoints, double time_cap, Eigen::VectorXd v0, Eigen::VectorXd a0);

  /// The optimiser's results (all variables) from start(), and for a small whole problem also
  /// from start() with every via's blend at 0 (each its run's last point if it stops early).
  [[nodiscard]] std::vector<std::vector<double>> optimise();
  /// The start: rest-to-rest durations, half the Catmull–Rom via velocities; and the bounds.
  /// All variables: segment k's duration factor at k, via k's velocity fraction of joint j at
  /// segments + (k − 1)·dof + j, via k's blend (from ½, in [0, 1]) at blendIndex(k).
  void start(std::vector<double>& x, std::vector<double>& lower, std::vector<double>& upper) const;

  /// Frees the durations of segments [first, last] and the velocities of the vias between them,
  /// the rest held at `x` (all variables): the window that objective() and constraints() see.
  /// Its objective is the energy of the segments its variables move, + w_T·T; its constraints
  /// are the duration's and those segments' (the two at the window's edges, which variables
  /// outside it move too, held to no worse than at x).
  void select(const std::vector<double>& x, int first, int last);
  /// The free variables' values in `x` (all variables).
  [[nodiscard]] std::vector<double> freeValues(const std::vector<double>& x) const;
  [[nodiscard]] int variables() const override { return static_cast<int>(free_.size()); }
  [[nodiscard]] int constraintCount() const override { return 1 + 5 * (hi_ - lo_ + 1); }
  // NewtonProblem: the window's scaled objective, constraints and derivatives at x (its free
  // values); the Hessian is the segments' models (Gauss–Newton copper losses + secant).
  void evaluate(const double* x, bool derivatives) override { evaluateAt(x, derivatives); }
  [[nodiscard]] double value() const override { return scale_ * f_; }
  [[nodiscard]] const double* constraintValues() const override { return c_.data(); }
  [[nodiscard]] const double* gradient() const override { return grad_.data(); }
  [[nodiscard]] const double* jacobian() const override { return jac_.data(); }
  [[nodiscard]] const Eigen::MatrixXd& hessian() const override { return hess_; }
  void addConstraintCurvature(const double* weights, Eigen::MatrixXd& H) const override;
  /// The trajectory of `x` with the via velocities × velocity_scale (a blend shrunk toward
  /// rest), stretched in time by time_scale (forced to 1 from a moving start).
  [[nodiscard]] SmoothTrajectory build(const std::vector<double>& x, double velocity_scale,
                                       double time_scale) const;
  [[nodiscard]] bool moving() const { return moving_; }
  /// Objective evaluations so far (each gradient counts as one).
  [[nodiscard]] int evaluations() const { return evaluations_; }

  /// What one segment contributes: its energy [J] and its worst limit ratios.
  struct Segment {
    double energy = 0.0;
    // Smooth maxima over the samples, at most ln(terms)/rho above the maxima:
    double vel = 0.0, acc = 0.0, elec = 0.0;  // |·| / limit
    double pos = -1.0;                        // excursion beyond the range / range
    double slowest = 0.0;  // smooth min ‖q̇‖ inside the no-stop window (inf: none) [rad/s]
    double peak = 0.0;     // max ‖q̇‖ [rad/s]
  };
  struct Knots {
    std::vector<double> h;      // segment durations [s]
    Eigen::MatrixXd v, a;       // velocity and acceleration at every waypoint
    std::vector<double> blend;  // per via: its acceleration's blend variable (viaAcceleration)
  };
  struct Scratch;
  /// One segment's outputs differentiated by its parameters θ = (h, v_k, a_k, v_{k+1},
  /// a_{k+1}) (1 + 4·dof columns); rows: energy, vel, acc, elec, pos, slowest, peak.
  using LocalGradient = Eigen::Matrix<double, 7, Eigen::Dynamic>;

  /// NLopt's SLSQP on the window from x (free values, kept in it) within the bounds.
  void slsqp(std::vector<double>& x, const std::vector<double>& lower,
             const std::vector<double>& upper);
  // The objective (scaled) and the constraints (<= 0) at x, with their gradients if `grad` is
  // given (the constraints' constraint-major).
  double objective(const double* x, double* grad);
  void constraints(double* c, const double* x, double* grad);

 private:
  [[nodiscard]] int segments() const { return static_cast<int>(w_.cols()) - 1; }
  /// All variables: the durations, the via velocities, the vias' blend variables.
  [[nodiscard]] int allVariables() const { return segments() + (segments() - 1) * (n_ + 1); }
  /// Via k's blend variable among all variables (1 <= k < segments()).
  [[nodiscard]] int blendIndex(int k) const { return segments() + (segments() - 1) * n_ + k - 1; }
  struct ViaAccelerations {
    double central;  // the velocities' central difference over the two segments
    double cubic;    // the mean of the two cubic Hermite segments' accelerations at the via
  };
  [[nodiscard]] ViaAccelerations viaAccelerations(const Knots& kn, int j, int k) const;
  void knots(const double* x, double velocity_scale, double time_scale, Knots& out) const;
  /// Joint j's acceleration at via k [rad/s² | m/s²]: central + b·(cubic − central) with b the
  /// via's blend variable in [0, 1] (viaAccelerations from kn.h and kn.v).
  [[nodiscard]] double viaAcceleration(const Knots& kn, int j, int k) const;
  /// Segment k's quintic coefficients into s.coef (six per joint); returns its duration [s].
  double coefficients(const Knots& kn, int k, Scratch& s) const;
  /// The share of negative power that counts: η with regeneration, else 0.
  [[nodiscard]] double regenerationFactor() const;
  void segment(const Knots& kn, int k, double t0, double lo, double hi, Scratch& s,
               Segment& out) const;
  /// Recomputes segments [lo_, hi_] into s.seg for the free values xf (s.x holds the rest),
  /// with the no-stop window [lo, hi] (that of the point when lo < 0); returns the duration.
  double windowPass(Scratch& s, const double* xf, double lo, double hi) const;
  /// The constraints (<= 0) from the segments' values and the duration T.
  void assemble(const std::vector<Segment>& seg, double T, double* c) const;
  /// The derivatives of segment(kn, k, ...)'s outputs `at` (LocalGradient).
  /// With `hess`, also the Gauss–Newton Hessian of the segment's copper losses by θ, and into
  /// curv[0..3] the positive semidefinite curvature of its vel, acc, elec and pos maxima.
  void segmentGradient(const Knots& kn, int k, double t0, double lo, double hi, const Segment& at,
                       Scratch& s, LocalGradient& g, Eigen::MatrixXd* hess,
                       Eigen::MatrixXd* curv) const;
  /// Adds d·∂θ_k/∂x to `out` (all variables) for the row `d` of segment k's local gradient
  /// (entries `stride` apart).
  void chain(const Knots& kn, int k, const double* d, int stride, double* out) const;
  void evaluateAt(const double* x, bool gradient);
  /// The largest constraint value at the last point evaluated (0 if all are met).
  [[nodiscard]] double violation() const;

  const EdgeSimulator& sim_;
  const TrajectoryOptions& options_;
  Eigen::MatrixXd w_;
  int n_;
  std::vector<double> h_rr_;  // rest-to-rest duration of each segment [s]
  std::vector<int> panels_;   // Gauss–Legendre panels of each segment's energy
  double time_cap_;
  Eigen::VectorXd v0_, a0_;
  bool moving_;
  double scale_ = 1.0;        // objective scale: 1 / |f(start)|
  double rho_ = 300.0;        // sharpness of the limits' smooth maxima
  double speed_scale_ = 0.0;  // ‖joint velocity limits‖ [rad/s]
  int evaluations_ = 0;
  // The window: all variables at its start, the free ones, the segments they move.
  std::vector<double> full_;
  std::vector<int> free_;
  int lo_ = 0, hi_ = -1;
  std::vector<Segment> base_;  // every segment at full_
  std::vector<double> allow_;  // what each constraint may be above 0 (the edge segments' start)
  // The last point evaluated (the solver asks for the objective and the constraints at one x).
  std::vector<double> x_;
  double f_ = 0.0, T_ = 0.0;
  std::vector<double> c_, grad_, jac_;  // jac_: constraint-major, constraintCount × variables
  std::vector<Segment> seg_;
  Knots knots_;                                             // at x_
  std::vector<LocalGradient> local_;                        // every segment's, at x_
  std::vector<Eigen::MatrixXd> local_hess_;                 // every segment's Hessian by θ, at x_
  std::vector<std::array<Eigen::MatrixXd, 4>> local_curv_;  // its limits' curvature by θ
  Eigen::MatrixXd hess_;                                    // the objective's, free × free, at x_
  struct Element {  // a segment's energy as a function of its variables: the secant's memory
    Eigen::VectorXd x, g;
    Eigen::MatrixXd C;
    std::vector<int> at;  // the free positions of its variables
    Eigen::MatrixXd P;    // ∂θ/∂(its variables)
  };
  std::vector<Element> elements_;
  bool has_gradient_ = false;
  bool curvature_ = true;  // the Hessian models too (the Newton solver's, not SLSQP's)
};

}  // namespace armplan::detail
