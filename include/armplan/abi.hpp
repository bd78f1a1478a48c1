#pragma once
/// \file
/// Run-time check that a program and the armplan library it runs with agree on the version and
/// on the layout (size and alignment) of every public type, for example after the program was
/// built with other compiler flags (`-march=native`, another compiler, sanitizers).
/// Thread safety: the functions are pure.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "armplan/actuation/controller.hpp"
#include "armplan/actuation/dc_motor.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/collision/aabb.hpp"
#include "armplan/collision/box_tree.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/collision/world.hpp"
#include "armplan/config.hpp"
#include "armplan/error.hpp"
#include "armplan/planning/motion_planner.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/inverse_kinematics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/sincos.hpp"
#include "armplan/robot/workspace.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/search/detail/astar.hpp"
#include "armplan/search/detail/dstar_lite.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"
#include "armplan/search/detail/indexed_heap.hpp"
#include "armplan/search/detail/mpd_star_lite.hpp"
#include "armplan/search/edge_costs.hpp"
#include "armplan/search/graph.hpp"
#include "armplan/search/heuristics.hpp"
#include "armplan/search/planner.hpp"
#include "armplan/search/search_stats.hpp"
#include "armplan/sim/edge_batch.hpp"
#include "armplan/sim/edge_simulator.hpp"
#include "armplan/sim/rk4.hpp"
#include "armplan/version.hpp"

/// Every public class and struct of namespace armplan.
// clang-format off
#define ARMPLAN_PUBLIC_TYPES(X) \
  X(AStarPlanner) X(Aabb) X(AabbF) X(Arc) X(ArcView) X(AttachResult) X(BoxTree)              \
  X(BudgetClock) X(CheckerOptions) X(CollisionChecker) X(CollisionWorkspace)                 \
  X(ControllerParams) X(CostWeights) X(DStarLitePlanner) X(DStarLiteSearch) X(DirectedGraph) X(DynamicsTerms)    \
  X(EdgeCostChange) X(EdgeCosts) X(EdgeEndpoints) X(EdgeEnergies) X(EdgeReference)           \
  X(EdgeResult) X(EdgeSimulator) X(EdgeTrace) X(EdgeWorkspace) X(Error) X(Event)             \
  X(EventEffect) X(EventTrigger) X(ExecutedEdge) X(ExecutionOptions) X(HazardZone) X(Heuristic)              \
  X(IkOptions) X(JointLimits) X(JointSpec) X(LinkGeometry) X(MPDStarLitePlanner)             \
  X(MotionCheck) X(MotorParams) X(NominalEnergy) X(Obstacle) X(OutputFolder) X(OutputOptions) X(PathEdge) \
  X(Payload) X(PlanResult) X(PlantMismatch) X(Planner) X(MotionPlanner) X(PrmParams) X(Puma560Poses) \
  X(QuinticProfile) X(ReplanRecord) X(ReplanStats) X(RigidBodyInertia) X(Roadmap)            \
  X(RoadmapIndex) X(RoadmapRecheck) X(RobotModel) X(RobotSpec) X(RunResult) X(Scenario)      \
  X(SearchBudget) X(SearchStats) X(MotionPlannerOptions) X(Setup) X(SetupHash) X(Shape)            \
  X(SimulationParams) X(SinCos) X(Target) X(Trajectory) X(WorkBudget) X(Workspace) X(World)  \
  X(WorldUpdate)
// clang-format on

namespace armplan {

/// Size and alignment of one public type [bytes].
struct ARMPLAN_API TypeLayout {
  const char* name = "";
  std::size_t size = 0, align = 0;
};

/// The layouts as the library was compiled.
[[nodiscard]] ARMPLAN_API std::span<const TypeLayout> libraryTypeLayouts();

/// The layouts as the calling translation unit sees them.
[[nodiscard]] inline std::vector<TypeLayout> programTypeLayouts() {
#define ARMPLAN_TYPE_LAYOUT_(T) TypeLayout{#T, sizeof(::armplan::T), alignof(::armplan::T)},
  return {ARMPLAN_PUBLIC_TYPES(ARMPLAN_TYPE_LAYOUT_)};
#undef ARMPLAN_TYPE_LAYOUT_
}

/// One line per disagreement between the program and the library: the version, a type's size
/// or alignment, a type missing on either side. Empty when they agree.
[[nodiscard]] inline std::vector<std::string> abiMismatches() {
  std::vector<std::string> out;
  if (std::string(libraryVersion()) != ARMPLAN_VERSION_STRING)
    out.push_back(std::string("version: program ") + ARMPLAN_VERSION_STRING + ", library " +
                  libraryVersion());
  const std::vector<TypeLayout> program = programTypeLayouts();
  const std::span<const TypeLayout> library = libraryTypeLayouts();
  for (const TypeLayout& p : program) {
    const TypeLayout* l = nullptr;
    for (const TypeLayout& c : library)
      if (std::string(c.name) == p.name) l = &c;
    if (!l)
      out.push_back(std::string(p.name) + ": not in the library");
    else if (l->size != p.size || l->align != p.align)
      out.push_back(std::string(p.name) + ": program " + std::to_string(p.size) + " bytes (align " +
                    std::to_string(p.align) + "), library " + std::to_string(l->size) +
                    " bytes (align " + std::to_string(l->align) + ")");
  }
  if (library.size() != program.size())
    out.push_back("the library has " + std::to_string(library.size()) +
                  " public types, the program " + std::to_string(program.size()));
  return out;
}

}  // namespace armplan
