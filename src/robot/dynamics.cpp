#include "armplan/robot/dynamics.hpp"

#include <cmath>

#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"

namespace armplan {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline size_t at(int i) { return static_cast<size_t>(i); }

/// Joint-side friction torque F_v q̇ + F_s tanh(q̇/ε).
inline double friction(const RobotModel& model, int i, double qd) {
  const JointSpec& j = model.joint(i);
  double t = j.viscous_friction * qd;
  if (j.coulomb_friction > 0.0) t += j.coulomb_friction * std::tanh(qd / model.spec().coulomb_epsilon);
  return t;
}

/// |d|²·1 − d·dᵀ (parallel-axis term per unit mass).
inline Eigen::Matrix3d shiftTensor(const Eigen::Vector3d& d) {
  Eigen::Matrix3d s = -d * d.transpose();
  s.diagonal().array() += d.squaredNorm();
  return s;
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// Newton-Euler recursion on frames already in `ws` (world coordinates). `gravity` false leaves
/// the base unaccelerated.
void rneaOnFrames(const RobotModel& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& qd,
                  const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau,
                  const DynamicsTerms& terms) {
  const int n = ws.n;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = terms.gravity ? Eigen::Vector3d(-model.gravity()) : Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d z = ws.R[at(i)].col(2);
    const Eigen::Vector3d p = ws.o[at(i) + 1] - ws.o[at(i)];
    if (model.joint(i).type == JointType::Revolute) {
      dw += qdd[i] * z + qd[i] * w.cross(z);
      w += qd[i] * z;
      a += dw.cross(p) + w.cross(w.cross(p));
    } else {
      a += dw.cross(p) + w.cross(w.cross(p)) + (2.0 * qd[i]) * w.cross(z) + qdd[i] * z;
    }
    ws.w[at(i)] = w;
    ws.dw[at(i)] = dw;
    ws.a[at(i)] = a;
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const RigidBodyInertia& b = model.body(i);
    const Eigen::Vector3d& wi = ws.w[at(i)];
    const Eigen::Vector3d r = ws.com[at(i)] - ws.o[at(i) + 1];
    const Eigen::Vector3d ac = ws.a[at(i)] + ws.dw[at(i)].cross(r) + wi.cross(wi.cross(r));
    const Eigen::Vector3d F = b.mass * ac;
    // Euler's equation in link axes: N = R (I_b ω̇_b + ω_b × I_b ω_b).
    const Eigen::Matrix3d& Rl = ws.R[at(i) + 1];
    const Eigen::Vector3d wb = Rl.transpose() * wi, dwb = Rl.transpose() * ws.dw[at(i)];
    const Eigen::Vector3d N = Rl * (b.inertia * dwb + wb.cross(b.inertia * wb));
    // Moment about o_i of everything outboard: m_{i+1} was about o_{i+1}.
    m += (ws.o[at(i) + 1] - ws.o[at(i)]).cross(f) + N + (ws.com[at(i)] - ws.o[at(i)]).cross(F);
    f += F;
    const Eigen::Vector3d z = ws.R[at(i)].col(2);
    double t = model.joint(i).type == JointType::Revolute ? z.dot(m) : z.dot(f);
    if (terms.armature) t += model.joint(i).armature * qdd[i];
    if (terms.friction) t += friction(model, i, qd[i]);
    tau[i] = t;
  }
}

/// CRBA on frames already in `ws` (world inertias included). Composite bodies are accumulated
/// about the world origin (mass M, first moment h = Σ m c, rotational inertia I_O), so no
/// shifting is needed; column j is the spatial force f_j = I_j S_j and D_ij = S_i · f_j.
void crbaOnFrames(const RobotModel& model, Workspace& ws, Eigen::Ref<Eigen::MatrixXd> M,
                  bool with_armature) {
  const int n = ws.n;
  double mc = 0.0;
  Eigen::Vector3d hc = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Ic = Eigen::Matrix3d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const double mi = model.body(i).mass;
    const Eigen::Vector3d& c = ws.com[at(i)];
    mc += mi;
    hc += mi * c;
    Ic += ws.inertia[at(i)] + mi * shiftTensor(c);
    // Spatial motion axis S = [z; o × z] (revolute) or [0; z] (prismatic), and f = I S.
    const Eigen::Vector3d z = ws.R[at(i)].col(2);
    Vec6& S = ws.S[at(i)];
    Vec6& f = ws.U[at(i)];
    if (model.joint(i).type == JointType::Revolute) {
      const Eigen::Vector3d oxz = ws.o[at(i)].cross(z);
      S << z, oxz;
      f << Ic * z + hc.cross(oxz), z.cross(hc) + mc * oxz;
    } else {
      S << Eigen::Vector3d::Zero(), z;
      f << hc.cross(z), mc * z;
    }
  }
  for (int j = 0; j < n; ++j) {
    const Vec6& f = ws.U[at(j)];
    for (int i = 0; i <= j; ++i) {
      const double v = ws.S[at(i)].dot(f);
      M(i, j) = v;
      M(j, i) = v;
    }
    if (with_armature) M(j, j) += model.joint(j).armature;
  }
}

