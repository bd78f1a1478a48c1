// Validation of edge cost changes handed to a planner.
#include "armplan/search/edge_costs.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "armplan/error.hpp"

namespace armplan {

EdgeCosts::EdgeCosts(const DirectedGraph& graph, std::vector<double> costs)
    : graph_(&graph),
      base_(costs.begin(), costs.end()),
      blocked_(static_cast<size_t>(graph.numNodes()), 0),
      logged_(static_cast<size_t>(graph.numEdges()), 0) {
  if (base_.size() != static_cast<size_t>(graph.numEdges()))
    throw Error("edge costs: expected " + std::to_string(graph.numEdges()) + " costs, got " +
                std::to_string(base_.size()));
  out_cost_.resize(base_.size());
  in_cost_.resize(base_.size());
  for (size_t e = 0; e < base_.size(); ++e) {
    if (!(base_[e] >= 0.0))
      throw Error("edge costs: edge " + std::to_string(e) + " has cost " +
                  std::to_string(base_[e]) + " (must be >= 0 or +inf)");
    refresh(static_cast<EdgeId>(e));
  }
}

void EdgeCosts::refresh(EdgeId e) {
  const bool blocked = blocked_[static_cast<size_t>(graph_->source(e))] |
                       blocked_[static_cast<size_t>(graph_->target(e))];
  // -0 is stored as +0: the planners' keys are sums starting from +0 and must stay >= +0.
  const double b = base_[static_cast<size_t>(e)];
  const double c = blocked ? kInfinity : (b == 0.0 ? 0.0 : b);
  out_cost_[static_cast<size_t>(graph_->outArcOf(e))] = c;
  in_cost_[static_cast<size_t>(graph_->inArcOf(e))] = c;
}

template <typename Fn>
void EdgeCosts::forEachIncidentEdge(NodeId u, Fn fn) const {
  for (const Arc& a : graph_->successors(u)) fn(a.edge);
  for (const Arc& a : graph_->predecessors(u)) fn(a.edge);
}

void EdgeCosts::logEdge(EdgeId e) {
  if (logged_[static_cast<size_t>(e)]) return;
  logged_[static_cast<size_t>(e)] = 1;
  log_.push_back(Logged{e, cost(e)});
}

bool EdgeCosts::acceptable(std::span<const EdgeCostChange> changes) const noexcept {
  for (const EdgeCostChange& c : changes)
    if (c.edge < 0 || c.edge >= graph_->numEdges() || !(c.cost >= 0.0)) return false;
  return true;
}

void EdgeCosts::set(std::span<const EdgeCostChange> changes) {
  for (const EdgeCostChange& c : changes) {
    if (c.edge < 0 || c.edge >= graph_->numEdges())
      throw Error("edge costs: unknown edge " + std::to_string(c.edge));
    if (!(c.cost >= 0.0))
      throw Error("edge costs: edge " + std::to_string(c.edge) + " cost " + std::to_string(c.cost) +
                  " (must be >= 0 or +inf)");
  }
  for (const EdgeCostChange& c : changes) {
    logEdge(c.edge);
    base_[static_cast<size_t>(c.edge)] = c.cost;
    refresh(c.edge);
  }
}

void EdgeCosts::checkNode(NodeId u, const char* what) const {
  if (u < 0 || u >= graph_->numNodes())
    throw Error(std::string(what) + ": unknown node " + std::to_string(u));
}

void EdgeCosts::block(NodeId u) {
  checkNode(u, "block");
  if (blocked_[static_cast<size_t>(u)]) return;
  forEachIncidentEdge(u, [&](EdgeId e) { logEdge(e); });
  blocked_[static_cast<size_t>(u)] = 1;
  forEachIncidentEdge(u, [&](EdgeId e) { refresh(e); });
}

void EdgeCosts::unblock(NodeId u) {
  checkNode(u, "unblock");
  if (!blocked_[static_cast<size_t>(u)]) return;
  forEachIncidentEdge(u, [&](EdgeId e) { logEdge(e); });
  blocked_[static_cast<size_t>(u)] = 0;
  forEachIncidentEdge(u, [&](EdgeId e) { refresh(e); });
}

std::vector<EdgeCosts::Logged> EdgeCosts::takeChanges() {
  for (const Logged& l : log_) logged_[static_cast<size_t>(l.edge)] = 0;
  std::vector<Logged> out;
  out.swap(log_);
  return out;
}

size_t EdgeCosts::memoryBytes() const {
  return (base_.capacity() + out_cost_.capacity() + in_cost_.capacity()) * sizeof(double) +
         blocked_.capacity() + logged_.capacity() + log_.capacity() * sizeof(Logged);
}

}  // namespace armplan
