// Robot models: validation of specs and their errors, presets, link frames.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "armplan/error.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/presets.hpp"

using namespace armplan;

namespace {

std::string errorOf(const RobotSpec& spec) {
  try {
    RobotModel m(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RobotModel, RejectsBadInputNamingJointAndField) {
  RobotSpec base = planarArm({0.4, 0.3, 0.2}, {1.0, 1.0, 1.0});
  {
    RobotSpec s = base;
    s.joints[1].mass = -1.0;
    const std::string e = errorOf(s);
    EXPECT_NE(e.find("joint 2"), std::string::npos) << e;
    EXPECT_NE(e.find("mass"), std::string::npos) << e;
  }
  {
    RobotSpec s = base;
    s.joints[2].com = Eigen::Vector3d::Zero();
    s.joints[2].inertia = Eigen::Vector3d(1.0, -0.5, 1.0).asDiagonal().toDenseMatrix();
    const std::string e = errorOf(s);
    EXPECT_NE(e.find("joint 3"), std::string::npos) << e;
    EXPECT_NE(e.find("inertia"), std::string::npos) << e;
    EXPECT_NE(e.find("positive semidefinite"), std::string::npos) << e;
  }
  {
    RobotSpec s = base;
    Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    I(0, 1) = 0.3;  // not symmetric
    s.joints[0].com = Eigen::Vector3d::Zero();
    s.joints[0].inertia = I;
    EXPECT_NE(errorOf(s).find("symmetric"), std::string::npos);
  }
  {
    RobotSpec s = base;
    s.joints[0].a = std::numeric_limits<double>::quiet_NaN();
    const std::string e = errorOf(s);
    EXPECT_NE(e.find("joint 1"), std::string::npos) << e;
    EXPECT_NE(e.find(": a:"), std::string::npos) << e;
  }
  {
    RobotSpec s = base;
    s.joints[1].name = "elbow";
    s.joints[1].limits.lower = 1.0;
    s.joints[1].limits.upper = -1.0;
    const std::string e = errorOf(s);
    EXPECT_NE(e.find("'elbow'"), std::string::npos) << e;
    EXPECT_NE(e.find("limits"), std::string::npos) << e;
    EXPECT_NE(e.find("inverted"), std::string::npos) << e;
  }
  {
    RobotSpec s = base;
    s.joints[0].limits.velocity = 0.0;
    EXPECT_NE(errorOf(s).find("limits.velocity"), std::string::npos);
  }
  {
    RobotSpec s = base;
    s.gravity.x() = std::numeric_limits<double>::infinity();
    EXPECT_NE(errorOf(s).find("gravity"), std::string::npos);
  }
  {
    RobotSpec s = base;
    s.joints.clear();
    EXPECT_NE(errorOf(s).find("at least one joint"), std::string::npos);
  }
  {
    RobotSpec s = base;
    s.joints[0].inertia = Eigen::Matrix3d::Identity();  // inertia without com
    EXPECT_NE(errorOf(s).find("com"), std::string::npos);
  }
  EXPECT_EQ(errorOf(base), "");
}

TEST(RobotModel, DefaultSolidCylinderInertia) {
  const double m = 2.0, r = 0.05, L = 0.6;
  const RobotModel model(planarArm({L}, {m}, r));
  const RigidBodyInertia& b = model.body(0);
  // COM halfway between frame 0 and frame 1 origins: at -L/2 along x1.
  EXPECT_NEAR(b.com.x(), -L / 2, 1e-15);
  EXPECT_NEAR(b.com.y(), 0.0, 1e-15);
  EXPECT_NEAR(b.inertia(0, 0), 0.5 * m * r * r, 1e-15);                 // axial
  EXPECT_NEAR(b.inertia(1, 1), m * (3 * r * r + L * L) / 12.0, 1e-15);  // transverse
  EXPECT_NEAR(b.inertia(2, 2), m * (3 * r * r + L * L) / 12.0, 1e-15);
  EXPECT_NEAR(b.inertia(0, 1), 0.0, 1e-15);
}

TEST(RobotModel, PayloadMergesIntoLastLink) {
  RobotSpec s = planarArm({0.5, 0.5}, {1.0, 1.0});
  s.tool = Eigen::Translation3d(0.1, 0.0, 0.0) * Eigen::Isometry3d::Identity();
  s.payload.mass = 3.0;
  const RobotModel model(s);
  const RigidBodyInertia& b = model.body(1);
  EXPECT_NEAR(b.mass, 4.0, 1e-15);
  // COM: link at -0.25, payload at +0.1 → (1·-0.25 + 3·0.1)/4.
  EXPECT_NEAR(b.com.x(), (-0.25 + 0.3) / 4.0, 1e-15);
  // Parallel-axis: Izz = I_link + 1·(0.25+c)² + 3·(0.1-c)².
  const double c = b.com.x();
  const double Ilink = 1.0 * (3 * 0.02 * 0.02 + 0.25) / 12.0;
  EXPECT_NEAR(b.inertia(2, 2), Ilink + (0.25 + c) * (0.25 + c) + 3.0 * (0.1 - c) * (0.1 - c),
              1e-14);
}

TEST(RobotModel, LimitsAndSummary) {
  const RobotModel model(puma560());
  EXPECT_EQ(model.dof(), 6);
  EXPECT_NEAR(model.lowerLimits()[1], -0.7854, 1e-12);
  EXPECT_NEAR(model.upperLimits()[2], 0.7854, 1e-12);
  EXPECT_TRUE(model.withinLimits(Puma560Poses::qz()));
  EXPECT_FALSE(model.withinLimits(Puma560Poses::qn()));  // q3 = π is past the upper limit
  EXPECT_NE(model.summary().find("6 DoF"), std::string::npos);
  EXPECT_THROW((void)model.withinLimits(Eigen::VectorXd::Zero(3)), Error);
}
