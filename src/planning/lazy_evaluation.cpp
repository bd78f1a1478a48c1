// Lazy evaluation of a MotionPlanner (EnergyEvaluation::Lazy): the edges of a path found that
// carry nominal energies are simulated with RK4 and re-priced, and the search repairs the plan
// (LazySP's path evaluation). The simulations run in slices within a plan call's deadline and
// resume in the next call; nothing here allocates once reserveLazy has sized the buffers. A call
// without a deadline runs two simulations at a time when the planner has more than one thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <tbb/parallel_invoke.h>

#include "../util/parallel.hpp"
#include "armplan/planning/motion_planner.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void MotionPlanner::reserveLazy() {
  if (!sim_ || sim_->simulation().evaluation != EnergyEvaluation::Lazy) return;
  const int n = model_.dof();
  auto size = [n](EdgeResult& r) {
    for (Eigen::VectorXd* v : {&r.joint_energy, &r.copper_loss, &r.friction_loss,
                               &r.initial_current, &r.final_current, &r.final_q, &r.final_qd})
      v->setZero(n);
  };
  if (!lazy_ws_) {
    lazy_ws_ = std::make_unique<EdgeWorkspace>(*sim_);
    lazy_run_ = std::make_unique<EdgeRun>(*sim_, *lazy_ws_);
    size(lazy_result_);
  }
  if (!lazy_ws2_ && detail::arenaThreads(options_.roadmap.threads) > 1) {
    lazy_ws2_ = std::make_unique<EdgeWorkspace>(*sim_);
    lazy_run2_ = std::make_unique<EdgeRun>(*sim_, *lazy_ws2_);
    size(lazy_result2_);
  }
  // The longest edge any path can use: its run fits the workspace as it is.
  double longest = 0.0;
  for (EdgeId e = 0; e < roadmap_.numEdges(); ++e)
    if (!roadmap_.energy_simulated[static_cast<size_t>(e)])
      longest = std::max(longest, roadmap_.duration[static_cast<size_t>(e)]);
  lazy_run_->reserve(longest);
  if (lazy_run2_) lazy_run2_->reserve(longest);
  const auto nodes = static_cast<size_t>(roadmap_.numNodes());
  lazy_queue_.reserve(nodes);
  lazy_changes_.reserve(nodes);
}

bool MotionPlanner::queueNominalEdges(const std::vector<NodeId>& path) noexcept {
  const Roadmap& rm = roadmap_;
  lazy_queue_.clear();
  lazy_next_ = 0;
  for (size_t k = 1; k < path.size(); ++k) {
    const EdgeId e = rm.findEdge(path[k - 1], path[k]);
    const auto i = static_cast<size_t>(e);
    if (e >= 0 && !rm.energy_simulated[i] && rm.collision_free[i] &&
        lazy_queue_.size() < lazy_queue_.capacity())
      lazy_queue_.push_back(e);
  }
  return !lazy_queue_.empty();
}

bool MotionPlanner::evaluateQueued(const SearchBudget& budget) noexcept {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool timed = budget.deadline != Clock::time_point::max();
  bool sliced = false;  // at least one slice per call, so every call makes progress
  bool finished = true;
  while (lazy_next_ < lazy_queue_.size()) {
    if (!timed && evaluatePair()) continue;
    const EdgeId e = lazy_queue_[lazy_next_];
    const Roadmap& rm = roadmap_;
    if (!lazy_run_->active() && !lazy_run_->done()) {
      try {
        lazy_run_->start(rm.configs.col(rm.graph.source(e)), rm.configs.col(rm.graph.target(e)));
      } catch (...) {  // a reference the simulator refuses (more than 10^8 steps)
        lazy_result_.status = EdgeStatus::TooLong;
        lazy_result_.energy = kInf;
        storeLazyResult(e, lazy_result_);
        continue;
      }
    }
    bool out_of_time = false;
    while (!lazy_run_->done()) {
      if (sliced && timed && Clock::now() >= budget.deadline) {
        out_of_time = true;
        break;
      }
      const std::int64_t before = lazy_run_->work();
      (void)lazy_run_->advance(kLazySlice);
      pending_.lazy_work += lazy_run_->work() - before;
      sliced = true;
    }
    if (out_of_time) {
      finished = false;
      break;
    }
    lazy_run_->result(lazy_result_);
    lazy_run_->cancel();
    storeLazyResult(e, lazy_result_);
  }
  pending_.lazy_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  if (!finished) return false;
  repriceQueued();
  return true;
}

