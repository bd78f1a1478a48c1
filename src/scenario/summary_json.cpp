// summary.json of a run: the setup, the plans and searches, the executed motion beside its
// rest-to-rest baseline, every leg and every replan.
#include <sstream>
#include <string>

#include "../util/json_text.hpp"
#include "armplan/scenario/report.hpp"

namespace armplan {

using detail::jsonArray;
using detail::jsonList;
using detail::jsonString;
using detail::num;

namespace {
/// Collision-free edges whose energy is an RK4 simulation's.
long simulatedEdges(const Roadmap& rm) {
  long count = 0;
  for (size_t i = 0; i < rm.energy_simulated.size(); ++i)
    count += rm.collision_free[i] && rm.energy_simulated[i] ? 1 : 0;
  return count;
}
}  // namespace

std::string summaryJson(const Scenario& s, const Setup& setup, const RunResult& run) {
  const Roadmap& rm = setup.roadmap;
  std::ostringstream os;
  auto stats = [](const SearchStats& st) {
    std::ostringstream o;
    o << "{\"expansions\": " << st.expansions << ", \"heap_pushes\": " << st.heap_pushes
      << ", \"heap_pops\": " << st.heap_pops << ", \"heap_updates\": " << st.heap_updates
      << ", \"max_heap_size\": " << st.max_heap_size << ", \"nodes_touched\": " << st.nodes_touched
      << ", \"search_seconds\": " << num(st.search_seconds) << "}";
    return o.str();
  };
  os << "{\n  \"scenario\": " << jsonString(s.name) << ",\n  \"source\": " << jsonString(s.source)
     << ",\n  \"status\": " << jsonString(run.reachedGoal() ? "reached goal" : "no path")
     << ",\n  \"planner\": " << jsonString(plannerName(run.planner)) << ",\n  \"dof\": " << rm.dof
     << ",\n  \"nodes\": " << rm.numNodes() << ",\n  \"edges\": " << rm.numEdges()
     << ",\n  \"start_node\": " << setup.start << ",\n  \"goal_node\": " << setup.goal
     << ",\n  \"roadmap_source\": " << jsonString(setup.roadmap_source)
     << ",\n  \"preprocessing_seconds\": " << num(setup.preprocessing_seconds)
     << ",\n  \"energy_evaluation\": "
     << jsonString(s.simulation.evaluation == EnergyEvaluation::Eager  ? "eager"
                   : s.simulation.evaluation == EnergyEvaluation::Fast ? "fast"
                                                                       : "lazy")
     << ",\n  \"simulated_edges\": " << simulatedEdges(run.roadmap)
     << ",\n  \"lazily_simulated_edges\": " << run.lazily_simulated
     << ",\n  \"lazy_worst_relative_difference\": " << num(run.lazy_worst_difference)
     << ",\n  \"lazy_suboptimality_bound\": " << num(run.lazy_suboptimality_bound)
     << ",\n  \"initial_path\": " << jsonList(run.initial_path)
     << ",\n  \"initial_cost\": " << num(run.initial_cost, 17)
     << ",\n  \"initial_search\": " << stats(run.initial_stats)
     << ",\n  \"initial_path_energy\": " << num(run.initial_energy, 17)
     << ",\n  \"shortest_path\": " << jsonList(run.shortest_path)
     << ",\n  \"shortest_path_length\": " << num(run.shortest_length, 17)
     << ",\n  \"shortest_path_energy\": " << num(run.shortest_energy, 17)
     << ",\n  \"energy_saving_percent\": "
     << num(100.0 * (run.shortest_energy - run.initial_energy) / run.shortest_energy)
     << ",\n  \"executed_path\": " << jsonList(run.executed_path)
     << ",\n  \"energize_energy\": " << num(run.energize_energy, 17)
     << ",\n  \"joint_energy\": " << jsonArray(run.joint_energy, 17)
     << ",\n  \"energy\": " << num(run.energy, 17)
     << ",\n  \"path_length\": " << num(run.length, 17)
     << ",\n  \"motion_time\": " << num(run.duration, 17) << ",\n  \"cost\": " << num(run.cost, 17)
     << ",\n  \"trajectory_mode\": "
     << jsonString(run.mode == TrajectoryMode::Smooth ? "smooth" : "rest_to_rest")
     << ",\n  \"rest_to_rest_energy\": " << num(run.rest_to_rest_energy, 17)
     << ",\n  \"rest_to_rest_motion_time\": " << num(run.rest_to_rest_duration, 17)
     << ",\n  \"trajectory_saving_percent\": "
     << num(100.0 * (run.rest_to_rest_energy - run.energy) / run.rest_to_rest_energy)
     << ",\n  \"legs\": [";
  for (size_t k = 0; k < run.legs.size(); ++k) {
    const ExecutedLeg& l = run.legs[k];
    const TrajectoryResult& m = l.motion;
    os << (k ? "," : "") << "\n    {\"edges\": [" << l.first << ", " << l.last
       << "], \"start_time\": " << num(l.start_time, 17)
       << ", \"mode\": " << jsonString(toString(m.status))
       << ", \"reason\": " << jsonString(m.reason) << ", \"energy\": " << num(l.energy, 17)
       << ", \"rest_to_rest_energy\": " << num(l.rest_to_rest_energy, 17)
       << ", \"motion_time\": " << num(l.followed, 17)
       << ", \"planned_motion_time\": " << num(m.duration, 17)
       << ", \"planned_energy\": " << num(m.energy, 17)
       << ", \"rest_to_rest_motion_time\": " << num(l.rest_to_rest_duration, 17)
       << ", \"waypoints\": " << m.waypoints << ", \"peak_velocity\": " << num(m.peak_velocity)
       << ", \"peak_current\": " << num(m.peak_current)
       << ", \"tracking_error\": " << num(m.max_tracking_error) << "}";
  }
  os << "\n  ],\n  \"replans\": [";
  for (size_t k = 0; k < run.replans.size(); ++k) {
    const ReplanRecord& r = run.replans[k];
    os << (k ? "," : "") << "\n    {\"events\": [";
    for (size_t i = 0; i < r.events.size(); ++i) os << (i ? ", " : "") << jsonString(r.events[i]);
    os << "], \"trigger\": " << jsonString(r.trigger) << ", \"at_node\": " << r.at
       << ", \"edges_traversed\": " << r.edges_traversed
       << ", \"motion_time\": " << num(r.motion_time)
       << ", \"affected_edges\": " << r.affected_edges
       << ", \"update_seconds\": " << num(r.update_seconds) << ", \"search\": " << stats(r.stats)
       << ", \"status\": " << jsonString(toString(r.status)) << ", \"path\": " << jsonList(r.path)
       << (run.mode == TrajectoryMode::Smooth ? ", \"motion\": " + jsonString(toString(r.motion)) +
                                                    ", \"motion_reason\": " + jsonString(r.reason)
                                              : std::string())
       << ", \"cost\": " << num(r.cost, 17) << "}";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

}  // namespace armplan
