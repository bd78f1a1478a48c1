// The collision checker's motion checks: bounds on how far the links move, and the check of a
// straight joint-space motion padded by them.
#include <algorithm>
#include <cmath>
#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "checker_impl.hpp"

namespace armplan {

using namespace detail;  // NOLINT(google-build-using-namespace): the checker's own pieces

double CollisionChecker::linkExtent(int i) const {
  const auto ui = static_cast<size_t>(i);
  return std::max({capsule_radius_[ui], shape_reach_[ui], 0.0});
}

bool CollisionChecker::linkMotionCurvature(const Eigen::Ref<const Eigen::VectorXd>& dq,
                                           std::span<double> curvature) const {
  const int n = model_.dof();
  if (curvature.size() != static_cast<size_t>(n) || dq.size() != n)
    throw Error("linkMotionCurvature: dq and curvature need one entry per joint");
  if (!revolute_) return false;
  // A point p of link i moves as p' = Σ_{j≤i} δ_j z_j × (p − o_j) (z_j, o_j: joint j's axis and
  // origin), so p'' = Σ_j δ_j [z_j' × (p − o_j) + z_j × (p' − o_j')] with |z_j'| ≤ W_{j−1} and
  // |p' − o_j'| ≤ W_{j−1}·A_ij + Σ_{l=j..i} |δ_l|·A_il, where W_{j−1} = Σ_{l<j} |δ_l| and
  // A_ij = link i's extent + Σ_{k=j..i} span_k bounds |p − o_j|.
  // For each i, j from i down to 0 with running sums: A_ij, Σ_{l=j..i} |δ_l|·A_il, and
  // W_{j−1} = W_i − Σ_{l=j..i} |δ_l|.
  double total = 0.0;  // W_i
  for (int i = 0; i < n; ++i) {
    total += std::abs(dq[i]);
    double bound = 0.0, a_ij = linkExtent(i), moved = 0.0, turned = 0.0;
    for (int j = i; j >= 0; --j) {
      const double d = std::abs(dq[j]);
      a_ij += span_[static_cast<size_t>(j)];
      moved += d * a_ij;
      turned += d;
      const double w = std::max(0.0, total - turned);
      bound += d * (2.0 * w * a_ij + moved);
    }
    curvature[static_cast<size_t>(i)] = bound;
  }
  return true;
}

void CollisionChecker::linkMotionRates(const Workspace& robot,
                                       const Eigen::Ref<const Eigen::VectorXd>& dq,
                                       std::span<double> rate,
                                       std::span<const std::uint8_t> links) const {
  const int n = model_.dof();
  if (rate.size() != static_cast<size_t>(n) || dq.size() != n ||
      (!links.empty() && links.size() != static_cast<size_t>(n)))
    throw Error("linkMotionRates: dq, rate and links need one entry per joint");
  // p' = ω_i × p − M_i with ω_i = Σ_{j≤i} δ_j z_j and M_i = Σ_{j≤i} δ_j z_j × o_j: affine in p,
  // so over a capsule its largest at an end of the segment, plus |ω_i| times the radius.
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    const Eigen::Vector3d z = dq[i] * robot.R[ui].col(2);
    omega += z;
    m += z.cross(robot.o[ui]);
    if (!links.empty() && !links[ui]) continue;
    const double spin = omega.norm();
    const double end = (omega.cross(robot.o[ui + 1]) - m).norm();
    double r = 0.0;
    if (capsule_radius_[ui] >= 0.0)
      r = std::max((omega.cross(robot.o[ui]) - m).norm(), end) + spin * capsule_radius_[ui];
    if (shape_reach_[ui] >= 0.0) r = std::max(r, end + spin * shape_reach_[ui]);
    rate[ui] = r;
  }
}

