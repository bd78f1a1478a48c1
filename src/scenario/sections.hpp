#pragma once
// The section parsers of a scenario file, each filling its part of a Scenario: robot, motors
// and controller (scenario_robot.cpp); collision options, obstacles and hazard zones
// (scenario_world.cpp); simulation, roadmap and costs (scenario_roadmap.cpp); start and goal
// targets and events (scenario_events.cpp).

#include <set>
#include <string>
#include <vector>

#include "armplan/scenario/scenario.hpp"
#include "yaml_fields.hpp"

namespace armplan::yaml {

RobotSpec robot(const Ctx& c, const YAML::Node& n);
/// A joint (0-based) named in a file by its 1-based index or its name (default joint<i>).
size_t jointIndex(const Ctx& c, const YAML::Node& node, const std::string& field,
                  const RobotSpec& spec);
std::vector<MotorParams> motors(const Ctx& c, const YAML::Node& n, const RobotSpec& spec);
ControllerParams controller(const Ctx& c, const YAML::Node& n);

Obstacle obstacle(const Ctx& c, const YAML::Node& n, const std::string& field);
HazardZone hazard(const Ctx& c, const YAML::Node& n, const std::string& field);
/// The shapes a body carries (robot.tool, robot.payload): `shape` (one shape mapping, as an
/// obstacle's without its name) and/or `shapes` (a list of them), posed in the body's frame.
std::vector<Shape> carriedShapes(const Ctx& c, const MapNode& m);
/// A scan's or point cloud's points: `file` (.xyz, .ply, relative to the scenario) or `points`.
std::vector<Eigen::Vector3d> scanPoints(const Ctx& c, const MapNode& m);
/// collision, obstacles and hazards of the root mapping; returns the obstacles' names.
std::set<std::string> worldSection(const Ctx& c, const MapNode& m, Scenario& s);

void simulationSection(const Ctx& c, const YAML::Node& n, Scenario& s);
/// roadmap and costs of the root mapping.
void roadmapSection(const Ctx& c, const MapNode& m, Scenario& s);
/// The trajectory section: mode and time weight.
void trajectorySection(const Ctx& c, const YAML::Node& n, Scenario& s);

Target target(const Ctx& c, const YAML::Node& n, const std::string& field, size_t dof);
/// The events list; `names` are the obstacles before the first event.
void eventsSection(const Ctx& c, const YAML::Node& n, const std::set<std::string>& names,
                   Scenario& s);

}  // namespace armplan::yaml