bool MotionPlanner::evaluatePair() noexcept {
  if (!lazy_run2_ || lazy_run_->active() || lazy_next_ + 1 >= lazy_queue_.size()) return false;
  const Roadmap& rm = roadmap_;
  const EdgeId a = lazy_queue_[lazy_next_], b = lazy_queue_[lazy_next_ + 1];
  try {
    lazy_run_->start(rm.configs.col(rm.graph.source(a)), rm.configs.col(rm.graph.target(a)));
    lazy_run2_->start(rm.configs.col(rm.graph.source(b)), rm.configs.col(rm.graph.target(b)));
  } catch (...) {  // the one-at-a-time path records the refusal
    lazy_run_->cancel();
    lazy_run2_->cancel();
    return false;
  }
  auto finish = [](EdgeRun& run) {
    while (!run.done()) (void)run.advance(kLazySlice);
  };
  detail::sharedArena(options_.roadmap.threads).execute([&] {
    tbb::parallel_invoke([&] { finish(*lazy_run_); }, [&] { finish(*lazy_run2_); });
  });
  pending_.lazy_work += lazy_run_->work() + lazy_run2_->work();
  lazy_run_->result(lazy_result_);
  lazy_run2_->result(lazy_result2_);
  lazy_run_->cancel();
  lazy_run2_->cancel();
  storeLazyResult(a, lazy_result_);
  storeLazyResult(b, lazy_result2_);
  return true;
}

void MotionPlanner::storeLazyResult(EdgeId e, const EdgeResult& r) noexcept {
  Roadmap& rm = roadmap_;
  const int n = rm.dof;
  const auto i = static_cast<size_t>(e);
  if (r.ok() && r.energy != 0.0)
    lazy_worst_ = std::max(lazy_worst_, std::abs(r.energy - rm.energy[i]) / std::abs(r.energy));
  // The bound is on the search costs (>= 0 with regeneration too): c_nominal <= (1 + b)·c.
  const double nominal_cost = edgeCost(rm, e, options_.costs, kappa_);
  rm.energy[i] = r.energy;
  rm.energy_status[i] = r.status;
  if (r.ok()) {
    rm.duration[i] = r.motion_duration;
    rm.settle[i] = std::max(0.0, r.duration - r.motion_duration);
  }
  for (int j = 0; j < n; ++j)
    rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)] =
        r.ok() ? r.joint_energy[j] : kInf;
  rm.energy_simulated[i] = 1;
  ++lazy_simulated_;
  const double cost = edgeCost(rm, e, options_.costs, kappa_);
  if (nominal_cost > cost)
    lazy_bound_ = std::max(lazy_bound_, cost > 0.0 ? nominal_cost / cost - 1.0 : kInf);
  ++lazy_next_;
}

void MotionPlanner::repriceQueued() noexcept {
  lazy_changes_.clear();
  for (size_t k = 0; k < lazy_next_ && k < lazy_queue_.size(); ++k) {
    const EdgeId e = lazy_queue_[k];
    const double c = edgeCost(roadmap_, e, options_.costs, kappa_);
    const double old = roadmap_.cost[static_cast<size_t>(e)];
    if (c == old || (std::isinf(c) && std::isinf(old))) continue;
    if (lazy_changes_.size() < lazy_changes_.capacity()) lazy_changes_.push_back({e, c});
  }
  applyCostChanges(lazy_changes_);
  lazy_queue_.clear();
  lazy_next_ = 0;
  if (lazy_run_) lazy_run_->cancel();
  if (lazy_run2_) lazy_run2_->cancel();
}

}  // namespace armplan
