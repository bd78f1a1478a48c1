// Lazy evaluation of a MotionPlanner (EnergyEvaluation::Lazy): the edges of a path found that
// carry nominal energies are simulated with RK4 and re-priced, and the search repairs the plan
// (LazySP's path evaluation).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "armplan/planning/motion_planner.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

bool MotionPlanner::simulatePathEdges(const std::vector<NodeId>& path) {
  std::vector<EdgeId> edges;
  Roadmap& rm = roadmap_;
  const int n = rm.dof;
  for (size_t k = 1; k < path.size(); ++k) {
    const EdgeId e = rm.findEdge(path[k - 1], path[k]);
    const auto i = static_cast<size_t>(e);
    if (e < 0 || rm.energy_simulated[i] || !rm.collision_free[i]) continue;
    if (!lazy_ws_) lazy_ws_ = std::make_unique<EdgeWorkspace>(*sim_);
    const EdgeResult r =
        sim_->simulate(*lazy_ws_, rm.configs.col(path[k - 1]), rm.configs.col(path[k]));
    if (r.ok() && r.energy != 0.0)
      lazy_worst_ = std::max(lazy_worst_, std::abs(r.energy - rm.energy[i]) / std::abs(r.energy));
    const double nominal_cost = rm.cost[i];
    rm.energy[i] = r.energy;
    rm.energy_status[i] = r.status;
    rm.duration[i] = r.motion_duration;
    rm.settle[i] = std::max(0.0, r.duration - r.motion_duration);
    for (int j = 0; j < n; ++j)
      rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)] =
          r.ok() ? r.joint_energy[j] : kInf;
    rm.energy_simulated[i] = 1;
    edges.push_back(e);
    ++lazy_simulated_;
    // The bound is on the search costs (>= 0 with regeneration too): c_nominal <= (1 + b)·c.
    const double cost = edgeCost(rm, e, options_.costs, kappa_);
    if (nominal_cost > cost)
      lazy_bound_ = std::max(lazy_bound_, cost > 0.0 ? nominal_cost / cost - 1.0 : kInf);
  }
  if (edges.empty()) return false;
  WorldUpdate ignored;
  reprice(edges, ignored);
  return true;
}

}  // namespace armplan