bool CollisionChecker::linkMotionJerk(const Eigen::Ref<const Eigen::VectorXd>& dq,
                                      std::span<double> jerk) const {
  const int n = model_.dof();
  if (jerk.size() != static_cast<size_t>(n) || dq.size() != n)
    throw Error("linkMotionJerk: dq and jerk need one entry per joint");
  if (!revolute_) return false;
  // p(s) = T_0(sδ_0)···T_i(sδ_i) p: its k-th derivative is a sum over k_0 + … + k_i = k of
  // multinomial · Π δ_j^k_j terms whose size is at most the distance of p from the origin of
  // the last joint m with k_m > 0 (twists act as unit cross products), so
  // |p^(k)| ≤ Σ_m A_im (W_m^k − W_{m−1}^k), A_im = extent + Σ_{k=m..i} span_k.
  for (int i = 0; i < n; ++i) {
    double tail = 0.0;  // Σ_{k=m..i} span_k, from m = 0 down as m rises
    for (int m = 0; m <= i; ++m) tail += span_[static_cast<size_t>(m)];
    const double extent = linkExtent(i);
    double bound = 0.0, w_prev = 0.0;
    for (int m = 0; m <= i; ++m) {
      const double w = w_prev + std::abs(dq[m]);
      bound += (extent + tail) * (w * w * w - w_prev * w_prev * w_prev);
      tail -= span_[static_cast<size_t>(m)];
      w_prev = w;
    }
    jerk[static_cast<size_t>(i)] = bound;
  }
  return true;
}

void CollisionChecker::linkMotionTaylor(const Workspace& robot,
                                        const Eigen::Ref<const Eigen::VectorXd>& dq,
                                        std::span<double> rate, std::span<double> accel,
                                        std::span<const std::uint8_t> links) const {
  const int n = model_.dof();
  if (rate.size() != static_cast<size_t>(n) || accel.size() != static_cast<size_t>(n) ||
      dq.size() != n || (!links.empty() && links.size() != static_cast<size_t>(n)))
    throw Error("linkMotionTaylor: dq, rate, accel and links need one entry per joint");
  // Body i's velocity field p' = ω_i × p − M_i and acceleration field
  // p'' = α_i × p + ω_i × p' − N_i, by running sums over the joints: axis z_l and origin o_l
  // ride on body l − 1, so z_l' = ω_{l−1} × z_l and o_l' = ω_{l−1} × o_l − M_{l−1}.
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), nn = Eigen::Vector3d::Zero();
  double turn = 0.0;  // Σ |δ_j|
  int end = n;        // past the last link that gets its bounds
  if (!links.empty())
    while (end > 0 && !links[static_cast<size_t>(end) - 1]) --end;
  for (int i = 0; i < end; ++i) {
    const auto ui = static_cast<size_t>(i);
    const double d = dq[i];
    const Eigen::Vector3d z = robot.R[ui].col(2);
    const Eigen::Vector3d& o = robot.o[ui];
    const Eigen::Vector3d zdot = omega.cross(z);
    const Eigen::Vector3d odot = omega.cross(o) - m;
    alpha += d * zdot;
    nn += d * (zdot.cross(o) + z.cross(odot));
    omega += d * z;
    m += d * z.cross(o);
    turn += std::abs(d);
    if (!links.empty() && !links[ui]) continue;
    auto at = [&](const Eigen::Vector3d& p, double& v, double& a) {
      const Eigen::Vector3d vel = omega.cross(p) - m;
      v = vel.norm();
      a = (alpha.cross(p) + omega.cross(vel) - nn).norm();
    };
    double v_end = 0.0, a_end = 0.0;
    at(robot.o[ui + 1], v_end, a_end);
    double r = 0.0, acc = 0.0;
    if (capsule_radius_[ui] >= 0.0) {
      double v0 = 0.0, a0 = 0.0;
      at(robot.o[ui], v0, a0);
      r = std::max(v0, v_end);  // the padded capsule is its segment's points' ball sum
      acc = std::max(a0, a_end);
    }
    if (shape_reach_[ui] >= 0.0) {
      r = std::max(r, v_end + turn * shape_reach_[ui]);
      acc = std::max(acc, a_end);
    }
    rate[ui] = r;
    accel[ui] = acc;
  }
}

