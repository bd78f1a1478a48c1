#include "armplan/search/edge_costs.hpp"

#include <cmath>
#include <string>

#include "armplan/error.hpp"

namespace armplan {

EdgeCosts::EdgeCosts(const DirectedGraph& graph, std::vector<double> costs)
    : graph_(&graph),
      source_(graph.sources()),
      target_(graph.targets()),
      blocked_(static_cast<size_t>(graph.numNodes()), 0),
      logged_(static_cast<size_t>(graph.numEdges()), 0) {
  if (costs.size() != static_cast<size_t>(graph.numEdges()))
    throw Error("edge costs: expected " + std::to_string(graph.numEdges()) + " costs, got " +
                std::to_string(costs.size()));
  out_base_.resize(costs.size());
  in_base_.resize(costs.size());
  for (size_t e = 0; e < costs.size(); ++e) {
    if (!(costs[e] >= 0.0))
      throw Error("edge costs: edge " + std::to_string(e) + " has cost " + std::to_string(costs[e]) +
                  " (must be >= 0 or +inf)");
    out_base_[static_cast<size_t>(graph.outArcOf(static_cast<EdgeId>(e)))] = costs[e];
    in_base_[static_cast<size_t>(graph.inArcOf(static_cast<EdgeId>(e)))] = costs[e];
  }
}

void EdgeCosts::logEdge(EdgeId e) {
  if (logged_[static_cast<size_t>(e)]) return;
  logged_[static_cast<size_t>(e)] = 1;
  log_.push_back(Logged{e, cost(e)});
}

void EdgeCosts::set(std::span<const EdgeCostChange> changes) {
  for (const EdgeCostChange& c : changes) {
    if (c.edge < 0 || c.edge >= graph_->numEdges())
      throw Error("edge costs: unknown edge " + std::to_string(c.edge));
    if (!(c.cost >= 0.0))
      throw Error("edge costs: edge " + std::to_string(c.edge) + " cost " + std::to_string(c.cost) +
                  " (must be >= 0 or +inf)");
    logEdge(c.edge);
    out_base_[static_cast<size_t>(graph_->outArcOf(c.edge))] = c.cost;
    in_base_[static_cast<size_t>(graph_->inArcOf(c.edge))] = c.cost;
  }
}

void EdgeCosts::checkNode(NodeId u, const char* what) const {
  if (u < 0 || u >= graph_->numNodes())
    throw Error(std::string(what) + ": unknown node " + std::to_string(u));
}

void EdgeCosts::block(NodeId u) {
  checkNode(u, "block");
  if (blocked_[static_cast<size_t>(u)]) return;
  for (const Arc& a : graph_->successors(u)) logEdge(a.edge);
  for (const Arc& a : graph_->predecessors(u)) logEdge(a.edge);
  blocked_[static_cast<size_t>(u)] = 1;
}

void EdgeCosts::unblock(NodeId u) {
  checkNode(u, "unblock");
  if (!blocked_[static_cast<size_t>(u)]) return;
  for (const Arc& a : graph_->successors(u)) logEdge(a.edge);
  for (const Arc& a : graph_->predecessors(u)) logEdge(a.edge);
  blocked_[static_cast<size_t>(u)] = 0;
}

std::vector<EdgeCosts::Logged> EdgeCosts::takeChanges() {
  for (const Logged& l : log_) logged_[static_cast<size_t>(l.edge)] = 0;
  std::vector<Logged> out;
  out.swap(log_);
  return out;
}

size_t EdgeCosts::memoryBytes() const {
  return (out_base_.capacity() + in_base_.capacity()) * sizeof(double) + blocked_.capacity() + logged_.capacity() +
         log_.capacity() * sizeof(Logged);
}

}  // namespace armplan
