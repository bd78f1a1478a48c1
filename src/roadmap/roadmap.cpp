// The roadmap's arrays (sizing, layout check, copies between roadmaps) and its edge costs.
#include "armplan/roadmap/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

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

namespace {

template <class T>
void copyEntries(const std::vector<T>& src, std::vector<T>& dst, size_t from, size_t to,
                 size_t count) {
  std::copy(src.begin() + static_cast<std::ptrdiff_t>(from),
            src.begin() + static_cast<std::ptrdiff_t>(from + count),
            dst.begin() + static_cast<std::ptrdiff_t>(to));
}

template <class M>
void copyEntries(const M& src, M& dst, size_t from, size_t to, size_t count) {
  // Matrices: one column per item; `from`, `to` and `count` are in entries.
  const auto rows = static_cast<size_t>(src.rows());
  dst.middleCols(static_cast<Eigen::Index>(to / rows), static_cast<Eigen::Index>(count / rows)) =
      src.middleCols(static_cast<Eigen::Index>(from / rows),
                     static_cast<Eigen::Index>(count / rows));
}

}  // namespace

void copyRoadmapItems(const Roadmap& from, Roadmap& to, NodeId from_node, NodeId to_node, int nodes,
                      EdgeId from_edge, EdgeId to_edge, int edges) {
  if (from.dof != to.dof) throw Error("copyRoadmapItems: the roadmaps' dof differ");
  if (from_edge % 2 != 0 || to_edge % 2 != 0 || edges % 2 != 0)
    throw Error("copyRoadmapItems: edge ids and counts must be even (whole connections)");
  forEachRoadmapArray(to, [&](auto& dst, RoadmapItem item, int width, auto, const char* name) {
    forEachRoadmapArray(from, [&](const auto& src, RoadmapItem, int, auto, const char* other) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(src)>,
                                   std::remove_cvref_t<decltype(dst)>>) {
        if (std::strcmp(name, other) != 0) return;
        const auto w = static_cast<size_t>(width);
        size_t a = 0, b = 0, count = 0;
        if (item == RoadmapItem::Node) {
          a = static_cast<size_t>(from_node), b = static_cast<size_t>(to_node);
          count = static_cast<size_t>(nodes);
        } else if (item == RoadmapItem::Edge) {
          a = static_cast<size_t>(from_edge), b = static_cast<size_t>(to_edge);
          count = static_cast<size_t>(edges);
        } else {
          a = static_cast<size_t>(from_edge / 2), b = static_cast<size_t>(to_edge / 2);
          count = static_cast<size_t>(edges / 2);
        }
        if ((a + count) * w > static_cast<size_t>(src.size()) ||
            (b + count) * w > static_cast<size_t>(dst.size()))
          throw Error(std::string("copyRoadmapItems: ") + name + " is too small");
        copyEntries(src, dst, a * w, b * w, count * w);
      }
    });
  });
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

size_t Roadmap::memoryBytes() const {
  size_t bytes = graph.memoryBytes() + reverse.capacity() * sizeof(EdgeId);
  forEachRoadmapArray(*this, [&](const auto& a, RoadmapItem, int, const auto&, const char*) {
    using A = std::decay_t<decltype(a)>;
    if constexpr (std::is_base_of_v<Eigen::EigenBase<A>, A>)
      bytes += static_cast<size_t>(a.size()) * sizeof(typename A::Scalar);
    else
      bytes += a.capacity() * sizeof(typename A::value_type);
  });
  return bytes;
}

EdgeId Roadmap::findEdge(NodeId u, NodeId v) const {
  for (const Arc& a : graph.successors(u))
    if (a.node == v) return a.edge;
  return -1;
}

CostWeights effectiveWeights(CostWeights w, bool energies) {
  if (!energies) w.energy = 0.0;
  if (w.energy == 0.0 && w.length == 0.0 && w.time == 0.0) w.length = 1.0;
  return w;
}

double edgeCost(const Roadmap& r, EdgeId e, const CostWeights& weights, double kappa) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const CostWeights w = effectiveWeights(weights, r.has_energy);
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
