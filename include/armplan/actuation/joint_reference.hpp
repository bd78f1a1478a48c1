#pragma once
/// \file
/// A joint-space reference q(t) over [0, duration]: what the controller tracks, what the RK4
/// simulation and the nominal energy integrate over (a roadmap edge's quintic, or a smooth
/// trajectory through many waypoints).
/// Thread safety: implementations are immutable once built; evaluate from many threads.

#include <Eigen/Core>
#include <span>

#include "armplan/config.hpp"

namespace armplan {

class ARMPLAN_API JointReference {
 public:
  virtual ~JointReference() = default;
  [[nodiscard]] virtual int dof() const = 0;
  /// [s], > 0.
  [[nodiscard]] virtual double duration() const = 0;
  /// Position [rad|m], velocity and acceleration at t [s]; outside [0, duration] the reference
  /// holds its end (zero velocity and acceleration). Allocates nothing.
  virtual void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                        Eigen::Ref<Eigen::VectorXd> qdd) const = 0;
  /// Velocity and acceleration of joint j alone at t (as evaluate).
  virtual void evaluateJoint(int j, double t, double& qd, double& qdd) const = 0;
  /// The same at `count` times t[k] within one smooth piece (between two breakpoints), into
  /// qd[k] and qdd[k]. The default calls evaluateJoint per time.
  virtual void evaluateJointBatch(int j, const double* t, int count, double* qd,
                                  double* qdd) const {
    for (int k = 0; k < count; ++k) evaluateJoint(j, t[k], qd[k], qdd[k]);
  }
  /// Times in (0, duration), ascending, where derivatives above the second may jump (the joins
  /// of pieces): quadratures split there. None for a single smooth piece.
  [[nodiscard]] virtual std::span<const double> breakpoints() const { return {}; }
};

}  // namespace armplan
