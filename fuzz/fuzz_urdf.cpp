// libFuzzer harness for the URDF importer: any input must either give a validated robot or
// raise armplan::Error; a crash, a hang, a sanitizer report or any other exception is a bug.
// Mesh file names resolve against a folder that does not exist. Build with scripts/fuzz.sh.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  try {
    const armplan::RobotModel model(
        armplan::parseUrdf(std::string(reinterpret_cast<const char*>(data), size), {}, "fuzz.urdf",
                           "/nonexistent-armplan-fuzz"));
    armplan::Workspace ws(model);
    armplan::forwardKinematics(model, ws, Eigen::VectorXd::Zero(model.dof()));
  } catch (const armplan::Error&) {
  }
  return 0;
}