double CollisionChecker::motionBound(const Eigen::Ref<const Eigen::VectorXd>& dq) const {
  double bound = 0.0;
  for (int j = 0; j < model_.dof(); ++j)
    bound += std::abs(dq[j]) *
             (model_.joint(j).type == JointType::Revolute ? reach_[static_cast<size_t>(j)] : 1.0);
  return bound;
}

void CollisionChecker::linkMotionBounds(const Eigen::Ref<const Eigen::VectorXd>& dq,
                                        std::span<double> out) const {
  const int n = model_.dof();
  if (out.size() != static_cast<size_t>(n))
    throw Error("linkMotionBounds: out needs one entry per link");
  // Link i's points lie within its extent + Σ_{k=j..i} span_k of joint j's axis.
  for (int i = 0; i < n; ++i) {
    double bound = 0.0, arm = linkExtent(i);
    for (int j = i; j >= 0; --j) {
      arm += span_[static_cast<size_t>(j)];
      bound += std::abs(dq[j]) * (model_.joint(j).type == JointType::Revolute ? arm : 1.0);
    }
    out[static_cast<size_t>(i)] = bound;
  }
}

int CollisionChecker::checkSegments(const Eigen::Ref<const Eigen::VectorXd>& dq,
                                    double resolution) {
  if (!std::isfinite(resolution) || resolution <= 0.0)
    throw Error("checkMotion: resolution must be finite and > 0");
  const double steps = std::ceil(dq.cwiseAbs().maxCoeff() / resolution - 1e-12);
  if (!(steps <= kMaxCheckSegments))
    throw Error("checkMotion: a motion of " + std::to_string(dq.cwiseAbs().maxCoeff()) +
                " at resolution " + std::to_string(resolution) + " needs more than " +
                std::to_string(kMaxCheckSegments) + " check points");
  return std::max(1, static_cast<int>(steps));
}

void CollisionChecker::certifyAround(CollisionWorkspace& ws, int s, int segments) const {
  CollisionWorkspace::Impl& w = *ws.impl;
  const int n = model_.dof();
  w.slack.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    if (w.first_piece[ui] == w.first_piece[ui + 1]) continue;  // a link without geometry
    Aabb box;
    for (int p = w.first_piece[ui]; p < w.first_piece[ui + 1]; ++p) {
      const fcl::AABBd& b = w.links[static_cast<size_t>(p)]->getAABB();
      box.extend(b.min_);
      box.extend(b.max_);
    }
    double clear2 = std::numeric_limits<double>::infinity();  // squared
    for (const Aabb& o : impl_->obstacle_boxes) {
      if (o.empty()) continue;
      const Eigen::Vector3d gap = (o.lower - box.upper).cwiseMax(box.lower - o.upper).cwiseMax(0.0);
      clear2 = std::min(clear2, gap.squaredNorm());
    }
    w.slack[ui] = std::sqrt(clear2) - 1e-9;
    if (!(w.slack[ui] > 0.0)) return;
  }
  // Intervals certified on either side of s: by the first-order bounds, and where they fall
  // short of the segment's ends, by the third-order ones (ws.robot holds point s).
  const double need = std::max(s, segments - s);
  auto reachOf = [&](bool third) {
    return stepsWithinAllCubic(w.slack, w.step, third, w.rate, w.accel, w.jerk, need);
  };
  double reach = reachOf(false);
  if (w.third_order && reach < need) {
    linkMotionTaylor(ws.robot, w.delta, w.rate, w.accel);
    reach = reachOf(true);
  }
  const int k = static_cast<int>(reach);
  std::fill(w.certified.begin() + std::max(0, s - k),
            w.certified.begin() + std::min(segments, s + k) + 1, std::uint8_t{1});
}

