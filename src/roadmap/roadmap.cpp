#include "armplan/roadmap/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "armplan/error.hpp"

namespace armplan {

namespace {

size_t itemCount(RoadmapItem item, size_t nodes, size_t edges) {
  return item == RoadmapItem::Node ? nodes : item == RoadmapItem::Edge ? edges : edges / 2;
}

template <class T>
void resizeArray(std::vector<T>& a, size_t items, int width, const T& fill) {
  a.resize(items * static_cast<size_t>(width), fill);
}

void resizeArray(Eigen::MatrixXd& a, size_t items, int width, double fill) {
  const Eigen::Index old = a.rows() == width ? a.cols() : 0;
  a.conservativeResize(width, static_cast<Eigen::Index>(items));
  if (static_cast<Eigen::Index>(items) > old) a.rightCols(a.cols() - old).setConstant(fill);
}

void resizeArray(Eigen::Matrix3Xd& a, size_t items, int /*width*/, double fill) {
  const Eigen::Index old = a.cols();
  a.conservativeResize(3, static_cast<Eigen::Index>(items));
  if (static_cast<Eigen::Index>(items) > old) a.rightCols(a.cols() - old).setConstant(fill);
}

template <class T>
bool fits(const std::vector<T>& a, size_t items, int width) {
  return a.size() == items * static_cast<size_t>(width);
}

template <class M>
bool fits(const M& a, size_t items, int width) {
  return a.rows() == width && static_cast<size_t>(a.cols()) == items;
}

}  // namespace

void Roadmap::resize(int nodes, int edges) {
  if (nodes < 0 || edges < 0 || edges % 2 != 0)
    throw Error("Roadmap::resize: " + std::to_string(nodes) + " nodes and " +
                std::to_string(edges) + " edges (an even count) expected");
  if (dof < 1) throw Error("Roadmap::resize: dof must be set first");
  const auto N = static_cast<size_t>(nodes), E = static_cast<size_t>(edges);
  forEachRoadmapArray(*this, [&](auto& a, RoadmapItem item, int width, auto fill, const char*) {
    resizeArray(a, itemCount(item, N, E), width, fill);
  });
  const size_t old = reverse.size();
  reverse.resize(E);
  for (size_t e = std::min(old, E); e < E; ++e) reverse[e] = static_cast<EdgeId>(e ^ 1u);
}

void Roadmap::checkLayout(const std::string& where) const {
  auto bad = [&](const std::string& what) { throw Error(where + ": the roadmap's " + what); };
  if (dof < 1 || dof > 64) bad("dof is " + std::to_string(dof) + " (1 to 64 expected)");
  const auto N = static_cast<size_t>(graph.numNodes());
  const auto E = static_cast<size_t>(graph.numEdges());
  if (E % 2 != 0) bad("edge count " + std::to_string(E) + " is odd");
  forEachRoadmapArray(*this,
                      [&](const auto& a, RoadmapItem item, int width, auto, const char* name) {
                        const size_t want = itemCount(item, N, E);
                        if (!fits(a, want, width))
                          bad(std::string(name) + " has " + std::to_string(a.size()) +
                              " entries, " + std::to_string(want * static_cast<size_t>(width)) +
                              " expected (" + std::to_string(width) + " per " +
                              (item == RoadmapItem::Node   ? "node"
                               : item == RoadmapItem::Edge ? "edge"
                                                           : "connection") +
                              ")");
                      });
  if (reverse.size() != E)
    bad("reverse has " + std::to_string(reverse.size()) + " entries, " + std::to_string(E) +
        " expected");
  for (size_t e = 0; e < E; ++e) {
    const auto id = static_cast<EdgeId>(e);
    const auto r = static_cast<EdgeId>(e ^ 1u);
    if (reverse[e] != r || graph.source(id) != graph.target(r) ||
        graph.target(id) != graph.source(r) || graph.source(id) == graph.target(id))
      bad("edge " + std::to_string(e) + " and its reverse do not pair up");
  }
}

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
