// Scenario files: the root mapping, its order of sections and the file loader; each section is
// parsed in its own unit (sections.hpp).
#include "armplan/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "armplan/error.hpp"
#include "sections.hpp"

namespace armplan {

using namespace yaml;

std::string Scenario::where(const std::string& field) const {
  const auto it = locations.find(field);
  return (it != locations.end() ? it->second : source) + ": " + field + ": ";
}

PlannerKind plannerFromName(std::string_view name) {
  if (name == "mpdstar") return PlannerKind::MPDStarLite;
  if (name == "dstar") return PlannerKind::DStarLite;
  if (name == "astar") return PlannerKind::AStar;
  throw Error("unknown planner '" + std::string(name) + "' (expected mpdstar, dstar or astar)");
}

const char* plannerName(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::MPDStarLite:
      return "mpdstar";
    case PlannerKind::DStarLite:
      return "dstar";
    case PlannerKind::AStar:
      return "astar";
  }
  return "unknown";
}

Scenario parseScenario(std::string_view yaml, const std::string& source) {
  Ctx c{source};
  if (const auto parent = std::filesystem::path(source).parent_path(); !parent.empty())
    c.dir = parent.string();
  if (yaml.size() > (8u << 20)) throw Error(source + ": scenario file is larger than 8 MiB");
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": yaml: " + e.msg);
  }
  if (!root.IsMap()) throw Error(source + ":1:1: scenario: expected a mapping of sections");
  Scenario s;
  s.source = source;
  try {
    const MapNode m(c, root, "",
                    {"name", "description", "robot", "motors", "controller", "simulation",
                     "collision", "obstacles", "hazards", "roadmap", "costs", "start", "goal",
                     "planner", "heuristic", "events", "outputs", "threads", "trajectory"});
    if (m.has("name")) s.name = string(c, m.get("name"), "name");
    if (m.has("description")) s.description = string(c, m.get("description"), "description");
    s.locations["robot"] = c.loc(m.required("robot"));
    s.robot = robot(c, m.get("robot"));
    const size_t dof = s.robot.joints.size();
    if (m.has("motors")) {
      s.locations["motors"] = c.loc(m.get("motors"));
      s.motors = motors(c, m.get("motors"), s.robot);
    } else {
      s.motors.assign(dof, motorPreset(MotorPreset::Thesis));
    }
    if (m.has("controller")) s.controller = controller(c, m.get("controller"));
    if (m.has("simulation")) simulationSection(c, m.get("simulation"), s);
    if (s.energy) {  // an unstable dt or a bad controller is a scenario error
      try {
        (void)EdgeSimulator(RobotModel(s.robot), s.motors, s.controller, s.simulation);
      } catch (const Error& e) {
        const std::string where =
            s.locations.count("simulation.dt") ? "simulation.dt" : "simulation";
        throw Error(s.where(where) + e.what());
      }
    }
    const std::set<std::string> names = worldSection(c, m, s);
    roadmapSection(c, m, s);
    s.costs = effectiveWeights(s.costs, s.energy);
    s.locations["start"] = c.loc(m.required("start"));
    s.start = target(c, m.get("start"), "start", dof);
    s.locations["goal"] = c.loc(m.required("goal"));
    s.goal = target(c, m.get("goal"), "goal", dof);
    if (m.has("planner")) {
      try {
        s.planner = plannerFromName(string(c, m.get("planner"), "planner"));
      } catch (const Error& e) {
        c.fail(m.get("planner"), "planner", e.what());
      }
    }
    if (m.has("heuristic")) {
      const std::string h = string(c, m.get("heuristic"), "heuristic");
      if (h == "energy")
        s.energy_heuristic = true;
      else if (h == "zero")
        s.energy_heuristic = false;
      else
        c.fail(m.get("heuristic"), "heuristic", "expected energy or zero, got '" + h + "'");
    }
    if (m.has("events")) eventsSection(c, m.get("events"), names, s);
    if (m.has("trajectory")) trajectorySection(c, m.get("trajectory"), s);
    if (m.has("outputs")) {
      const MapNode om(c, m.get("outputs"), "outputs",
                       {"plots", "trajectory", "roadmap_json", "viewer"});
      if (om.has("plots")) s.outputs.plots = boolean(c, om.get("plots"), "outputs.plots");
      if (om.has("trajectory"))
        s.outputs.trajectory = boolean(c, om.get("trajectory"), "outputs.trajectory");
      if (om.has("roadmap_json"))
        s.outputs.roadmap_json = boolean(c, om.get("roadmap_json"), "outputs.roadmap_json");
      if (om.has("viewer")) s.outputs.viewer = boolean(c, om.get("viewer"), "outputs.viewer");
    }
    if (m.has("threads"))
      s.roadmap.threads = static_cast<int>(integer(c, m.get("threads"), "threads", 0, 1024));
  } catch (const YAML::Exception& e) {  // e.g. a bad node access deep inside yaml-cpp
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": yaml: " + e.msg);
  }
  return s;
}

Scenario loadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseScenario(ss.str(), path);
}

}  // namespace armplan