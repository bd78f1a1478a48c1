// Forward kinematics and Jacobians of a serial chain.
#include "armplan/robot/kinematics.hpp"

#include <cmath>
#include <string>

#include "armplan/error.hpp"
#include "armplan/robot/sincos.hpp"

namespace armplan {

Workspace::Workspace(const RobotModel& model) : n(model.dof()) {
  const auto un = static_cast<size_t>(n);
  R.assign(un + 1, Eigen::Matrix3d::Identity());
  o.assign(un + 1, Eigen::Vector3d::Zero());
  vo.assign(un + 1, Eigen::Vector3d::Zero());
  com.assign(un, Eigen::Vector3d::Zero());
  inertia.assign(un, Eigen::Matrix3d::Zero());
  w.assign(un, Eigen::Vector3d::Zero());
  dw = a = f = m = vc = w;
  cmass.assign(un, 0.0);
  ccom = w;
  cinertia = inertia;
  IA.assign(un, Eigen::Matrix<double, 6, 6>::Zero());
  S.assign(un, Eigen::Matrix<double, 6, 1>::Zero());
  v6 = c6 = pA = U = a6 = S;
  Dinv.assign(un, 0.0);
  u.assign(un, 0.0);
  Jl = Eigen::MatrixXd::Zero(6, n);
  Jdl = Eigen::MatrixXd::Zero(6, n);
  T3 = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, n);
  M = Eigen::MatrixXd::Zero(n, n);
  h = Eigen::VectorXd::Zero(n);
  zero = Eigen::VectorXd::Zero(n);
}

namespace {

// Frames 0..frames, and with `com` the COMs of links 0..frames − 1.
template <bool com>
void frames(const RobotModel& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
            int frames) {
  ws.R[0] = model.base().linear();
  ws.o[0] = model.base().translation();
  for (int i = 0; i < frames; ++i) {
    const JointSpec& j = model.joint(i);
    const bool revolute = j.type == JointType::Revolute;
    // DH rows and placements alike: Rz(θ)·[shift]·Rx(α) with θ = q + θ₀ (revolute), and the
    // shift's z component plus q for a prismatic joint.
    const double theta = (revolute ? q[i] : 0.0) + model.thetaOffset(i);
    const Eigen::Vector3d& shift = model.shift(i);
    const double d = revolute ? shift.z() : q[i] + shift.z();
    const SinCos sc = sinCos(theta);
    const double ct = sc.c, st = sc.s;
    const double ca = model.cosAlpha(i), sa = model.sinAlpha(i);
    const Eigen::Matrix3d& Rp = ws.R[static_cast<size_t>(i)];
    Eigen::Matrix3d& Rn = ws.R[static_cast<size_t>(i) + 1];
    // R_i = R_{i-1}·Rz(θ)·Rx(α), column by column.
    const Eigen::Vector3d x = ct * Rp.col(0) + st * Rp.col(1);
    const Eigen::Vector3d y = ct * Rp.col(1) - st * Rp.col(0);
    Rn.col(0) = x;
    Rn.col(1) = ca * y + sa * Rp.col(2);
    Rn.col(2) = ca * Rp.col(2) - sa * y;
    ws.o[static_cast<size_t>(i) + 1] = ws.o[static_cast<size_t>(i)] + shift.x() * x + d * Rp.col(2);
    if (shift.y() != 0.0) ws.o[static_cast<size_t>(i) + 1] += shift.y() * y;
    if constexpr (com) {
      const RigidBodyInertia& b = model.body(i);
      ws.com[static_cast<size_t>(i)].noalias() = ws.o[static_cast<size_t>(i) + 1] + Rn * b.com;
    }
  }
}

}  // namespace

void forwardKinematics(const RobotModel& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkSize(model, q.size(), "forwardKinematics: q");
  frames<true>(model, ws, q, ws.n);
}

void forwardFrames(const RobotModel& model, Workspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& q, int count) {
  checkSize(model, q.size(), "forwardFrames: q");
  if (count < 0 || count > ws.n)
    throw Error("forwardFrames: " + std::to_string(count) + " frames of a " + std::to_string(ws.n) +
                "-joint arm");
  frames<false>(model, ws, q, count);
}

void worldInertias(const RobotModel& model, Workspace& ws) {
  for (int i = 0; i < ws.n; ++i) {
    const Eigen::Matrix3d& Rn = ws.R[static_cast<size_t>(i) + 1];
    const Eigen::Matrix3d& Ib = model.body(i).inertia;
    Eigen::Matrix3d& Iw = ws.inertia[static_cast<size_t>(i)];
    // R·I·Rᵀ using symmetry: A = R·I, then the six distinct entries of A·Rᵀ.
    // Principal-axis inertias (the common case) make A a column scaling of R.
    const Eigen::Matrix3d A = (Ib(0, 1) == 0.0 && Ib(0, 2) == 0.0 && Ib(1, 2) == 0.0)
                                  ? Eigen::Matrix3d(Rn * Ib.diagonal().asDiagonal())
                                  : Eigen::Matrix3d(Rn * Ib);
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) Iw(r, c) = Iw(c, r) = A.row(r).dot(Rn.row(c));
  }
}

Eigen::Isometry3d framePose(const Workspace& ws, int i) {
  if (i < 0 || i > ws.n) throw Error("framePose: frame " + std::to_string(i) + " out of range");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ws.R[static_cast<size_t>(i)];
  T.translation() = ws.o[static_cast<size_t>(i)];
  return T;
}

Eigen::Isometry3d tipPose(const RobotModel& model, const Workspace& ws) {
  return framePose(ws, ws.n) * model.tool();
}

Eigen::Isometry3d tipPose(const RobotModel& model, Workspace& ws,
                          const Eigen::Ref<const Eigen::VectorXd>& q) {
  forwardKinematics(model, ws, q);
  return tipPose(model, ws);
}

void pointJacobian(const RobotModel& model, const Workspace& ws, int frame,
                   const Eigen::Vector3d& point, Eigen::Ref<Matrix6Xd> J) {
  if (frame < 0 || frame > ws.n)
    throw Error("pointJacobian: frame " + std::to_string(frame) + " out of range");
  if (J.cols() != ws.n) checkSize(model, J.cols(), "pointJacobian: J columns");
  const Eigen::Vector3d p =
      ws.o[static_cast<size_t>(frame)] + ws.R[static_cast<size_t>(frame)] * point;
  J.setZero();
  for (int j = 0; j < frame; ++j) {
    const Eigen::Vector3d z = ws.R[static_cast<size_t>(j)].col(2);
    if (model.joint(j).type == JointType::Revolute) {
      J.col(j).head<3>() = z.cross(p - ws.o[static_cast<size_t>(j)]);
      J.col(j).tail<3>() = z;
    } else {
      J.col(j).head<3>() = z;
    }
  }
}

void tipJacobian(const RobotModel& model, const Workspace& ws, Eigen::Ref<Matrix6Xd> J) {
  pointJacobian(model, ws, ws.n, model.tool().translation(), J);
}

double potentialEnergy(const RobotModel& model, const Workspace& ws) {
  double pe = 0.0;
  for (int i = 0; i < ws.n; ++i)
    pe -= model.body(i).mass * model.gravity().dot(ws.com[static_cast<size_t>(i)]);
  return pe;
}

double potentialEnergy(const RobotModel& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  forwardKinematics(model, ws, q);
  return potentialEnergy(model, ws);
}

}  // namespace armplan
