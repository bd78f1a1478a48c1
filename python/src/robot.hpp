#pragma once
// armplan.Robot's C++ side: the immutable model and its scratch workspace.
#include <memory>

#include "armplan/robot/model.hpp"
#include "armplan/robot/workspace.hpp"

namespace armplan::python {

struct Robot {
  explicit Robot(RobotSpec spec);
  std::shared_ptr<const RobotModel> model;
  Workspace ws;  ///< scratch for the calls on this object
  /// Tool poses of `count` configurations (row-major, dof each) as 4 × 4 matrices at `out`.
  void toolPoses(const double* q, size_t count, double* out);
};

}  // namespace armplan::python
