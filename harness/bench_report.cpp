// The harness's outputs: JSON, CSV, the Markdown report, SVG plots and the console table.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "../src/util/chart.hpp"
#include "../src/util/json_text.hpp"
#include "armplan/error.hpp"
#include "bench_harness.hpp"

namespace armplan::harness {
namespace {

using detail::jsonString;
using detail::num;

std::string jsonSpread(const Spread& s) {
  return "{\"median\": " + num(s.median, 9) + ", \"q1\": " + num(s.q1, 9) +
         ", \"q3\": " + num(s.q3, 9) + ", \"min\": " + num(s.min, 9) +
         ", \"max\": " + num(s.max, 9) + ", \"samples\": " + std::to_string(s.samples) + "}";
}

std::string jsonCounts(const SearchStats& st) {
  return "\"expansions\": " + std::to_string(st.expansions) +
         ", \"heap_pushes\": " + std::to_string(st.heap_pushes) +
         ", \"heap_pops\": " + std::to_string(st.heap_pops) +
         ", \"heap_updates\": " + std::to_string(st.heap_updates) +
         ", \"max_open_list\": " + std::to_string(st.max_heap_size) +
         ", \"nodes_touched\": " + std::to_string(st.nodes_touched);
}

/// Fixed-point text of a time in microseconds (3 significant digits, at least 2 decimals
/// below 1 µs).
std::string us(double seconds) {
  const double v = seconds * 1e6;
  std::ostringstream os;
  os << std::fixed << std::setprecision(v < 1 ? 3 : v < 10 ? 2 : v < 100 ? 1 : 0) << v;
  return os.str();
}

std::string ms(double seconds) {
  const double v = seconds * 1e3;
  std::ostringstream os;
  os << std::fixed
     << std::setprecision(v < 0.01  ? 4
                          : v < 1   ? 3
                          : v < 10  ? 2
                          : v < 100 ? 1
                                    : 0)
     << v;
  return os.str();
}

/// Index into kThesisRows of a thesis comparison scenario ("cmp3_..." is row 2), else -1.
int thesisRow(const std::string& name) {
  if (name.size() >= 4 && name.rfind("cmp", 0) == 0 && name[3] >= '1' && name[3] <= '5' &&
      (name.size() == 4 || name[4] == '_'))
    return name[3] - '1';
  return -1;
}

const PlannerPhase* find(const Phase& ph, PlannerKind k) {
  for (const PlannerPhase& p : ph.planners)
    if (p.planner == k) return &p;
  return nullptr;
}

const ScalingResult* find(const ScalingPoint& pt, PlannerKind k) {
  for (const ScalingResult& r : pt.planners)
    if (r.planner == k) return &r;
  return nullptr;
}

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string displayName(PlannerKind k) {
  return k == PlannerKind::MPDStarLite ? "MPD* Lite"
         : k == PlannerKind::DStarLite ? "D* Lite"
                                       : "A*";
}

using Series = detail::ChartSeries;

/// A line chart with markers; log axes where asked (non-positive values are dropped there).
std::string chartSvg(const std::string& title, const std::string& x_label,
                     const std::string& y_label, std::vector<Series> series, bool logx, bool logy) {
  detail::ChartOptions o;
  o.title = title;
  o.x_label = x_label;
  o.y_label = y_label;
  o.log_x = logx;
  o.log_y = logy;
  o.y_from_zero = !logy;
  for (Series& s : series) s.markers = true;
  return detail::lineChartSvg(o, series);
}

std::string googleBenchmarkTables(const std::string& file, const std::string& json) {
  YAML::Node root;
  try {
    root = YAML::Load(json);
  } catch (const YAML::Exception& e) {
    throw Error(file + ": not a Google Benchmark JSON file: " + e.what());
  }
  if (!root.IsMap() || !root["benchmarks"] || !root["benchmarks"].IsSequence())
    throw Error(file + ": not a Google Benchmark JSON file (no \"benchmarks\" list)");
  static const std::set<std::string> kBase = {"name",
                                              "run_name",
                                              "run_type",
                                              "repetitions",
                                              "repetition_index",
                                              "threads",
                                              "iterations",
                                              "real_time",
                                              "cpu_time",
                                              "time_unit",
                                              "label",
                                              "family_index",
                                              "per_family_instance_index",
                                              "aggregate_name",
                                              "aggregate_unit",
                                              "error_occurred",
                                              "error_message"};
  std::ostringstream o;
  const YAML::Node ctx = root["context"];
  o << "### " << file.substr(file.find_last_of('/') + 1) << "\n\n";
  if (ctx && ctx.IsMap())
    o << "Google Benchmark "
      << (ctx["library_version"] ? ctx["library_version"].as<std::string>() : "") << ", "
      << (ctx["num_cpus"] ? ctx["num_cpus"].as<std::string>() : "?") << " CPUs at "
      << (ctx["mhz_per_cpu"] ? ctx["mhz_per_cpu"].as<std::string>() : "?") << " MHz, run "
      << (ctx["date"] ? ctx["date"].as<std::string>() : "") << ".\n\n";
  std::vector<std::string> families;
  std::map<std::string, std::vector<YAML::Node>> rows;
  std::map<std::string, std::vector<std::string>> counters;
  for (const YAML::Node& b : root["benchmarks"]) {
    if (!b.IsMap() || !b["name"]) continue;
    if (b["run_type"] && b["run_type"].as<std::string>() == "aggregate" &&
        (!b["aggregate_name"] || b["aggregate_name"].as<std::string>() != "median"))
      continue;  // medians only, when repetitions were asked for
    const std::string name = b["name"].as<std::string>();
    const std::string fam = name.substr(0, name.find('/'));
    if (!rows.count(fam)) families.push_back(fam);
    rows[fam].push_back(b);
    for (auto it = b.begin(); it != b.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      auto& c = counters[fam];
      if (!kBase.count(key) && std::find(c.begin(), c.end(), key) == c.end()) c.push_back(key);
    }
  }
  for (const std::string& fam : families) {
    o << "| " << fam << " | label | time | CPU time | iterations";
    for (const std::string& c : counters[fam]) o << " | " << c;
    o << " |\n|---|---|---|---|---";
    for (size_t i = 0; i < counters[fam].size(); ++i) o << "|---";
    o << "|\n";
    for (const YAML::Node& b : rows[fam]) {
      const std::string name = b["name"].as<std::string>();
      const std::string unit = b["time_unit"] ? b["time_unit"].as<std::string>() : "ns";
      auto val = [&](const char* k) { return b[k] ? num(b[k].as<double>(), 4) : std::string("—"); };
      o << "| " << (name.size() > fam.size() ? name.substr(fam.size() + 1) : "") << " | "
        << (b["label"] ? b["label"].as<std::string>() : "") << " | " << val("real_time") << " "
        << unit << " | " << val("cpu_time") << " " << unit << " | "
        << (b["iterations"] ? b["iterations"].as<std::string>() : "");
      for (const std::string& c : counters[fam]) o << " | " << (b[c] ? val(c.c_str()) : "—");
      o << " |\n";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace

std::string benchJson(const BenchReport& r) {
  std::ostringstream o;
  const Machine& m = r.machine;
  o << "{\n  \"schema\": \"armplan-bench/1\",\n  \"command\": " << jsonString(r.command)
    << ",\n  \"ok\": " << (r.ok() ? "true" : "false")
    << ",\n  \"machine\": {\"cpu\": " << jsonString(m.cpu) << ", \"cores\": " << m.cores
    << ", \"compiler\": " << jsonString(m.compiler) << ", \"flags\": " << jsonString(m.flags)
    << ", \"build_type\": " << jsonString(m.build_type) << ", \"os\": " << jsonString(m.os)
    << ", \"date\": " << jsonString(m.date) << ", \"armplan_version\": " << jsonString(m.version)
    << "},\n  \"options\": {\"repetitions\": " << r.options.repetitions
    << ", \"edge_runs_per_sample\": " << num(r.options.edge_runs_per_sample)
    << ", \"node_runs_per_sample\": " << num(r.options.node_runs_per_sample)
    << ", \"quick\": " << (r.options.quick ? "true" : "false")
    << ", \"scaling_max_nodes\": " << r.options.scaling_max_nodes << ", \"planners\": [";
  for (size_t i = 0; i < r.options.planners.size(); ++i)
    o << (i ? ", " : "") << jsonString(plannerName(r.options.planners[i]));
  o << "]},\n  \"scenarios\": [";
  for (size_t si = 0; si < r.scenarios.size(); ++si) {
    const ScenarioBench& s = r.scenarios[si];
    o << (si ? "," : "") << "\n    {\"name\": " << jsonString(s.name)
      << ", \"source\": " << jsonString(s.source) << ", \"nodes\": " << s.nodes
      << ", \"edges\": " << s.edges << ", \"best_path_nodes\": " << s.best_path_nodes
      << ", \"roadmap_seconds\": " << num(s.roadmap_seconds)
      << ", \"roadmap_source\": " << jsonString(s.roadmap_source) << ", \"samples\": " << s.samples
      << ", \"runs_per_sample\": " << s.runs_per_sample
      << ", \"costs_agree\": " << (s.costs_agree ? "true" : "false")
      << ", \"disagreement\": " << jsonString(s.disagreement) << ",\n     \"phases\": [";
    for (size_t fi = 0; fi < s.phases.size(); ++fi) {
      const Phase& ph = s.phases[fi];
      o << (fi ? "," : "") << "\n      {\"name\": " << jsonString(ph.name) << ", \"events\": [";
      for (size_t e = 0; e < ph.events.size(); ++e)
        o << (e ? ", " : "") << jsonString(ph.events[e]);
      o << "], \"start\": " << ph.start << ", \"affected_edges\": " << ph.affected_edges
        << ", \"planners\": [";
      for (size_t pi = 0; pi < ph.planners.size(); ++pi) {
        const PlannerPhase& p = ph.planners[pi];
        o << (pi ? "," : "") << "\n        {\"planner\": " << jsonString(plannerName(p.planner))
          << ", \"status\": " << jsonString(toString(p.status)) << ", \"cost\": " << num(p.cost, 12)
          << ", \"path_nodes\": " << p.path_nodes << ", " << jsonCounts(p.stats)
          << ", \"memory_bytes\": " << p.memory_bytes
          << ", \"plan_seconds\": " << jsonSpread(p.plan)
          << ", \"search_seconds\": " << jsonSpread(p.search)
          << ", \"readoff_seconds\": " << jsonSpread(p.readoff)
          << ", \"update_seconds\": " << jsonSpread(p.update)
          << ", \"vs_astar\": " << jsonSpread(p.vs_astar) << "}";
      }
      o << "]}";
    }
    o << "]}";
  }
  o << "],\n  \"scaling\": [";
  for (size_t gi = 0; gi < r.scaling.size(); ++gi) {
    const ScalingPoint& g = r.scaling[gi];
    o << (gi ? "," : "") << "\n    {\"nodes\": " << g.nodes << ", \"edges\": " << g.edges
      << ", \"path_nodes\": " << g.path_nodes << ", \"blocked_nodes\": " << g.blocked_nodes
      << ", \"samples\": " << g.samples
      << ", \"costs_agree\": " << (g.costs_agree ? "true" : "false") << ", \"planners\": [";
    for (size_t pi = 0; pi < g.planners.size(); ++pi) {
      const ScalingResult& p = g.planners[pi];
      o << (pi ? "," : "") << "\n      {\"planner\": " << jsonString(plannerName(p.planner))
        << ", \"cost\": " << num(p.cost, 12) << ", \"memory_bytes\": " << p.memory_bytes
        << ", \"first\": {\"seconds\": " << jsonSpread(p.first) << ", " << jsonCounts(p.first_stats)
        << "}, \"replan\": [";
      for (int w = 0; w < 3; ++w)
        o << (w ? ", " : "") << "{\"where\": " << jsonString(kReplanWhere[w])
          << ", \"cost\": " << num(p.replan_cost[w], 12)
          << ", \"seconds\": " << jsonSpread(p.replan[w]) << ", " << jsonCounts(p.replan_stats[w])
          << "}";
      o << "]}";
    }
    o << "]}";
  }
  o << "],\n  \"thesis\": {\"machine\": \"MATLAB R2013a, Intel Core i5-460M 2.53 GHz, 4 GB, "
       "Windows 8.1\", \"rows\": [";
  for (int i = 0; i < 5; ++i) {
    const ThesisRow& t = kThesisRows[i];
    o << (i ? ", " : "") << "\n    {\"setup\": " << i + 1 << ", \"nodes\": " << t.nodes
      << ", \"best_path_nodes\": " << t.best_path_nodes
      << ", \"seconds\": {\"mpdstar\": " << num(t.seconds[0], 9)
      << ", \"dstar\": " << num(t.seconds[1], 9) << ", \"astar\": " << num(t.seconds[2], 9)
      << "}, \"open_list\": {\"mpdstar\": " << t.open_list[0] << ", \"dstar\": " << t.open_list[1]
      << ", \"astar\": " << t.open_list[2] << "}}";
  }
  o << "]}\n}\n";
  return o.str();
}

std::string benchCsv(const BenchReport& r) {
  std::ostringstream o;
  o << "scenario,nodes,edges,phase,events,start,planner,status,cost,path_nodes,expansions,"
       "heap_pushes,heap_pops,heap_updates,max_open_list,nodes_touched,memory_bytes,"
       "plan_median_s,plan_q1_s,plan_q3_s,search_median_s,readoff_median_s,update_median_s,"
       "samples,runs_per_sample\n";
  for (const ScenarioBench& s : r.scenarios)
    for (const Phase& ph : s.phases)
      for (const PlannerPhase& p : ph.planners) {
        std::string ev;
        for (const std::string& e : ph.events) ev += (ev.empty() ? "" : ";") + e;
        o << s.name << "," << s.nodes << "," << s.edges << "," << ph.name << "," << ev << ","
          << ph.start << "," << plannerName(p.planner) << "," << toString(p.status) << ","
          << num(p.cost, 12) << "," << p.path_nodes << "," << p.stats.expansions << ","
          << p.stats.heap_pushes << "," << p.stats.heap_pops << "," << p.stats.heap_updates << ","
          << p.stats.max_heap_size << "," << p.stats.nodes_touched << "," << p.memory_bytes << ","
          << num(p.plan.median, 6) << "," << num(p.plan.q1, 6) << "," << num(p.plan.q3, 6) << ","
          << num(p.search.median, 6) << "," << num(p.readoff.median, 6) << ","
          << num(p.update.median, 6) << "," << s.samples << "," << s.runs_per_sample << "\n";
      }
  return o.str();
}

std::string scalingCsv(const BenchReport& r) {
  std::ostringstream o;
  o << "nodes,edges,path_nodes,planner,first_median_s,first_q1_s,first_q3_s,first_expansions,"
       "first_max_open_list,replan_near_robot_median_s,replan_near_goal_median_s,"
       "replan_far_median_s,replan_near_robot_expansions,replan_near_goal_expansions,"
       "replan_far_expansions,memory_bytes,samples\n";
  for (const ScalingPoint& g : r.scaling)
    for (const ScalingResult& p : g.planners)
      o << g.nodes << "," << g.edges << "," << g.path_nodes << "," << plannerName(p.planner) << ","
        << num(p.first.median, 6) << "," << num(p.first.q1, 6) << "," << num(p.first.q3, 6) << ","
        << p.first_stats.expansions << "," << p.first_stats.max_heap_size << ","
        << num(p.replan[0].median, 6) << "," << num(p.replan[1].median, 6) << ","
        << num(p.replan[2].median, 6) << "," << p.replan_stats[0].expansions << ","
        << p.replan_stats[1].expansions << "," << p.replan_stats[2].expansions << ","
        << p.memory_bytes << "," << g.samples << "\n";
  return o.str();
}

std::vector<std::pair<std::string, std::string>> benchPlots(const BenchReport& r) {
  std::vector<std::pair<std::string, std::string>> out;
  const PlannerKind order[3] = {PlannerKind::MPDStarLite, PlannerKind::DStarLite,
                                PlannerKind::AStar};
  // Figures 4.4 and 4.5: the initial plan of the thesis setups against best-path length.
  std::vector<const ScenarioBench*> cmp;
  for (const ScenarioBench& s : r.scenarios)
    if (thesisRow(s.name) >= 0) cmp.push_back(&s);
  std::sort(cmp.begin(), cmp.end(), [](const ScenarioBench* a, const ScenarioBench* b) {
    return a->best_path_nodes < b->best_path_nodes;
  });
  if (!cmp.empty()) {
    std::vector<Series> open, time;
    for (int k = 0; k < 3; ++k) {
      Series so{displayName(order[k]) + " (armplan)", kColours[k], {}, {}, false};
      Series st = so;
      for (const ScenarioBench* s : cmp)
        if (const PlannerPhase* p = find(s->phases.front(), order[k])) {
          so.x.push_back(s->best_path_nodes);
          so.y.push_back(static_cast<double>(p->stats.max_heap_size));
          st.x.push_back(s->best_path_nodes);
          st.y.push_back(p->plan.median * 1e6);
        }
      if (!so.x.empty()) {
        open.push_back(so);
        time.push_back(st);
      }
    }
    std::vector<Series> thesis_open, thesis_time;
    for (int k = 0; k < 3; ++k) {
      Series so{displayName(order[k]) + " (thesis)", kColours[k], {}, {}, true};
      Series st = so;
      for (const ThesisRow& t : kThesisRows) {
        so.x.push_back(t.best_path_nodes);
        so.y.push_back(t.open_list[k]);
        st.x.push_back(t.best_path_nodes);
        st.y.push_back(t.seconds[k] * 1e6);
      }
      thesis_open.push_back(so);
      thesis_time.push_back(st);
    }
    for (const Series& s : thesis_open) open.push_back(s);
    for (const Series& s : thesis_time) time.push_back(s);
    out.push_back(
        {"fig4_4_open_list.svg",
         chartSvg("Open list size vs best-path length (thesis Fig. 4.4)",
                  "best path length [nodes]", "max open list [nodes]", open, false, true)});
    out.push_back({"fig4_5_time.svg",
                   chartSvg("Processing time vs best-path length (thesis Fig. 4.5)",
                            "best path length [nodes]", "first plan [µs]", time, false, true)});
  }
  if (!r.scaling.empty()) {
    std::vector<Series> first, replan;
    for (int k = 0; k < 3; ++k) {
      Series s{displayName(order[k]), kColours[k], {}, {}, false};
      for (const ScalingPoint& g : r.scaling)
        if (const ScalingResult* p = find(g, order[k])) {
          s.x.push_back(g.nodes);
          s.y.push_back(p->first.median * 1e3);
        }
      if (!s.x.empty()) first.push_back(s);
      for (int w = 0; w < 3; ++w) {
        Series sr{displayName(order[k]) + ", " + kReplanWhere[w], kColours[k], {}, {}, w > 0};
        for (const ScalingPoint& g : r.scaling)
          if (const ScalingResult* p = find(g, order[k])) {
            sr.x.push_back(g.nodes);
            sr.y.push_back(p->replan[w].median * 1e3);
          }
        if (!sr.x.empty() && (w == 0 || order[k] != PlannerKind::DStarLite)) replan.push_back(sr);
      }
    }
    out.push_back(
        {"scaling_first_search.svg", chartSvg("First search vs roadmap size (6-D k-NN, k = 10)",
                                              "nodes", "first search [ms]", first, true, true)});
    out.push_back({"scaling_replan.svg", chartSvg("Replanning vs roadmap size (10 nodes blocked)",
                                                  "nodes", "replan [ms]", replan, true, true)});
  }
  return out;
}

std::string consoleTable(const ScenarioBench& s) {
  std::ostringstream o;
  o << "scenario " << s.name << ": " << s.nodes << " nodes, " << s.edges << " edges, roadmap "
    << s.roadmap_source << "; " << s.samples << " samples x " << s.runs_per_sample
    << " runs per planner, interleaved\n";
  o << "phase      planner   path nodes       path cost   plan [us] (q1-q3)        search [us]"
       "  read-off [us]  update [us]  expansions  max open  vs A*\n";
  for (const Phase& ph : s.phases) {
    for (const PlannerPhase& p : ph.planners) {
      std::ostringstream spread;
      spread << us(p.plan.median) << " (" << us(p.plan.q1) << "-" << us(p.plan.q3) << ")";
      o << std::left << std::setw(11) << ph.name << std::setw(10) << plannerName(p.planner)
        << std::right << std::setw(10) << p.path_nodes << std::setw(16) << num(p.cost, 9)
        << std::setw(28) << spread.str() << std::setw(13) << us(p.search.median) << std::setw(15)
        << us(p.readoff.median) << std::setw(13) << us(p.update.median) << std::setw(12)
        << p.stats.expansions << std::setw(10) << p.stats.max_heap_size << std::setw(7)
        << (p.vs_astar.samples ? num(p.vs_astar.median, 3) : "—") << "\n";
    }
  }
  o << "identical path costs: " << (s.costs_agree ? "yes" : "NO (" + s.disagreement + ")") << "\n";
  return o.str();
}

std::string benchMarkdown(const BenchReport& r) {
  std::ostringstream o;
  const Machine& m = r.machine;
  const PlannerKind order[3] = {PlannerKind::MPDStarLite, PlannerKind::DStarLite,
                                PlannerKind::AStar};
  o << "# Benchmarks\n\n"
    << "Generated by `" << r.command << "` on " << m.date
    << (r.options.quick ? " (quick run: fewer samples and graphs)" : "")
    << ". Do not edit by hand; "
    << "run the command again.\n\n"
    << "## Machine\n\n| | |\n|---|---|\n| CPU | " << m.cpu << " |\n| cores | " << m.cores
    << " |\n| OS | " << m.os << " |\n| compiler | " << m.compiler << " |\n| flags | `" << m.flags
    << "` (" << m.build_type << ") |\n| armplan | " << m.version << " |\n\n";
  o << "## Method\n\n"
    << "`arm_plan bench` builds (or loads) each scenario's roadmap once, then:\n\n"
    << "- runs the scenario once with MPD* Lite to fix its phases: the initial plan, and one "
       "replan per group of events that fire together, with the node the arm was at;\n"
    << "- replays that sequence for A*, D* Lite and MPD* Lite on fresh motion planners, "
       "created outside the timed region: the same roadmap, start, goal, world updates and "
       "starts for all three;\n"
    << "- times " << r.options.repetitions
    << " samples per planner. A sample replays the sequence ceil("
    << num(r.options.edge_runs_per_sample, 3)
    << " / directed edges) times (4 to 1000; the same count whichever planners run), each time "
       "on a motion planner created just before and destroyed after, so that every timed plan "
       "finds its planner's memory as a long-lived planner finds it; one untimed replay goes "
       "first. It reports the mean per plan. The planners' order cycles through all six "
       "permutations from one sample to the next, so the machine's drift hits all three "
       "alike;\n"
    << "- runs each planner's replays on threads of its own (four, taking turns by sample), so "
       "that each planner allocates from its own heap (glibc keeps one per thread) and never "
       "builds on memory another planner freed: each planner's heap evolves as in a process "
       "that runs only that planner. Each replay shifts where the planner's memory lands (a "
       "seeded sequence, the same in every process), so the times average over placements "
       "rather than keep the cache conflicts of one;\n"
    << "- reports per phase the median and quartiles of the samples. *Plan* is the whole plan "
       "call, *search* and *read-off* its two parts as the planner times them, *update* the "
       "world update and start change before a replan (collision re-checks included). "
       "Expansions, heap operations, open-list size and memory are counts of one run;\n"
    << "- compares the path costs of the three planners in every phase (to 1e-9 relative) and "
       "fails (exit 3) if they differ. Paths may differ where costs tie.\n\n"
    << "A* plans every phase from scratch; D* Lite and MPD* Lite repair their previous search.\n\n";

  // Tables 4.3 and 4.4.
  std::vector<const ScenarioBench*> cmp(5, nullptr);
  for (const ScenarioBench& s : r.scenarios)
    if (thesisRow(s.name) >= 0) cmp[static_cast<size_t>(thesisRow(s.name))] = &s;
  const bool any = std::any_of(cmp.begin(), cmp.end(), [](auto* p) { return p != nullptr; });
  if (any) {
    o << "## The thesis's comparison (Tables 4.3 and 4.4)\n\n"
      << "The thesis ran its MATLAB code on an Intel Core i5-460M (2.53 GHz, MATLAB R2013a) and "
         "reports seconds; armplan's numbers are microseconds of the initial plan (median) on "
         "the machine above. The setups are `scenarios/cmp1`–`cmp5`: planar 3-link roadmaps "
         "with the thesis's node counts and best paths as close to its lengths as the geometry "
         "gives. Open list: the largest open-list (heap) size during the search.\n\n";
    o << "**Table 4.3. Processing time**\n\n"
      << "| Setup | Total nodes (thesis / armplan) | Best path length [nodes] (thesis / armplan) "
         "| MPD* Lite thesis [s] | D* Lite thesis [s] | A* thesis [s] | MPD* Lite [µs] | "
         "D* Lite [µs] | A* [µs] | D* Lite / A* | MPD* Lite / A* |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < 5; ++i) {
      const ThesisRow& t = kThesisRows[i];
      const ScenarioBench* s = cmp[static_cast<size_t>(i)];
      o << "| " << i + 1 << " | " << t.nodes << " / " << (s ? std::to_string(s->nodes) : "—")
        << " | " << t.best_path_nodes << " / " << (s ? std::to_string(s->best_path_nodes) : "—")
        << " | " << num(t.seconds[0], 9) << " | " << num(t.seconds[1], 9) << " | "
        << num(t.seconds[2], 9);
      const PlannerPhase* p[3] = {};
      for (int k = 0; k < 3; ++k) p[k] = s ? find(s->phases.front(), order[k]) : nullptr;
      for (int k = 0; k < 3; ++k) o << " | " << (p[k] ? us(p[k]->plan.median) : "—");
      o << " | " << (p[1] && p[1]->vs_astar.samples ? num(p[1]->vs_astar.median, 3) : "—") << " | "
        << (p[0] && p[0]->vs_astar.samples ? num(p[0]->vs_astar.median, 3) : "—") << " |\n";
    }
    o << "\n**Table 4.4. Open list size [nodes]**\n\n"
      << "| Setup | Total nodes (thesis / armplan) | Best path length [nodes] (thesis / armplan) "
         "| MPD* Lite thesis | D* Lite thesis | A* thesis | MPD* Lite | D* Lite | A* |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < 5; ++i) {
      const ThesisRow& t = kThesisRows[i];
      const ScenarioBench* s = cmp[static_cast<size_t>(i)];
      o << "| " << i + 1 << " | " << t.nodes << " / " << (s ? std::to_string(s->nodes) : "—")
        << " | " << t.best_path_nodes << " / " << (s ? std::to_string(s->best_path_nodes) : "—")
        << " | " << t.open_list[0] << " | " << t.open_list[1] << " | " << t.open_list[2];
      for (int k = 0; k < 3; ++k) {
        const PlannerPhase* p = s ? find(s->phases.front(), order[k]) : nullptr;
        o << " | " << (p ? std::to_string(p->stats.max_heap_size) : "—");
      }
      o << " |\n";
    }
    o << "\nThe thesis's A* open list reaches 43 806 entries on 273 nodes, so its implementation "
         "held each node many times over. armplan's planners keep every node in their heap at "
         "most once (decrease-key), so no open list exceeds the node count.\n\n"
      << "![Open list size vs best-path length](" << r.image_dir << "fig4_4_open_list.svg)\n\n"
      << "![Processing time vs best-path length](" << r.image_dir << "fig4_5_time.svg)\n\n"
      << "Solid: armplan; dashed: the thesis (its Figures 4.4 and 4.5; their captions are "
         "swapped in the thesis, this follows the sub-captions).\n\n";
  }

  // Every phase of every scenario.
  if (!r.scenarios.empty()) {
    o << "## Every scenario and phase\n\n"
      << "Times in µs: median (first–third quartile). The ratio is the plan time over A*'s in "
         "the same phase.\n\n";
    for (const ScenarioBench& s : r.scenarios) {
      o << "### " << s.name << "\n\n`" << s.source << "`: " << s.nodes << " nodes, " << s.edges
        << " directed edges, roadmap " << s.roadmap_source << " in " << num(s.roadmap_seconds, 3)
        << " s; " << s.samples << " samples × " << s.runs_per_sample
        << " runs per planner. Path costs identical: "
        << (s.costs_agree ? "yes" : "**no** (" + s.disagreement + ")") << ".\n\n"
        << "| phase | events | planner | path nodes | cost | plan | search | read-off | update "
           "| expansions | heap push / pop / update | max open | memory [KiB] | / A* |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      for (const Phase& ph : s.phases) {
        std::string ev;
        for (const std::string& e : ph.events) ev += (ev.empty() ? "" : ", ") + e;
        for (const PlannerPhase& p : ph.planners)
          o << "| " << ph.name << " | " << (ev.empty() ? "—" : ev) << " | "
            << displayName(p.planner) << " | " << p.path_nodes << " | " << num(p.cost, 8) << " | "
            << us(p.plan.median) << " (" << us(p.plan.q1) << "–" << us(p.plan.q3) << ") | "
            << us(p.search.median) << " | " << us(p.readoff.median) << " | " << us(p.update.median)
            << " | " << p.stats.expansions << " | " << p.stats.heap_pushes << " / "
            << p.stats.heap_pops << " / " << p.stats.heap_updates << " | " << p.stats.max_heap_size
            << " | " << num(static_cast<double>(p.memory_bytes) / 1024.0, 4) << " | "
            << (p.vs_astar.samples ? num(p.vs_astar.median, 3) : "—") << " |\n";
      }
      o << "\n";
    }
  }

  if (!r.scaling.empty()) {
    o << "## Scaling with roadmap size\n\n"
      << "Seeded k-NN graphs of uniform points in [0, 1]^6 (k = 10, both directions, costs "
         "length × (1 + 0.3·u) per direction), start and goal nearest two opposite corners, "
         "Euclidean heuristic. *First*: the first search of a fresh planner. *Replan*: the arm "
         "10 % along the path; 10 nodes blocked just ahead of it, near the goal, or around the "
         "node farthest from the path; the block is undone (untimed) between runs. A* replans "
         "from scratch. Times in ms, median of the samples.\n\n"
      << "| nodes | edges | path nodes | planner | first | replan near robot | replan near goal "
         "| replan far | first expansions | replan expansions (robot / goal / far) | max open | "
         "bytes/node |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const ScalingPoint& g : r.scaling)
      for (const ScalingResult& p : g.planners)
        o << "| " << g.nodes << " | " << g.edges << " | " << g.path_nodes << " | "
          << displayName(p.planner) << " | " << ms(p.first.median) << " | "
          << ms(p.replan[0].median) << " | " << ms(p.replan[1].median) << " | "
          << ms(p.replan[2].median) << " | " << p.first_stats.expansions << " | "
          << p.replan_stats[0].expansions << " / " << p.replan_stats[1].expansions << " / "
          << p.replan_stats[2].expansions << " | " << p.first_stats.max_heap_size << " | "
          << num(static_cast<double>(p.memory_bytes) / g.nodes, 3) << " |\n";
    o << "\n![First search vs roadmap size](" << r.image_dir << "scaling_first_search.svg)\n\n"
      << "![Replanning vs roadmap size](" << r.image_dir << "scaling_replan.svg)\n\n";
  }

  if (!r.google_benchmark.empty()) {
    o << "## Google Benchmark programs\n\n"
      << "The programs in `bench/` time the kernels one by one (dynamics, edge energies, "
         "roadmap construction, search, the motion planner). Medians where repetitions were "
         "run.\n\n";
    for (const auto& [file, json] : r.google_benchmark) o << googleBenchmarkTables(file, json);
  }
  for (const auto& [file, text] : r.appendices)
    o << text << (text.empty() || text.back() == '\n' ? "" : "\n") << "\n";
  return o.str();
}

}  // namespace armplan::harness
