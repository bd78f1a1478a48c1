// armplan.Scenario and armplan.run_scenario: scenario files loaded and run as `arm_plan run`
// runs them (the same setup, execution and outputs), the summary returned as a dict.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>

#include "armplan/planning/motion_planner.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "bindings.hpp"
#include "robot.hpp"

namespace armplan::python {

namespace {

ExecutionOptions executionOptions(std::optional<std::string> planner,
                                  std::optional<std::uint64_t> seed, std::optional<int> threads) {
  ExecutionOptions o;
  if (planner) o.planner = plannerFromName(*planner);
  o.seed = seed;
  o.threads = threads;
  return o;
}

nb::object parseJson(const std::string& text) {
  return nb::module_::import_("json").attr("loads")(text);
}

}  // namespace

void bindScenario(nb::module_& m) {
  nb::class_<Scenario>(m, "Scenario", "A validated scenario file (docs/scenario.md).")
      .def_static(
          "load",
          [](const std::string& path) {
            nb::gil_scoped_release release;
            return loadScenario(path);
          },
          nb::arg("path"),
          "Reads and validates a scenario; errors name the file, line, column and field.")
      .def_static(
          "parse",
          [](const std::string& yaml, const std::string& source) {
            return parseScenario(yaml, source);
          },
          nb::arg("yaml"), nb::arg("source") = "<python>")
      .def_ro("name", &Scenario::name)
      .def_ro("description", &Scenario::description)
      .def_prop_ro(
          "robot", [](const Scenario& s) { return Robot(s.robot); }, "The scenario's robot.")
      .def_ro("world", &Scenario::world, "The world as initially known.")
      .def(
          "motion_planner",
          [](const Scenario& s, std::optional<std::string> planner,
             std::optional<std::uint64_t> seed, std::optional<int> threads) {
            const ExecutionOptions o = executionOptions(planner, seed, threads);
            nb::gil_scoped_release release;
            return makeMotionPlanner(s, o);
          },
          nb::arg("planner") = nb::none(), nb::arg("seed") = nb::none(),
          nb::arg("threads") = nb::none(),
          "A MotionPlanner over the scenario's roadmap, world, motors and settings (the same "
          "one `arm_plan run` builds), start and goal set.");

  m.def(
      "run_scenario",
      [](const std::string& path, std::optional<std::string> out,
         std::optional<std::string> planner, std::optional<std::uint64_t> seed,
         std::optional<int> threads, bool force) {
        const ExecutionOptions o = executionOptions(planner, seed, threads);
        std::string summary;
        {
          nb::gil_scoped_release release;
          const Scenario s = loadScenario(path);
          std::optional<OutputFolder> folder;
          if (out) {
            folder.emplace(*out, outputFiles(s), force);
            folder->open();
          }
          const auto setup = prepare(s, o);
          const RunResult r = execute(s, *setup, o.planner.value_or(s.planner));
          if (folder) (void)writeOutputs(*folder, s, *setup, r);
          summary = summaryJson(s, *setup, r);
        }
        return parseJson(summary);
      },
      nb::arg("path"), nb::arg("out") = nb::none(), nb::arg("planner") = nb::none(),
      nb::arg("seed") = nb::none(), nb::arg("threads") = nb::none(), nb::arg("force") = false,
      "Runs a scenario file as `arm_plan run` does (roadmap, plan, events, execution) and "
      "returns summary.json as a dict; with `out`, writes every output into that folder "
      "(never overwriting what armplan did not write; `force` replaces an earlier run's).");
}

}  // namespace armplan::python
