// Batched RNEA: the recursion of dynamics.cpp (rneaOnFrames on forwardKinematics' frames) with
// every scalar replaced by kLanes lanes. Each loop over the lanes is straight-line code on
// arrays, which the compiler vectorises.
#include "dynamics_batch.hpp"

#include <cmath>
#include <cstddef>
#include <type_traits>

#include "../util/lane_kernel.hpp"
#include "../util/tanh.hpp"
#include "armplan/robot/sincos.hpp"

namespace armplan::detail {
namespace {

constexpr int L = kLanes;

// The lane loops read and write distinct rows of the workspace: no dependence between lanes.
#if defined(__clang__)
// A hint, not a demand: where clang keeps a lane loop scalar (the baseline clone of a loop it
// vectorises for AVX2, say) it need not warn.
#pragma clang diagnostic ignored "-Wpass-failed"
#define ARMPLAN_LANES _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define ARMPLAN_LANES _Pragma("GCC ivdep")
#else
#define ARMPLAN_LANES
#endif

/// sin and cos of x[l] for every lane: sinCos' polynomial with its quadrant switch as selects
/// (so the lane loop vectorises); lanes outside its range fall back to sinCos itself.
ARMPLAN_LANE_INLINE void sinCosLanes(const double* x, double* s_out, double* c_out) {
  constexpr double kRound = 6755399441055744.0;  // 1.5·2^52
  bool wide = false;
  ARMPLAN_LANES
  for (int l = 0; l < L; ++l) {
    const detail::SinCosReduced red = detail::sinCosReduced(x[l]);
    const double s = red.s, c = red.c, k = red.k;
    // The quadrant k mod 4 as r = k − 4·round(k/4) in {−2, ..., 2} (double compares only:
    // baseline SSE2 has no 64-bit integer compare).
    const double r4 = k - 4.0 * ((0.25 * k + kRound) - kRound);
    const bool odd = std::abs(r4) == 1.0, two = std::abs(r4) == 2.0;
    const double ss = odd ? c : s;  // quadrants 1, 3 swap
    const double cc = odd ? s : c;
    s_out[l] = (two || r4 == -1.0) ? -ss : ss;  // 2, 3: sin negative
    c_out[l] = (two || r4 == 1.0) ? -cc : cc;   // 1, 2: cos negative
  }
  ARMPLAN_LANES
  for (int l = 0; l < L; ++l) wide |= !(std::abs(x[l]) < 1e5);
  if (!wide) return;
  for (int l = 0; l < L; ++l) {
    const SinCos sc = sinCos(x[l]);
    s_out[l] = sc.s;
    c_out[l] = sc.c;
  }
}

/// One link of the outward recursion: the joint axis z (frame i's third column), the frame
/// origins before and after the link, the joint's q̇ and q̈, the inner link's ω, ω̇ and origin
/// acceleration, and this link's, written.
struct OutwardLanes {
  const double *z, *o_in, *o_out, *qd, *qdd, *w_in, *dw_in, *a_in;
  double *w, *dw, *a;
};

template <bool kRevolute>
ARMPLAN_LANE_INLINE void outwardStep(const OutwardLanes& s) {
  const double* __restrict Z = s.z;
  const double* __restrict op = s.o_in;
  const double* __restrict on = s.o_out;
  const double* __restrict qd = s.qd;
  const double* __restrict qdd = s.qdd;
  const double* __restrict wi = s.w_in;
  const double* __restrict dwi = s.dw_in;
  const double* __restrict ai = s.a_in;
  double* __restrict w = s.w;
  double* __restrict dw = s.dw;
  double* __restrict a = s.a;
  ARMPLAN_LANES
  for (int l = 0; l < L; ++l) {
    const double zx = Z[l], zy = Z[L + l], zz = Z[2 * L + l];
    const double px = on[l] - op[l], py = on[L + l] - op[L + l], pz = on[2 * L + l] - op[2 * L + l];
    double wx = wi[l], wy = wi[L + l], wz = wi[2 * L + l];
    double dwx = dwi[l], dwy = dwi[L + l], dwz = dwi[2 * L + l];
    const double wzx = wy * zz - wz * zy, wzy = wz * zx - wx * zz, wzz = wx * zy - wy * zx;  // ω×z
    if constexpr (kRevolute) {
      dwx += qdd[l] * zx + qd[l] * wzx;
      dwy += qdd[l] * zy + qd[l] * wzy;
      dwz += qdd[l] * zz + qd[l] * wzz;
      wx += qd[l] * zx;
      wy += qd[l] * zy;
      wz += qd[l] * zz;
    }
    // ω̇ × p + ω × (ω × p)
    const double wpx = wy * pz - wz * py, wpy = wz * px - wx * pz, wpz = wx * py - wy * px;
    double ax = (dwy * pz - dwz * py) + (wy * wpz - wz * wpy);
    double ay = (dwz * px - dwx * pz) + (wz * wpx - wx * wpz);
    double az = (dwx * py - dwy * px) + (wx * wpy - wy * wpx);
    if constexpr (!kRevolute) {
      ax += 2.0 * qd[l] * wzx + qdd[l] * zx;
      ay += 2.0 * qd[l] * wzy + qdd[l] * zy;
      az += 2.0 * qd[l] * wzz + qdd[l] * zz;
    }
    w[l] = wx, w[L + l] = wy, w[2 * L + l] = wz;
    dw[l] = dwx, dw[L + l] = dwy, dw[2 * L + l] = dwz;
    a[l] = ai[l] + ax, a[L + l] = ai[L + l] + ay, a[2 * L + l] = ai[2 * L + l] + az;
  }
}

}  // namespace

DynamicsBatch::DynamicsBatch(std::vector<double>& storage, int dof) : n(dof) {
  const auto rows = static_cast<size_t>(9 * (dof + 1) + 3 * (dof + 1) + 4 * 3 * dof);
  if (storage.size() < rows * L) storage.resize(rows * L);
  double* p = storage.data();
  auto take = [&p](int count) {
    double* at = p;
    p += static_cast<ptrdiff_t>(count) * L;
    return at;
  };
  R = take(9 * (dof + 1));
  o = take(3 * (dof + 1));
  com = take(3 * dof);
  w = take(3 * dof);
  dw = take(3 * dof);
  a = take(3 * dof);
}

ARMPLAN_LANE_KERNEL void batchInverseDynamics(const RobotModel& model, DynamicsBatch& ws,
                                              const double* q, const double* qd, const double* qdd,
                                              double* tau, const DynamicsTerms& terms) {
  const int n = ws.n;
  auto lanes = [](double* v, int row) { return v + row * L; };
  // Forward kinematics: R_i = R_{i−1}·Rz(θ)·Rx(α), o_i = o_{i−1} + shift in the turned frame.
  {
    const Eigen::Matrix3d& R0 = model.base().linear();
    const Eigen::Vector3d& o0 = model.base().translation();
    for (int e = 0; e < 9; ++e) ARMPLAN_LANES
    for (int l = 0; l < L; ++l) ws.R[e * L + l] = R0.data()[e];
    for (int c = 0; c < 3; ++c) ARMPLAN_LANES
    for (int l = 0; l < L; ++l) ws.o[c * L + l] = o0[c];
  }
  for (int i = 0; i < n; ++i) {
    const JointSpec& j = model.joint(i);
    const bool revolute = j.type == JointType::Revolute;
    const double th0 = model.thetaOffset(i), ca = model.cosAlpha(i), sa = model.sinAlpha(i);
    const Eigen::Vector3d& shift = model.shift(i);
    const Eigen::Vector3d& bc = model.body(i).com;
    const double* qi = q + i * L;
    alignas(16) double theta[L], st[L], ct[L];
    // θ = q + θ₀ and d = shift_z (revolute) or θ = θ₀ and d = q + shift_z (prismatic).
    const double on_theta = revolute ? 1.0 : 0.0, on_d = 1.0 - on_theta;
    ARMPLAN_LANES
    for (int l = 0; l < L; ++l) theta[l] = on_theta * qi[l] + th0;
    sinCosLanes(theta, st, ct);
    const double* __restrict Rp = lanes(ws.R, 9 * i);
    double* __restrict Rn = lanes(ws.R, 9 * (i + 1));
    const double* __restrict op = lanes(ws.o, 3 * i);
    double* __restrict on = lanes(ws.o, 3 * (i + 1));
    double* __restrict cm = lanes(ws.com, 3 * i);
    const double sx = shift.x(), sy = shift.y(), sz = shift.z();
    const double bx = bc.x(), by = bc.y(), bz = bc.z();
    // Row r of the new frame: x = ct·p0 + st·p1 and y = ct·p1 − st·p0 from the parent's
    // columns p0, p1, p2; R_n = [x, ca·y + sa·p2, ca·p2 − sa·y].
    for (int r = 0; r < 3; ++r) {
      const double* __restrict p0 = Rp + r * L;
      const double* __restrict p1 = Rp + (3 + r) * L;
      const double* __restrict p2 = Rp + (6 + r) * L;
      double* __restrict n0 = Rn + r * L;
      double* __restrict n1 = Rn + (3 + r) * L;
      double* __restrict n2 = Rn + (6 + r) * L;
      const double* __restrict o_in = op + r * L;
      double* __restrict o_out = on + r * L;
      ARMPLAN_LANES
      for (int l = 0; l < L; ++l) {
        const double x = ct[l] * p0[l] + st[l] * p1[l];
        const double y = ct[l] * p1[l] - st[l] * p0[l];
        const double d = on_d * qi[l] + sz;
        n0[l] = x;
        n1[l] = ca * y + sa * p2[l];
        n2[l] = ca * p2[l] - sa * y;
        o_out[l] = o_in[l] + sx * x + d * p2[l] + sy * y;
      }
    }
    for (int r = 0; r < 3; ++r) {
      const double* __restrict n0 = Rn + r * L;
      const double* __restrict n1 = Rn + (3 + r) * L;
      const double* __restrict n2 = Rn + (6 + r) * L;
      const double* __restrict o_out = on + r * L;
      double* __restrict c = cm + r * L;
      ARMPLAN_LANES
      for (int l = 0; l < L; ++l) c[l] = o_out[l] + (n0[l] * bx + n1[l] * by + n2[l] * bz);
    }
  }
  // Outward: ω, ω̇ and the origin acceleration (gravity as a base acceleration).
  alignas(16) double base_w[3 * L], base_a[3 * L];
  const Eigen::Vector3d g =
      terms.gravity ? Eigen::Vector3d(-model.gravity()) : Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) ARMPLAN_LANES
  for (int l = 0; l < L; ++l) {
    base_w[c * L + l] = 0.0;
    base_a[c * L + l] = g[c];
  }
  for (int i = 0; i < n; ++i) {
    const double* w_in = i == 0 ? base_w : lanes(ws.w, 3 * (i - 1));
    const double* dw_in = i == 0 ? base_w : lanes(ws.dw, 3 * (i - 1));
    const double* a_in = i == 0 ? base_a : lanes(ws.a, 3 * (i - 1));
    const OutwardLanes lanes_i{lanes(ws.R, 9 * i + 6),
                               lanes(ws.o, 3 * i),
                               lanes(ws.o, 3 * (i + 1)),
                               qd + i * L,
                               qdd + i * L,
                               w_in,
                               dw_in,
                               a_in,
                               lanes(ws.w, 3 * i),
                               lanes(ws.dw, 3 * i),
                               lanes(ws.a, 3 * i)};
    if (model.joint(i).type == JointType::Revolute)
      outwardStep<true>(lanes_i);
    else
      outwardStep<false>(lanes_i);
  }
  // Inward: force f and moment m (about the current joint's origin) of everything outboard.
  alignas(16) double F[3][L], M[3][L];
  for (int c = 0; c < 3; ++c) ARMPLAN_LANES
  for (int l = 0; l < L; ++l) F[c][l] = M[c][l] = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    const JointSpec& js = model.joint(i);
    const bool revolute = js.type == JointType::Revolute;
    const RigidBodyInertia& b = model.body(i);
    const Eigen::Matrix3d& Ib = b.inertia;
    const double mass = b.mass;
    const double armature = terms.armature ? js.armature : 0.0;
    const double* Rl = lanes(ws.R, 9 * (i + 1));
    const double* Z = lanes(ws.R, 9 * i + 6);
    const double* oo = lanes(ws.o, 3 * (i + 1));
    const double* oi = lanes(ws.o, 3 * i);
    const double* cm = lanes(ws.com, 3 * i);
    const double* w = lanes(ws.w, 3 * i);
    const double* dw = lanes(ws.dw, 3 * i);
    const double* a = lanes(ws.a, 3 * i);
    const double* qddi = qdd + i * L;
    double* taui = tau + i * L;
    auto step = [&, Rl, Z, oo, oi, cm, w, dw, a, qddi, taui](auto kind) ARMPLAN_LANE_LAMBDA {
      constexpr bool kRevolute = decltype(kind)::value;
      ARMPLAN_LANES
      for (int l = 0; l < L; ++l) {
        const double wx = w[l], wy = w[L + l], wz = w[2 * L + l];
        const double dwx = dw[l], dwy = dw[L + l], dwz = dw[2 * L + l];
        const double cx = cm[l], cy = cm[L + l], cz = cm[2 * L + l];
        const double ox = oo[l], oy = oo[L + l], oz = oo[2 * L + l];
        const double ix = oi[l], iy = oi[L + l], iz = oi[2 * L + l];
        // Acceleration of the centre of mass and Newton's F = m·a_c.
        const double rx = cx - ox, ry = cy - oy, rz = cz - oz;
        const double wrx = wy * rz - wz * ry, wry = wz * rx - wx * rz, wrz = wx * ry - wy * rx;
        const double acx = a[l] + (dwy * rz - dwz * ry) + (wy * wrz - wz * wry);
        const double acy = a[L + l] + (dwz * rx - dwx * rz) + (wz * wrx - wx * wrz);
        const double acz = a[2 * L + l] + (dwx * ry - dwy * rx) + (wx * wry - wy * wrx);
        const double Fx = mass * acx, Fy = mass * acy, Fz = mass * acz;
        // Euler's equation in the link frame: N = R (I ω̇_b + ω_b × I ω_b).
        double Rm[9];
        for (int e = 0; e < 9; ++e) Rm[e] = Rl[e * L + l];
        const double wb[3] = {Rm[0] * wx + Rm[1] * wy + Rm[2] * wz,
                              Rm[3] * wx + Rm[4] * wy + Rm[5] * wz,
                              Rm[6] * wx + Rm[7] * wy + Rm[8] * wz};
        const double dwb[3] = {Rm[0] * dwx + Rm[1] * dwy + Rm[2] * dwz,
                               Rm[3] * dwx + Rm[4] * dwy + Rm[5] * dwz,
                               Rm[6] * dwx + Rm[7] * dwy + Rm[8] * dwz};
        const double* I = Ib.data();
        const double Iw[3] = {I[0] * wb[0] + I[3] * wb[1] + I[6] * wb[2],
                              I[1] * wb[0] + I[4] * wb[1] + I[7] * wb[2],
                              I[2] * wb[0] + I[5] * wb[1] + I[8] * wb[2]};
        const double nb[3] = {
            (I[0] * dwb[0] + I[3] * dwb[1] + I[6] * dwb[2]) + (wb[1] * Iw[2] - wb[2] * Iw[1]),
            (I[1] * dwb[0] + I[4] * dwb[1] + I[7] * dwb[2]) + (wb[2] * Iw[0] - wb[0] * Iw[2]),
            (I[2] * dwb[0] + I[5] * dwb[1] + I[8] * dwb[2]) + (wb[0] * Iw[1] - wb[1] * Iw[0])};
        const double Nx = Rm[0] * nb[0] + Rm[3] * nb[1] + Rm[6] * nb[2];
        const double Ny = Rm[1] * nb[0] + Rm[4] * nb[1] + Rm[7] * nb[2];
        const double Nz = Rm[2] * nb[0] + Rm[5] * nb[1] + Rm[8] * nb[2];
        // m += (o_out − o_in) × f + N + (c − o_in) × F; f += F.
        const double dx = ox - ix, dy = oy - iy, dz = oz - iz;
        const double ex = cx - ix, ey = cy - iy, ez = cz - iz;
        double fx = F[0][l], fy = F[1][l], fz = F[2][l];
        M[0][l] += (dy * fz - dz * fy) + Nx + (ey * Fz - ez * Fy);
        M[1][l] += (dz * fx - dx * fz) + Ny + (ez * Fx - ex * Fz);
        M[2][l] += (dx * fy - dy * fx) + Nz + (ex * Fy - ey * Fx);
        fx += Fx, fy += Fy, fz += Fz;
        F[0][l] = fx, F[1][l] = fy, F[2][l] = fz;
        const double zx = Z[l], zy = Z[L + l], zz = Z[2 * L + l];
        double t = 0.0;
        if constexpr (kRevolute)
          t = zx * M[0][l] + zy * M[1][l] + zz * M[2][l];
        else
          t = zx * fx + zy * fy + zz * fz;
        taui[l] = t + armature * qddi[l];
      }
    };
    if (revolute)
      step(std::true_type{});
    else
      step(std::false_type{});
    if (terms.friction) {
      const double* qdi = qd + i * L;
      const double eps = model.spec().coulomb_epsilon;
      ARMPLAN_LANES
      for (int l = 0; l < L; ++l) {
        double f = js.viscous_friction * qdi[l];
        if (js.coulomb_friction > 0.0) f += js.coulomb_friction * tanhOneExp(qdi[l] / eps);
        taui[l] += f;
      }
    }
  }
}

}  // namespace armplan::detail
