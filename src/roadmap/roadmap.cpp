#include "armplan/roadmap/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace armplan {

double Roadmap::pathLength(const std::vector<NodeId>& path) const {
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i)
    len += (configs.col(path[i]) - configs.col(path[i - 1])).norm();
  return len;
}

bool Roadmap::linksMayTouch(EdgeId e, const Aabb& box) const {
  const auto i = static_cast<size_t>(e);
  if (!swept[i].overlaps(box)) return false;
  const size_t first = (i / 2) * static_cast<size_t>(dof);
  if (link_swept.size() < first + static_cast<size_t>(dof)) return true;
  for (size_t j = first; j < first + static_cast<size_t>(dof); ++j)
    if (link_swept[j].overlaps(box)) return true;
  return false;
}

EdgeId Roadmap::findEdge(NodeId u, NodeId v) const {
  for (const Arc& a : graph.successors(u))
    if (a.node == v) return a.edge;
  return -1;
}

double edgeCost(const Roadmap& r, EdgeId e, const CostWeights& w, double kappa) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto i = static_cast<size_t>(e);
  if (!r.collision_free[i] || !std::isfinite(r.hazard[i])) return inf;
  double energy_term = 0.0;
  if (r.has_energy && w.energy != 0.0) {
    const double E = r.energy[i];
    if (!std::isfinite(E)) return inf;
    const double rise = r.potential[static_cast<size_t>(r.graph.target(e))] -
                        r.potential[static_cast<size_t>(r.graph.source(e))];
    energy_term = w.energy * std::max(E, kappa * std::max(0.0, rise));
  }
  return (energy_term + w.length * r.length[i] + w.time * r.duration[i]) * r.hazard[i];
}

void computeCosts(Roadmap& r, const CostWeights& w, double kappa) {
  r.cost.resize(static_cast<size_t>(r.numEdges()));
  for (EdgeId e = 0; e < r.numEdges(); ++e)
    r.cost[static_cast<size_t>(e)] = edgeCost(r, e, w, kappa);
}

}  // namespace armplan
