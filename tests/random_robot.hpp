#pragma once
// Seeded random serial chains and states for property tests.
#include <Eigen/Core>
#include <random>

#include "armplan/robot/model.hpp"

namespace armplan::test {

/// A matrix with entries uniform in [−1, 1] from `rng`, in column-major order (in place of
/// Eigen's Random(), which draws from std::rand's process-wide state).
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> randomMatrix(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, Rows, Cols> m;
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
  return m;
}

/// A random chain of n joints (some prismatic when `prismatic`), random DH, random explicit or
/// default inertias, random friction and armature, random gravity direction and base pose.
inline RobotSpec randomChain(std::mt19937_64& rng, int n, bool prismatic = true,
                             bool friction = true) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 1.0);
  std::bernoulli_distribution coin(0.5), rare(0.2);
  RobotSpec spec;
  spec.name = "random";
  spec.gravity = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 9.81;
  spec.base = Eigen::Translation3d(u(rng), u(rng), u(rng)) *
              Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
  for (int i = 0; i < n; ++i) {
    JointSpec j;
    j.type = prismatic && rare(rng) ? JointType::Prismatic : JointType::Revolute;
    j.a = 0.5 * u(rng);
    j.alpha = 3.0 * u(rng);
    j.d = 0.5 * u(rng);
    j.offset = 3.0 * u(rng);
    j.mass = 2.0 * pos(rng);
    j.geometry.radius = 0.05 * pos(rng);
    if (coin(rng)) {
      j.com = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
      Eigen::Matrix3d A = randomMatrix<3, 3>(rng);
      j.inertia = 0.05 * (A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity());
    }
    if (friction) {
      j.viscous_friction = 0.5 * pos(rng);
      j.coulomb_friction = 0.2 * pos(rng);
      j.armature = 0.1 * pos(rng);
    }
    spec.joints.push_back(j);
  }
  if (coin(rng)) {
    spec.tool = Eigen::Translation3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)) *
                Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitX());
    spec.payload.mass = pos(rng);
    spec.payload.com = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    spec.payload.inertia = 1e-3 * Eigen::Matrix3d::Identity();
  }
  return spec;
}

/// A random chain given by joint placements (the URDF convention): random origins, rotations
/// and axes (not DH), explicit or default inertias, friction, payload and tool as randomChain.
inline RobotSpec randomPlacementChain(std::mt19937_64& rng, int n, bool prismatic = true,
                                      bool friction = true) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 1.0);
  std::bernoulli_distribution coin(0.5), rare(0.2);
  auto unit = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng) + 1e-3).normalized(); };
  RobotSpec spec = randomChain(rng, n, prismatic, friction);
  spec.name = "random-placements";
  for (JointSpec& j : spec.joints) {
    j.a = j.alpha = j.d = j.offset = 0.0;
    JointPlacement p;
    p.origin = Eigen::Translation3d(0.4 * u(rng), 0.4 * u(rng), 0.4 * u(rng)) *
               Eigen::AngleAxisd(3.0 * u(rng), unit());
    p.axis = (0.5 + pos(rng)) * unit();  // not normalised: the model normalises it
    j.placement = p;
  }
  if (coin(rng))
    spec.tool = Eigen::Translation3d(0.1 * u(rng), 0.2 * u(rng), 0.1 * u(rng)) *
                Eigen::AngleAxisd(u(rng), unit());
  return spec;
}

/// The same robot as the DH spec `dh`, given by joint placements: link i's frame is DH frame
/// i-1 turned by joint i, so joint i+1's placement is DH row i's fixed transform; inertias are
/// moved into those frames explicitly.
inline RobotSpec asPlacements(const RobotSpec& dh) {
  RobotSpec bare = dh;
  bare.payload = Payload{};
  const RobotModel model(bare);
  RobotSpec out = dh;
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    JointSpec& j = out.joints[static_cast<size_t>(i)];
    j.a = j.alpha = j.d = j.offset = 0.0;
    JointPlacement p;
    p.origin = i == 0 ? Eigen::Isometry3d::Identity() : model.jointTransform(i - 1);
    j.placement = p;
    const Eigen::Isometry3d& G = model.jointTransform(i);  // link frame ← DH frame i
    const RigidBodyInertia& b = model.body(i);
    j.com = G * b.com;
    j.inertia = G.linear() * b.inertia * G.linear().transpose();
  }
  out.tool = model.jointTransform(n - 1) * dh.tool;
  return out;
}

inline Eigen::VectorXd randomVector(std::mt19937_64& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace armplan::test