MotionCheck CollisionChecker::checkMotion(CollisionWorkspace& ws,
                                          const Eigen::Ref<const Eigen::VectorXd>& q0,
                                          const Eigen::Ref<const Eigen::VectorXd>& q1,
                                          double resolution, bool check_endpoints,
                                          std::span<Aabb> link_swept) const {
  checkSize(model_, q0.size(), "checkMotion: q0");
  checkSize(model_, q1.size(), "checkMotion: q1");
  if (!std::isfinite(resolution) || resolution <= 0.0)
    throw Error("checkMotion: resolution must be finite and > 0");
  if (!link_swept.empty() && link_swept.size() != static_cast<size_t>(model_.dof()))
    throw Error("checkMotion: link_swept needs one box per link");
  for (Aabb& b : link_swept) b = Aabb{};
  MotionCheck out;
  const Eigen::VectorXd dq = q1 - q0;
  const int segments = checkSegments(dq, resolution);
  out.samples = segments + 1;
  // Check order: endpoints, then midpoints of ever finer intervals (bisection order).
  std::vector<int>& order = ws.impl->order;
  order.clear();
  order.push_back(0);
  order.push_back(segments);
  auto& queue = ws.impl->intervals;
  queue.clear();
  queue.emplace_back(0, segments);
  while (!queue.empty()) {
    const auto [lo, hi] = queue.front();
    queue.pop_front();
    if (hi - lo < 2) continue;
    const int mid = (lo + hi) / 2;
    order.push_back(mid);
    queue.emplace_back(lo, mid);
    queue.emplace_back(mid, hi);
  }
  // Obstacle clearance bounds (worlds of a few obstacles, no self-collision): where link i's
  // box lies c_i from every obstacle's box and link i moves at most step_i per interval, the
  // points within min_i c_i / step_i intervals cannot touch an obstacle and are not tested.
  CollisionWorkspace::Impl& w = *ws.impl;
  const bool bounds = !options_.self_collision && !impl_->obstacle_boxes.empty() &&
                      impl_->obstacle_boxes.size() <= kBoundedObstacles;
  if (bounds) {
    w.certified.assign(static_cast<size_t>(segments) + 1, 0);
    w.step.resize(static_cast<size_t>(model_.dof()));
    w.delta = dq / segments;
    linkMotionBounds(w.delta, w.step);
    w.jerk.resize(w.step.size());
    w.rate.resize(w.step.size());
    w.accel.resize(w.step.size());
    w.third_order = linkMotionJerk(w.delta, w.jerk);
  }
  Eigen::VectorXd q(q0.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const int s = order[k];
    const double t = static_cast<double>(s) / segments;
    q = q0 + t * dq;
    const bool endpoint = s == 0 || s == segments;
    const bool cleared = bounds && w.certified[static_cast<size_t>(s)];
    if (out.valid && (check_endpoints || !endpoint) && !(cleared && model_.withinLimits(q))) {
      ++out.checked;
      if (!model_.withinLimits(q) || inCollision(ws, q)) out.valid = false;
    } else {
      placeLinks(ws, q, true);  // the swept boxes need no contact test here
    }
    // Bounds from the points no bound cleared (a cleared point's would mostly repeat them).
    if (bounds && out.valid && !cleared) certifyAround(ws, s, segments);
    for (size_t i = 0; i < ws.impl->links.size(); ++i) {
      const fcl::AABBd& b = ws.impl->links[i]->getAABB();
      out.swept.extend(b.min_);
      out.swept.extend(b.max_);
      if (!link_swept.empty()) {
        Aabb& l = link_swept[static_cast<size_t>(ws.impl->link_of[i])];
        l.extend(b.min_);
        l.extend(b.max_);
      }
    }
  }
  const double half_step = 0.5 * motionBound(dq / segments);
  out.swept.inflate(half_step);
  for (Aabb& b : link_swept) b.inflate(half_step);
  return out;
}

}  // namespace armplan
