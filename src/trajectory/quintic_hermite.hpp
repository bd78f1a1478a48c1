#pragma once
// Internal: the quintic in s ∈ [0, 1] with given position, velocity and acceleration at both
// ends of a segment of duration h, and its derivatives; shared by SmoothTrajectory and the
// trajectory stage's optimiser.

namespace armplan::detail {

/// c[0..5] of p(s) = Σ c_m s^m with p, dp/dt, d²p/dt² equal to (p0, v0, a0) at s = 0 and
/// (p1, v1, a1) at s = 1, t = s·h.
inline void quinticHermite(double p0, double v0, double a0, double p1, double v1, double a1,
                           double h, double* c) {
  v0 *= h, v1 *= h, a0 *= h * h, a1 *= h * h;
  const double d = p1 - p0;
  c[0] = p0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = 10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
  c[4] = -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
  c[5] = 6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
}

/// q, q̇, q̈ at s of the quintic c on a segment of duration h.
inline void quinticAt(const double* c, double s, double h, double& q, double& qd, double& qdd) {
  q = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
  qd = (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) / h;
  qdd = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) / (h * h);
}

}  // namespace armplan::detail
