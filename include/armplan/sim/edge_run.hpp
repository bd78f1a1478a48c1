#pragma once
/// \file
/// One edge simulation run in slices, for a caller with a deadline (a control loop's cycle):
/// the same RK4 closed loop as EdgeSimulator::simulate, bit for bit, advanced a bounded amount
/// of work at a time.
///
/// Thread safety: an EdgeRun is not thread-safe; its workspace belongs to it while a run is
/// active. Runs on different workspaces may proceed concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "armplan/config.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

class ARMPLAN_API EdgeRun {
 public:
  /// A run of `sim` in `ws` (a workspace of `sim`); both must outlive the EdgeRun.
  EdgeRun(const EdgeSimulator& sim, EdgeWorkspace& ws);
  ~EdgeRun();
  EdgeRun(const EdgeRun&) = delete;
  EdgeRun& operator=(const EdgeRun&) = delete;

  /// Starts the rest-to-rest edge q0 → q1 (the quintic reference simulate(ws, q0, q1) tracks),
  /// replacing any run in progress. Throws armplan::Error where simulate() would.
  void start(const Eigen::Ref<const Eigen::VectorXd>& q0,
             const Eigen::Ref<const Eigen::VectorXd>& q1);
  /// Does at most `units` more work (one unit: one reference sample with its inverse
  /// dynamics, 8 samples of the feedforward voltage, the gains, or one RK4 step); true when
  /// the run has finished. Allocation-free once the workspace holds the edge's length (see
  /// reserve) and never throws.
  bool advance(std::int64_t units) noexcept;
  /// Started and not finished.
  [[nodiscard]] bool active() const noexcept;
  /// Finished: result() is ready.
  [[nodiscard]] bool done() const noexcept;
  /// The finished run's result, equal to simulate()'s. `out`'s vectors are resized to the dof
  /// (allocation-free when they have that size already).
  void result(EdgeResult& out) const;
  /// Drops the run in progress.
  void cancel() noexcept;
  /// Grows the workspace for references up to `duration` [s] long, so that runs and
  /// simulations of edges no longer than that allocate nothing.
  void reserve(double duration);
  /// Work units done since start() (for budgets and statistics).
  [[nodiscard]] std::int64_t work() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armplan
