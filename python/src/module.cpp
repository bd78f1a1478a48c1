// armplan._armplan: the native module behind the `armplan` Python package.
#include "armplan/version.hpp"
#include "bindings.hpp"

namespace nb = nanobind;

NB_MODULE(_armplan, m) {
  m.doc() =
      "Energy-optimal, collision-free motion planning for serial robot arms, with incremental "
      "replanning (the armplan C++ library).";
  // One exception type for the library's errors, carrying its message (file:line:col: field:
  // for scenario files). A subclass of ValueError: every one is a bad argument or input.
  static nb::exception<armplan::Error> error(m, "Error", PyExc_ValueError);
  m.attr("__version__") = ARMPLAN_VERSION_STRING;
  armplan::python::bindRobot(m);
  armplan::python::bindWorld(m);
  armplan::python::bindPlanner(m);
  armplan::python::bindScenario(m);
}
