#include "armplan/robot/presets.hpp"

#include <cmath>

#include "armplan/error.hpp"

namespace armplan {
namespace {
constexpr double kPi = 3.141592653589793;
}

RobotSpec planarArm(const std::vector<double>& lengths, const std::vector<double>& masses,
                    double radius) {
  if (lengths.size() != masses.size())
    throw Error("planarArm: expected " + std::to_string(lengths.size()) + " masses, got " +
                std::to_string(masses.size()));
  RobotSpec spec;
  spec.name = "planar" + std::to_string(lengths.size());
  spec.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  for (size_t i = 0; i < lengths.size(); ++i) {
    JointSpec j;
    j.a = lengths[i];
    j.mass = masses[i];
    j.geometry.radius = radius;
    spec.joints.push_back(j);
  }
  return spec;
}

RobotSpec puma560() {
  struct Row {
    double d, a, alpha, m;
    double r[3];
    double I[3];
    double Jm, G, B, TcP, TcN, lo, hi;
  };
  const Row rows[6] = {
      {0.67183,
       0,
       kPi / 2,
       0,
       {0, 0, 0},
       {0, 0.35, 0},
       2.0e-4,
       -62.6111,
       1.48e-3,
       0.395,
       -0.435,
       -2.7925,
       2.7925},
      {0,
       0.4318,
       0,
       17.4,
       {-0.3638, 0.006, 0.2275},
       {0.13, 0.524, 0.539},
       2.0e-4,
       107.815,
       8.17e-4,
       0.126,
       -0.071,
       -0.7854,
       3.9270},
      {0.15005,
       0.0203,
       -kPi / 2,
       4.8,
       {-0.0203, -0.0141, 0.070},
       {0.066, 0.086, 0.0125},
       2.0e-4,
       -53.7063,
       1.38e-3,
       0.132,
       -0.105,
       -3.9270,
       0.7854},
      {0.4318,
       0,
       kPi / 2,
       0.82,
       {0, 0.019, 0},
       {1.8e-3, 1.3e-3, 1.8e-3},
       3.3e-5,
       76.0364,
       7.12e-5,
       0.0112,
       -0.0169,
       -1.9199,
       2.9671},
      {0,
       0,
       -kPi / 2,
       0.34,
       {0, 0, 0},
       {3.0e-4, 4.0e-4, 3.0e-4},
       3.3e-5,
       71.923,
       8.26e-5,
       0.00926,
       -0.0145,
       -1.7453,
       1.7453},
      {0,
       0,
       0,
       0.09,
       {0, 0, 0.032},
       {1.5e-4, 1.5e-4, 4.0e-5},
       3.3e-5,
       76.686,
       3.67e-5,
       0.00396,
       -0.0105,
       -4.6426,
       4.6426},
  };
  RobotSpec spec;
  spec.name = "puma560";
  spec.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  for (const Row& r : rows) {
    JointSpec j;
    j.d = r.d;
    j.a = r.a;
    j.alpha = r.alpha;
    j.mass = r.m;
    j.com = Eigen::Vector3d(r.r[0], r.r[1], r.r[2]);
    j.inertia = Eigen::Vector3d(r.I[0], r.I[1], r.I[2]).asDiagonal().toDenseMatrix();
    j.armature = r.G * r.G * r.Jm;
    j.viscous_friction = r.G * r.G * r.B;
    j.coulomb_friction = std::abs(r.G) * 0.5 * (r.TcP - r.TcN);
    j.limits.lower = r.lo;
    j.limits.upper = r.hi;
    j.limits.velocity = 2.0;
    j.limits.acceleration = 4.0;
    j.geometry.radius = 0.06;
    spec.joints.push_back(j);
  }
  return spec;
}

Eigen::VectorXd Puma560Poses::qz() {
  return Eigen::VectorXd::Zero(6);
}
Eigen::VectorXd Puma560Poses::qr() {
  Eigen::VectorXd q(6);
  q << 0, kPi / 2, -kPi / 2, 0, 0, 0;
  return q;
}
Eigen::VectorXd Puma560Poses::qs() {
  Eigen::VectorXd q(6);
  q << 0, 0, -kPi / 2, 0, 0, 0;
  return q;
}
Eigen::VectorXd Puma560Poses::qn() {
  Eigen::VectorXd q(6);
  q << 0, kPi / 4, kPi, 0, kPi / 4, 0;
  return q;
}

RobotSpec generic7Dof() {
  // d, a, alpha, mass, radius: shoulder (3), elbow (1), wrist (3).
  struct Row {
    double d, a, alpha, m, r, lim;
  };
  const Row rows[7] = {{0.34, 0, -kPi / 2, 4.0, 0.07, 2.9}, {0, 0, kPi / 2, 4.0, 0.07, 2.0},
                       {0.40, 0, kPi / 2, 3.0, 0.06, 2.9},  {0, 0, -kPi / 2, 2.7, 0.06, 2.0},
                       {0.40, 0, -kPi / 2, 1.7, 0.05, 2.9}, {0, 0, kPi / 2, 1.8, 0.05, 2.0},
                       {0.126, 0, 0, 0.3, 0.04, 3.0}};
  RobotSpec spec;
  spec.name = "generic7";
  spec.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  for (const Row& r : rows) {
    JointSpec j;
    j.d = r.d;
    j.a = r.a;
    j.alpha = r.alpha;
    j.mass = r.m;
    j.geometry.radius = r.r;
    j.limits.lower = -r.lim;
    j.limits.upper = r.lim;
    j.limits.velocity = 1.5;
    j.limits.acceleration = 3.0;
    j.armature = 0.1;
    j.viscous_friction = 0.5;
    spec.joints.push_back(j);
  }
  return spec;
}

}  // namespace armplan
