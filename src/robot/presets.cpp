// Preset robots: planar arms, PUMA 560, UR5e, a generic 7-DoF arm.
#include "armplan/robot/presets.hpp"

#include <array>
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
  // Links that touch in >= 99 % of random configurations with 5 cm of padding (about the
  // roadmap's at the default resolution), found by allowedCollisionPairs: the forearm with the
  // spherical wrist's links.
  spec.allowed_collisions = {{1, 3}, {3, 5}};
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
  // Links that touch in >= 99 % of random configurations with 5 cm of padding, found by
  // allowedCollisionPairs: each link with the one after its neighbour (short offset links).
  spec.allowed_collisions = {{0, 2}, {2, 4}, {4, 6}};
  return spec;
}

RobotSpec ur5e() {
  // Universal Robots' published DH rows, link masses and centres of mass (in the DH frames);
  // inertias of uniform solid cylinders of each link's mass, radius r and length L about `axis`
  // (the published table gives none). scripts/make_ur5e_urdf.py writes the same arm as URDF.
  struct Row {
    double a, d, alpha, m;
    Eigen::Vector3d com;
    double r, L;
    Eigen::Vector3d axis;
    double lim, effort;
  };
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  const Row rows[6] = {
      {0, 0.1625, kPi / 2, 3.761, {0, -0.02561, 0.00193}, 0.06, 0.15, y, 2 * kPi, 150},
      {-0.425, 0, 0, 8.058, {0.2125, 0, 0.11336}, 0.06, 0.425, x, 2 * kPi, 150},
      {-0.3922, 0, 0, 2.846, {0.15, 0, 0.0265}, 0.045, 0.3922, x, kPi, 150},
      {0, 0.1333, kPi / 2, 1.37, {0, -0.0018, 0.01634}, 0.045, 0.12, z, 2 * kPi, 28},
      {0, 0.0997, -kPi / 2, 1.3, {0, 0.0018, 0.01634}, 0.045, 0.12, z, 2 * kPi, 28},
      {0, 0.0996, 0, 0.365, {0, 0, -0.001159}, 0.0375, 0.04, z, 2 * kPi, 28},
  };
  RobotSpec spec;
  spec.name = "ur5e";
  spec.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  for (int i = 0; i < 6; ++i) {
    const Row& r = rows[i];
    JointSpec j;
    j.name = std::array<const char*, 6>{
        "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
        "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"}[static_cast<size_t>(i)];
    j.a = r.a;
    j.d = r.d;
    j.alpha = r.alpha;
    j.mass = r.m;
    j.com = r.com;
    j.inertia = solidCylinderInertia(r.m, r.r, r.L, r.axis);
    j.limits.lower = -r.lim;
    j.limits.upper = r.lim;
    j.limits.velocity = kPi;
    j.limits.acceleration = 2.0;
    j.limits.effort = r.effort;
    j.geometry.radius = r.r;
    spec.joints.push_back(j);
  }
  // Links that touch in >= 99 % of random configurations with 5 cm of padding (the
  // roadmap's at the default resolution is about 4 cm), found by allowedCollisionPairs: the
  // forearm with wrists 2 and 3, wrist 1 with wrist 3.
  spec.allowed_collisions = {{2, 4}, {2, 5}, {3, 5}};
  return spec;
}

}  // namespace armplan
