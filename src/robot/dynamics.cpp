// Rigid-body dynamics: RNEA, CRBA mass matrix, forward dynamics, potential energy.
#include "armplan/robot/dynamics.hpp"

#include <cmath>

#include "../util/tanh.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"

namespace armplan {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline size_t at(int i) {
  return static_cast<size_t>(i);
}

/// Joint-side friction torque F_v q̇ + F_s tanh(q̇/ε).
inline double friction(const RobotModel& model, int i, double qd) {
  const JointSpec& j = model.joint(i);
  double t = j.viscous_friction * qd;
  if (j.coulomb_friction > 0.0)
    t += j.coulomb_friction * detail::tanhOneExp(qd / model.spec().coulomb_epsilon);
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

/// Plain 3-vector for the recursions below: on baseline SSE2, Eigen's Vector3d expressions
/// split every operation into a packet and a scalar lane plus shuffles, about twice the
/// instructions of straight scalar code for the cross-product-heavy Newton-Euler passes.
struct V3 {
  double x, y, z;
  static V3 of(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
  void store(Eigen::Vector3d& v) const { v << x, y, z; }
  V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  V3& operator+=(const V3& o) {
    x += o.x, y += o.y, z += o.z;
    return *this;
  }
  friend V3 operator*(double s, const V3& v) { return {s * v.x, s * v.y, s * v.z}; }
  [[nodiscard]] double dot(const V3& o) const { return x * o.x + y * o.y + z * o.z; }
  [[nodiscard]] V3 cross(const V3& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
};
/// A v for a 3x3 matrix in Eigen's column-major storage.
inline V3 mul(const Eigen::Matrix3d& A, const V3& v) {
  const double* a = A.data();
  return {a[0] * v.x + a[3] * v.y + a[6] * v.z, a[1] * v.x + a[4] * v.y + a[7] * v.z,
          a[2] * v.x + a[5] * v.y + a[8] * v.z};
}
/// Aᵀ v.
inline V3 mulT(const Eigen::Matrix3d& A, const V3& v) {
  const double* a = A.data();
  return {a[0] * v.x + a[1] * v.y + a[2] * v.z, a[3] * v.x + a[4] * v.y + a[5] * v.z,
          a[6] * v.x + a[7] * v.y + a[8] * v.z};
}
inline V3 zAxis(const Eigen::Matrix3d& R) {
  return {R(0, 2), R(1, 2), R(2, 2)};
}

/// Newton-Euler recursion on frames already in `ws` (world coordinates). `gravity` false leaves
/// the base unaccelerated. With `world_inertias` the link inertias in ws.inertia are current
/// (worldInertias ran) and Euler's equation uses them directly; otherwise it rotates into and
/// out of each link frame.
void rneaOnFrames(const RobotModel& model, Workspace& ws,
                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                  const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau,
                  const DynamicsTerms& terms, bool world_inertias = false) {
  const int n = ws.n;
  V3 w{0.0, 0.0, 0.0}, dw{0.0, 0.0, 0.0};
  V3 a = terms.gravity ? V3::of(-model.gravity()) : V3{0.0, 0.0, 0.0};
  V3 o_prev = V3::of(ws.o[0]);
  for (int i = 0; i < n; ++i) {
    const V3 z = zAxis(ws.R[at(i)]);
    const V3 o_next = V3::of(ws.o[at(i) + 1]);
    const V3 p = o_next - o_prev;
    if (model.joint(i).type == JointType::Revolute) {
      dw += qdd[i] * z + qd[i] * w.cross(z);
      w += qd[i] * z;
      a += dw.cross(p) + w.cross(w.cross(p));
    } else {
      a += dw.cross(p) + w.cross(w.cross(p)) + (2.0 * qd[i]) * w.cross(z) + qdd[i] * z;
    }
    w.store(ws.w[at(i)]);
    dw.store(ws.dw[at(i)]);
    a.store(ws.a[at(i)]);
    o_prev = o_next;
  }
  V3 f{0.0, 0.0, 0.0}, m{0.0, 0.0, 0.0};
  V3 o_out = V3::of(ws.o[at(n)]);
  for (int i = n - 1; i >= 0; --i) {
    const RigidBodyInertia& b = model.body(i);
    const V3 wi = V3::of(ws.w[at(i)]), dwi = V3::of(ws.dw[at(i)]);
    const V3 c = V3::of(ws.com[at(i)]);
    const V3 o_in = V3::of(ws.o[at(i)]);
    const V3 r = c - o_out;
    const V3 ac = V3::of(ws.a[at(i)]) + dwi.cross(r) + wi.cross(wi.cross(r));
    const V3 F = b.mass * ac;
    // Euler's equation N = I ω̇ + ω × I ω, in world axes (I = R I_b Rᵀ).
    V3 N;
    if (world_inertias) {
      const Eigen::Matrix3d& I = ws.inertia[at(i)];
      N = mul(I, dwi) + wi.cross(mul(I, wi));
    } else {
      const Eigen::Matrix3d& Rl = ws.R[at(i) + 1];
      const V3 wb = mulT(Rl, wi), dwb = mulT(Rl, dwi);
      N = mul(Rl, mul(b.inertia, dwb) + wb.cross(mul(b.inertia, wb)));
    }
    // Moment about o_i of everything outboard: m_{i+1} was about o_{i+1}.
    m += (o_out - o_in).cross(f) + N + (c - o_in).cross(F);
    f += F;
    const V3 z = zAxis(ws.R[at(i)]);
    double t = model.joint(i).type == JointType::Revolute ? z.dot(m) : z.dot(f);
    if (terms.armature) t += model.joint(i).armature * qdd[i];
    if (terms.friction) t += friction(model, i, qd[i]);
    tau[i] = t;
    o_out = o_in;
  }
}

/// CRBA on frames already in `ws` (world inertias included). Composite bodies are accumulated
/// about the world origin (mass M, first moment h = Σ m c, rotational inertia I_O as its six
/// distinct entries), so no shifting is needed; column j is the spatial force f_j = I_j S_j and
/// D_ij = S_i · f_j. Written in scalars: Eigen's 3-vector expressions on SSE2 cost about twice
/// the instructions here (one packet plus one scalar lane per operation, and temporaries).
void crbaOnFrames(const RobotModel& model, Workspace& ws, Eigen::Ref<Eigen::MatrixXd> M,
                  bool with_armature) {
  const int n = ws.n;
  double mc = 0.0, hx = 0.0, hy = 0.0, hz = 0.0;
  double ixx = 0.0, iyy = 0.0, izz = 0.0, ixy = 0.0, ixz = 0.0, iyz = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    const double m = model.body(i).mass;
    const Eigen::Vector3d& c = ws.com[at(i)];
    const Eigen::Matrix3d& I = ws.inertia[at(i)];
    const double cx = c.x(), cy = c.y(), cz = c.z();
    mc += m;
    hx += m * cx;
    hy += m * cy;
    hz += m * cz;
    // I_O += I_c + m (|c|² 1 − c cᵀ)
    ixx += I(0, 0) + m * (cy * cy + cz * cz);
    iyy += I(1, 1) + m * (cx * cx + cz * cz);
    izz += I(2, 2) + m * (cx * cx + cy * cy);
    ixy += I(0, 1) - m * cx * cy;
    ixz += I(0, 2) - m * cx * cz;
    iyz += I(1, 2) - m * cy * cz;
    // Spatial motion axis S = [z; o × z] (revolute) or [0; z] (prismatic), and f = I S with
    // I = [I_O, [h]×; −[h]×, M·1] about the origin: f = [I_O ω + h × v; M v − h × ω].
    const Eigen::Vector3d& zc = ws.R[at(i)].col(2);
    const double zx = zc.x(), zy = zc.y(), zz = zc.z();
    double wx = 0.0, wy = 0.0, wz = 0.0, vx = zx, vy = zy, vz = zz;
    if (model.joint(i).type == JointType::Revolute) {
      const Eigen::Vector3d& o = ws.o[at(i)];
      wx = zx;
      wy = zy;
      wz = zz;
      vx = o.y() * zz - o.z() * zy;
      vy = o.z() * zx - o.x() * zz;
      vz = o.x() * zy - o.y() * zx;
    }
    double* S = ws.S[at(i)].data();
    double* f = ws.U[at(i)].data();
    S[0] = wx, S[1] = wy, S[2] = wz, S[3] = vx, S[4] = vy, S[5] = vz;
    f[0] = ixx * wx + ixy * wy + ixz * wz + (hy * vz - hz * vy);
    f[1] = ixy * wx + iyy * wy + iyz * wz + (hz * vx - hx * vz);
    f[2] = ixz * wx + iyz * wy + izz * wz + (hx * vy - hy * vx);
    f[3] = mc * vx - (hy * wz - hz * wy);
    f[4] = mc * vy - (hz * wx - hx * wz);
    f[5] = mc * vz - (hx * wy - hy * wx);
  }
  double* Md = M.data();
  const Eigen::Index ld = M.outerStride();
  for (int j = 0; j < n; ++j) {
    const double* f = ws.U[at(j)].data();
    for (int i = 0; i <= j; ++i) {
      const double* S = ws.S[at(i)].data();
      const double v =
          S[0] * f[0] + S[1] * f[1] + S[2] * f[2] + S[3] * f[3] + S[4] * f[4] + S[5] * f[5];
      Md[i + j * ld] = v;
      Md[j + i * ld] = v;
    }
    if (with_armature) Md[j + j * ld] += model.joint(j).armature;
  }
}

/// In-place Cholesky factorisation (lower triangle) and solve of a small SPD system; returns
/// false if the matrix is not positive definite. Raw column-major indexing: the Ref's runtime
/// strides otherwise cost more than the arithmetic at these sizes.
bool choleskySolveInPlace(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> b) {
  const Eigen::Index n = A.rows();
  const Eigen::Index ld = A.outerStride();
  double* L = A.data();
  double* x = b.data();
  auto el = [&](Eigen::Index r, Eigen::Index c) -> double& { return L[r + c * ld]; };
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = el(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= el(j, k) * el(j, k);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    el(j, j) = d;
    const double inv = 1.0 / d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = el(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= el(i, k) * el(j, k);
      el(i, j) = s * inv;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = x[i];
    for (Eigen::Index k = 0; k < i; ++k) s -= el(i, k) * x[k];
    x[i] = s / el(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) s -= el(k, i) * x[k];
    x[i] = s / el(i, i);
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
                         const Eigen::Ref<const Eigen::VectorXd>& tau,
                         Eigen::Ref<Eigen::VectorXd> qdd) {
  checkState(model, q, qd, "forwardDynamicsCRBA");
  checkSize(model, tau.size(), "forwardDynamicsCRBA: tau");
  checkSize(model, qdd.size(), "forwardDynamicsCRBA: qdd");
  forwardKinematics(model, ws, q);
  worldInertias(model, ws);
  rneaOnFrames(model, ws, qd, ws.zero, ws.h, {true, true, false}, true);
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
  forwardDynamicsCRBA(model, ws, q, qd, tau, qdd);
}

void forwardDynamicsABA(const RobotModel& model, Workspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& tau,
                        Eigen::Ref<Eigen::VectorXd> qdd) {
  checkState(model, q, qd, "forwardDynamicsABA");
  checkSize(model, tau.size(), "forwardDynamicsABA: tau");
  checkSize(model, qdd.size(), "forwardDynamicsABA: qdd");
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
      ws.pA[at(i) - 1].noalias() +=
          ws.pA[at(i)] + Ia * ws.c6[at(i)] + (ws.u[at(i)] * ws.Dinv[at(i)]) * Ui;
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
