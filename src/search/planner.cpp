// The Planner interface's factory and planner names.
#include "armplan/search/planner.hpp"

#include <algorithm>

#include "armplan/error.hpp"
#include "armplan/search/detail/astar.hpp"
#include "armplan/search/detail/dstar_lite.hpp"
#include "armplan/search/detail/mpd_star_lite.hpp"

namespace armplan {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Found:
      return "found";
    case PlanStatus::NoPath:
      return "no_path";
    case PlanStatus::StartIsGoal:
      return "start_is_goal";
    case PlanStatus::BudgetExhausted:
      return "budget_exhausted";
  }
  return "?";
}

Planner::Planner(const DirectedGraph& graph, std::vector<double> costs, NodeId start, NodeId goal,
                 Heuristic heuristic)
    : graph_(graph),
      prefetch_(graph.numNodes() >= kPrefetchMinNodes),
      costs_(graph, std::move(costs)),
      start_(start),
      goal_(goal),
      heuristic_(std::move(heuristic)) {
  if (start < 0 || start >= graph.numNodes())
    throw Error("planner: start " + std::to_string(start) + " is not a node of the graph (" +
                std::to_string(graph.numNodes()) + " nodes)");
  if (goal < 0 || goal >= graph.numNodes())
    throw Error("planner: goal " + std::to_string(goal) + " is not a node of the graph (" +
                std::to_string(graph.numNodes()) + " nodes)");
}

std::string Planner::name() const {
  switch (kind()) {
    case PlannerKind::AStar:
      return "astar";
    case PlannerKind::DStarLite:
      return "dstar";
    case PlannerKind::MPDStarLite:
      return "mpdstar";
  }
  return "?";
}

PlanResult Planner::plan() {
  PlanResult r;
  r.status = plan(SearchBudget{}, r.path);
  r.cost = last_cost_;
  r.stats = last_stats_;
  return r;
}

void Planner::reserveForReplanning(size_t changes) {
  costs_.reserveLog(changes);
}

void Planner::setStart(NodeId start) {
  if (start < 0 || start >= graph_.numNodes())
    throw Error("planner: start " + std::to_string(start) + " is not a node of the graph");
  start_ = start;
}

std::unique_ptr<Planner> makePlanner(PlannerKind kind, const DirectedGraph& graph,
                                     std::vector<double> costs, NodeId start, NodeId goal,
                                     Heuristic heuristic) {
  switch (kind) {
    case PlannerKind::AStar:
      return std::make_unique<AStarPlanner>(graph, std::move(costs), start, goal,
                                            std::move(heuristic));
    case PlannerKind::DStarLite:
      return std::make_unique<DStarLitePlanner>(graph, std::move(costs), start, goal,
                                                std::move(heuristic));
    case PlannerKind::MPDStarLite:
      return std::make_unique<MPDStarLitePlanner>(graph, std::move(costs), start, goal,
                                                  std::move(heuristic));
  }
  throw Error("makePlanner: unknown planner kind");
}

}  // namespace armplan
