#pragma once
/// \file
/// Scenario files (YAML): everything one run needs — robot, motors, controller, integration,
/// world, roadmap, costs, start/goal, planner, events, outputs — as validated plain structs.
/// The schema is documented in docs/scenario.md. Every error is an armplan::Error whose message
/// starts with `file:line:col: field:`.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.
/// parseScenario and loadScenario are reentrant.

#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armplan/actuation/controller.hpp"
#include "armplan/actuation/dc_motor.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/collision/world.hpp"
#include "armplan/config.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/search/planner.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// A start or goal: joint values, or a tip position solved by inverse kinematics.
struct ARMPLAN_API Target {
  std::optional<Eigen::VectorXd> q;    ///< [rad|m]
  std::optional<Eigen::Vector3d> tip;  ///< world [m]
};

/// When an event fires.
struct ARMPLAN_API EventTrigger {
  enum class Kind {
    PathIndex,  ///< after the arm has traversed `path_index` edges
    Time,       ///< at the first node reached at or after `time` [s] of motion
    Distance,   ///< when the arm, at a node or along its next edge, comes within `distance` [m]
                ///< of the event's (true) shape: sensing
  };
  Kind kind = Kind::PathIndex;
  int path_index = 0;
  double time = 0.0;
  double distance = 0.0;
};

/// What an event changes.
struct ARMPLAN_API EventEffect {
  /// SenseCloud: a depth scan integrated into the occupancy obstacle `target` (integrateScan).
  enum class Kind {
    AddObstacle,
    MoveObstacle,
    ResizeObstacle,
    RemoveObstacle,
    AddHazard,
    SenseCloud
  };
  Kind kind = Kind::AddObstacle;
  std::string target;                       ///< obstacle name (move, resize, remove)
  Obstacle obstacle;                        ///< the new obstacle (add)
  std::optional<Eigen::Vector3d> xyz;       ///< new position (move) [m]
  std::optional<Eigen::Matrix3d> rotation;  ///< new orientation (move)
  // Resize: new dimensions where given, or a uniform scale of all of them.
  std::optional<Eigen::Vector3d> size;
  std::optional<double> radius, length, height, scale;
  HazardZone hazard;  ///< the new zone (add_hazard)
  // sense_cloud: the scan's returns and the sensor origin (world [m]), and its range [m].
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double max_range = std::numeric_limits<double>::infinity();
};

struct ARMPLAN_API Event {
  std::string name;
  EventTrigger trigger;
  EventEffect effect;
  std::string location;  ///< "file:line:col" of the event in the scenario
};

/// Output switches.
struct ARMPLAN_API OutputOptions {
  bool plots = true;          ///< workspace.svg, joints.svg, energy.svg
  bool trajectory = true;     ///< trajectory.csv (re-simulates the executed edges with traces)
  bool roadmap_json = false;  ///< roadmap.json
  bool viewer = true;         ///< view.html (a self-contained 3-D viewer of the run)
};

/// A validated scenario.
/// How the executed motion is made from the planned route.
enum class TrajectoryMode {
  Smooth,      ///< the trajectory stage: one smooth trajectory per leg (trajectory_stage.hpp)
  RestToRest,  ///< the roadmap's edges, the arm stopping at every node
};

/// The `trajectory` section.
struct ARMPLAN_API TrajectorySpec {
  TrajectoryMode mode = TrajectoryMode::Smooth;
  double time_weight = 0.0;  ///< w_T [J/s] of the stage's objective E + w_T·T
};

struct ARMPLAN_API Scenario {
  std::string name = "scenario";
  std::string description;
  std::string source;  ///< file name used in messages
  RobotSpec robot;
  std::vector<MotorParams> motors;
  ControllerParams controller;
  SimulationParams simulation;
  bool energy = true;  ///< simulate edge energies (else costs use length and time only)
  World world;
  CheckerOptions collision;
  PrmParams roadmap;
  std::optional<std::string> roadmap_file;  ///< cache: load if present and fresh, else build+save
  CostWeights costs;
  Target start, goal;
  PlannerKind planner = PlannerKind::MPDStarLite;
  bool energy_heuristic = true;  ///< consistent energy bound (else zero heuristic)
  std::vector<Event> events;
  OutputOptions outputs;
  TrajectorySpec trajectory;
  /// "file:line:col" of named fields ("start", "goal", "simulation.dt", "roadmap.file", ...)
  /// for errors found after parsing.
  std::map<std::string, std::string> locations;

  /// "file:line:col: field: " prefix for a message about `field` (falls back to the file).
  [[nodiscard]] std::string where(const std::string& field) const;
};

/// Parses and validates YAML text; `source` names it in messages (e.g. the file path).
[[nodiscard]] ARMPLAN_API Scenario parseScenario(std::string_view yaml, const std::string& source);

/// Reads and parses a scenario file.
[[nodiscard]] ARMPLAN_API Scenario loadScenario(const std::string& path);

/// The default scenario's YAML (embedded in the library; scenarios/default.yaml).
[[nodiscard]] ARMPLAN_API std::string_view defaultScenarioYaml();

/// Planner by name: "mpdstar", "dstar", "astar".
[[nodiscard]] ARMPLAN_API PlannerKind plannerFromName(std::string_view name);
[[nodiscard]] ARMPLAN_API const char* plannerName(PlannerKind kind);

}  // namespace armplan