/// In-place Cholesky factorisation (lower triangle) and solve of a small SPD system; returns
/// false if the matrix is not positive definite.
bool choleskySolveInPlace(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> b) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    A(j, j) = d;
    const double inv = 1.0 / d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= A(i, k) * A(j, k);
      A(i, j) = s * inv;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = b[i];
    for (Eigen::Index k = 0; k < i; ++k) s -= A(i, k) * b[k];
    b[i] = s / A(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= A(k, i) * b[k];
    b[i] = s / A(i, i);
  }
  return true;
}

/// Frame-origin velocities, link angular velocities and COM velocities into ws.vo/w/vc.
void velocitiesOnFrames(const RobotModel& model, Workspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  ws.vo[0].setZero();
  for (int i = 0; i < ws.n; ++i) {
    const Eigen::Vector3d z = ws.R[at(i)].col(2);
    if (model.joint(i).type == JointType::Revolute) w += qd[i] * z;
    Eigen::Vector3d v = ws.vo[at(i)] + w.cross(ws.o[at(i) + 1] - ws.o[at(i)]);
    if (model.joint(i).type == JointType::Prismatic) v += qd[i] * z;
    ws.vo[at(i) + 1] = v;
    ws.w[at(i)] = w;
    ws.vc[at(i)] = v + w.cross(ws.com[at(i)] - ws.o[at(i) + 1]);
  }
}

void checkState(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd, const char* fn) {
  checkSize(model, q.size(), fn);
  checkSize(model, qd.size(), fn);
}

}  // namespace

void inverseDynamics(const RobotModel& model, Workspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau,
                     const DynamicsTerms& terms) {
  checkState(model, q, qd, "inverseDynamics");
  checkSize(model, qdd.size(), "inverseDynamics: qdd");
  checkSize(model, tau.size(), "inverseDynamics: tau");
  forwardKinematics(model, ws, q);
  rneaOnFrames(model, ws, qd, qdd, tau, terms);
}

void massMatrix(const RobotModel& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::MatrixXd> M, bool with_armature) {
  checkSize(model, M.rows(), "massMatrix: M rows");
  checkSize(model, M.cols(), "massMatrix: M cols");
  forwardKinematics(model, ws, q);
  worldInertias(model, ws);
  crbaOnFrames(model, ws, M, with_armature);
}

void gravityTorques(const RobotModel& model, Workspace& ws,
                    const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> g) {
  inverseDynamics(model, ws, q, ws.zero, ws.zero, g, {true, false, false});
}

void coriolisTorques(const RobotModel& model, Workspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::VectorXd> c) {
  inverseDynamics(model, ws, q, qd, ws.zero, c, {false, false, false});
}

void coriolisMatrix(const RobotModel& model, Workspace& ws,
                    const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::MatrixXd> C) {
  checkState(model, q, qd, "coriolisMatrix");
  checkSize(model, C.rows(), "coriolisMatrix: C rows");
  checkSize(model, C.cols(), "coriolisMatrix: C cols");
  forwardKinematics(model, ws, q);
  worldInertias(model, ws);
  velocitiesOnFrames(model, ws, qd);
  // C = Σ_k m_k Jvᵀ J̇v + Jwᵀ I J̇w + Jwᵀ [ω]× I Jw, which satisfies C + Cᵀ = Ḋ.
  C.setZero();
  const int n = ws.n;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& c = ws.com[at(k)];
    const Eigen::Vector3d& cd = ws.vc[at(k)];
    ws.Jl.setZero();
    ws.Jdl.setZero();
    for (int j = 0; j <= k; ++j) {
      const Eigen::Vector3d z = ws.R[at(j)].col(2);
      const Eigen::Vector3d wframe = j == 0 ? Eigen::Vector3d::Zero() : ws.w[at(j) - 1];
      const Eigen::Vector3d zd = wframe.cross(z);
      if (model.joint(j).type == JointType::Revolute) {
        const Eigen::Vector3d r = c - ws.o[at(j)];
        ws.Jl.col(j).head<3>() = z.cross(r);
        ws.Jl.col(j).tail<3>() = z;
        ws.Jdl.col(j).head<3>() = zd.cross(r) + z.cross(cd - ws.vo[at(j)]);
        ws.Jdl.col(j).tail<3>() = zd;
      } else {
        ws.Jl.col(j).head<3>() = z;
        ws.Jdl.col(j).head<3>() = zd;
      }
    }
    const double mk = model.body(k).mass;
    const Eigen::Matrix3d& I = ws.inertia[at(k)];
    const Eigen::Matrix3d WI = skew(ws.w[at(k)]) * I;
    const auto Jv = ws.Jl.topRows<3>();
    const auto Jw = ws.Jl.bottomRows<3>();
    C.noalias() += mk * Jv.transpose() * ws.Jdl.topRows<3>();
    ws.T3.noalias() = I * ws.Jdl.bottomRows<3>();
    ws.T3.noalias() += WI * Jw;
    C.noalias() += Jw.transpose() * ws.T3;
  }
}

