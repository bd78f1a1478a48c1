#pragma once
/// \file
/// Generic fixed-step classical Runge–Kutta (thesis eqs. 2-27…2-32) over Eigen vectors.
/// Thread safety: the step writes only the scratch it is given: one scratch per thread.

#include <Eigen/Core>

#include "armplan/config.hpp"

namespace armplan {

/// Stage storage of one RK4 integrator; sized once, then every step is allocation-free.
template <class Vector = Eigen::VectorXd>
struct Rk4Scratch {
  Vector k1, k2, k3, k4, x;
  Rk4Scratch() = default;
  explicit Rk4Scratch(Eigen::Index n) { resize(n); }
  void resize(Eigen::Index n) {
    k1.setZero(n);
    k2.setZero(n);
    k3.setZero(n);
    k4.setZero(n);
    x.setZero(n);
  }
};

/// Advances x(t) to x(t + dt) with one classical RK4 step of ẋ = f(t, x).
/// `f(double t, const Vector& x, Vector& xdot)` must write all of `xdot`. The stages are
/// evaluated at t, t + dt/2, t + dt/2, t + dt, in that order.
template <class Vector, class F>
void rk4Step(F&& f, double t, double dt, Vector& x, Rk4Scratch<Vector>& s) {
  const double h2 = 0.5 * dt;
  f(t, x, s.k1);
  s.x = x + h2 * s.k1;
  f(t + h2, s.x, s.k2);
  s.x = x + h2 * s.k2;
  f(t + h2, s.x, s.k3);
  s.x = x + dt * s.k3;
  f(t + dt, s.x, s.k4);
  x += (dt / 6.0) * (s.k1 + 2.0 * s.k2 + 2.0 * s.k3 + s.k4);
}

}  // namespace armplan
