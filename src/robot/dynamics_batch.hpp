#pragma once
// Inverse dynamics at kLanes states at once: the RNEA of dynamics.cpp with every quantity held
// as kLanes lanes (structure of arrays), so that each step of the recursion is one loop over the
// lanes that the compiler vectorises, and the joint loop's bookkeeping, the sines and cosines and
// the model's constants are shared by all lanes. The nominal energy evaluator's quadrature
// nodes are its lanes.
#include <vector>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/model.hpp"

namespace armplan::detail {

/// States per batch (the nominal evaluator's Gauss–Legendre nodes per panel).
inline constexpr int kLanes = 16;

/// Scratch of batchInverseDynamics for one model, carved from caller-owned storage (grown on
/// first use, so a reused storage makes every call allocation-free): frames, link velocities
/// and accelerations, lane-minor. One per thread.
struct DynamicsBatch {
  DynamicsBatch(std::vector<double>& storage, int dof);
  int n = 0;
  double* R;           ///< frame k's rotation, entry e (column-major): (9k + e)·kLanes
  double* o;           ///< frame k's origin, axis c: (3k + c)·kLanes
  double* com;         ///< link i's centre of mass, axis c: (3i + c)·kLanes
  double *w, *dw, *a;  ///< link i's ω, ω̇ and origin acceleration: (3i + c)·kLanes
};

/// τ [N·m|N] at kLanes states (q, q̇, q̈ joint-major: joint j of lane l at j·kLanes + l, tau
/// likewise), with `terms` as inverseDynamics. Equal to inverseDynamics lane by lane to
/// rounding (the same recursion and the same sine and cosine).
void batchInverseDynamics(const RobotModel& model, DynamicsBatch& ws, const double* q,
                          const double* qd, const double* qdd, double* tau,
                          const DynamicsTerms& terms);

}  // namespace armplan::detail