void forwardDynamicsCRBA(const RobotModel& model, Workspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> qdd) {
  checkState(model, q, qd, "forwardDynamicsCRBA");
  checkSize(model, tau.size(), "forwardDynamicsCRBA: tau");
  checkSize(model, qdd.size(), "forwardDynamicsCRBA: qdd");
  forwardKinematics(model, ws, q);
  rneaOnFrames(model, ws, qd, ws.zero, ws.h, {true, true, false});
  worldInertias(model, ws);
  crbaOnFrames(model, ws, ws.M, true);
  qdd = tau - ws.h;
  if (!choleskySolveInPlace(ws.M, qdd))
    throw Error("forwardDynamicsCRBA: mass matrix is not positive definite (massless chain?)");
}

void forwardDynamics(const RobotModel& model, Workspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& tau,
                        Eigen::Ref<Eigen::VectorXd> qdd) {
  checkState(model, q, qd, "forwardDynamics");
  checkSize(model, tau.size(), "forwardDynamics: tau");
  checkSize(model, qdd.size(), "forwardDynamics: qdd");
  forwardKinematics(model, ws, q);
  worldInertias(model, ws);
  const int n = ws.n;
  // Spatial vectors in world coordinates: motion [ω; v_O], force [n_O; f].
  Vec6 v = Vec6::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d z = ws.R[at(i)].col(2);
    Vec6& S = ws.S[at(i)];
    if (model.joint(i).type == JointType::Revolute) {
      S << z, ws.o[at(i)].cross(z);
    } else {
      S << Eigen::Vector3d::Zero(), z;
    }
    const Vec6 vj = S * qd[i];
    v += vj;
    ws.v6[at(i)] = v;
    const Eigen::Vector3d w = v.head<3>(), vo = v.tail<3>();
    Vec6& c = ws.c6[at(i)];  // v ×m vj
    c << w.cross(vj.head<3>()), w.cross(vj.tail<3>()) + vo.cross(vj.head<3>());
    // Spatial inertia about the world origin.
    const RigidBodyInertia& b = model.body(i);
    const Eigen::Vector3d& p = ws.com[at(i)];
    const Eigen::Matrix3d P = skew(p);
    Mat6& I6 = ws.IA[at(i)];
    I6.topLeftCorner<3, 3>() = ws.inertia[at(i)] + b.mass * shiftTensor(p);
    I6.topRightCorner<3, 3>() = b.mass * P;
    I6.bottomLeftCorner<3, 3>() = -b.mass * P;
    I6.bottomRightCorner<3, 3>() = b.mass * Eigen::Matrix3d::Identity();
    const Vec6 Iv = I6 * v;
    Vec6& pa = ws.pA[at(i)];  // v ×* (I v)
    pa << w.cross(Iv.head<3>()) + vo.cross(Iv.tail<3>()), w.cross(Iv.tail<3>());
  }
  for (int i = n - 1; i >= 0; --i) {
    const Vec6& S = ws.S[at(i)];
    ws.U[at(i)].noalias() = ws.IA[at(i)] * S;
    const double D = S.dot(ws.U[at(i)]) + model.joint(i).armature;
    ws.Dinv[at(i)] = 1.0 / D;
    ws.u[at(i)] = tau[i] - friction(model, i, qd[i]) - S.dot(ws.pA[at(i)]);
    if (i > 0) {
      const Vec6& Ui = ws.U[at(i)];
      Mat6 Ia = ws.IA[at(i)];
      Ia.noalias() -= (ws.Dinv[at(i)] * Ui) * Ui.transpose();
      ws.pA[at(i) - 1].noalias() += ws.pA[at(i)] + Ia * ws.c6[at(i)] + (ws.u[at(i)] * ws.Dinv[at(i)]) * Ui;
      ws.IA[at(i) - 1] += Ia;
    }
  }
  Vec6 acc;
  acc << Eigen::Vector3d::Zero(), -model.gravity();
  for (int i = 0; i < n; ++i) {
    acc += ws.c6[at(i)];
    const double qddi = (ws.u[at(i)] - ws.U[at(i)].dot(acc)) * ws.Dinv[at(i)];
    qdd[i] = qddi;
    acc += ws.S[at(i)] * qddi;
  }
}

double kineticEnergy(const RobotModel& model, Workspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  checkState(model, q, qd, "kineticEnergy");
  forwardKinematics(model, ws, q);
  worldInertias(model, ws);
  velocitiesOnFrames(model, ws, qd);
  double ke = 0.0;
  for (int i = 0; i < ws.n; ++i) {
    const Eigen::Vector3d& w = ws.w[at(i)];
    ke += model.body(i).mass * ws.vc[at(i)].squaredNorm() + w.dot(ws.inertia[at(i)] * w) +
          model.joint(i).armature * qd[i] * qd[i];
  }
  return 0.5 * ke;
}

}  // namespace armplan
