#pragma once
// Helpers of the URDF and mesh file tests: URDF's rpy, poses, numbers as URDF text, files in a
// per-test folder, and the message of an expected armplan::Error.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "armplan/error.hpp"

namespace armplan::test {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

/// URDF's rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll).
inline Matrix3d rpy(const Vector3d& a) {
  return (Eigen::AngleAxisd(a.z(), Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a.y(), Vector3d::UnitY()) * Eigen::AngleAxisd(a.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Isometry3d pose(const Vector3d& xyz, const Vector3d& r) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = rpy(r);
  T.translation() = xyz;
  return T;
}

inline std::string str(const Vector3d& v) {
  std::ostringstream os;
  os.precision(17);
  os << v.x() << " " << v.y() << " " << v.z();
  return os.str();
}

inline std::string tempDir() {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("armplan_urdf_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string expectError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

}  // namespace armplan::test
