// Incremental re-checks of a roadmap after world changes, hazard zones and edge energies.
#include "armplan/roadmap/roadmap_update.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>

#include "../collision/voxel_blocks.hpp"
#include "../util/parallel.hpp"
#include "../util/sorted_ids.hpp"
#include "armplan/collision/box_tree.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/sim/edge_batch.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Check intervals a point's clearances to a map's cells are tightened for (freeByBounds).
constexpr double kRefineIntervals = 2.0;
using detail::parallelFor;
constexpr auto kRelaxed = std::memory_order_relaxed;

using detail::mergeSorted;
using detail::sortUnique;

/// A sphere that contains an added obstacle [m]; `exact` when it is the obstacle (a sphere).
struct Ball {
  Eigen::Vector3d centre;
  double radius;
  bool exact = false;
};
/// A capsule link's exact clearance to an exact ball below the padding by more than this [m]
/// proves the padded link and the obstacle collide (FCL's sphere–capsule test is closed-form).
constexpr double kProvenMargin = 1e-7;

/// Per link: lower bound on the distance from the unpadded link at the configuration last
/// placed in `ws` (forward kinematics) to the balls: a capsule link as its segment with its
/// radius, a shape link (boxes included) as its shapes' bounding spheres. Cheap: no narrow phase.
/// With `links`, the links with a zero entry (known not to reach the balls) get +∞. With
/// `exact`, it receives the least exact distance over the capsule links and the exact balls (+∞:
/// none), the same lower bound where it is the least, but attained.
void linkClearances(const RobotModel& model, const Workspace& ws, const std::vector<Ball>& balls,
                    double* out, const std::uint8_t* links = nullptr, double* exact = nullptr) {
  if (exact) *exact = kInf;
  for (int i = 0; i < model.dof(); ++i) {
    const auto ui = static_cast<size_t>(i);
    double best = kInf;
    if (links && !links[ui]) {
      out[ui] = best;
      continue;
    }
    const LinkGeometry& g = model.linkGeometry(i);
    if (g.kind == LinkGeometry::Kind::Shapes) {
      for (const Shape& sh : g.shapes) {
        const Eigen::Vector3d c = ws.o[ui + 1] + ws.R[ui + 1] * sh.pose.translation();
        const double r = shapeBoundingRadius(sh);
        for (const Ball& ball : balls)
          best = std::min(best, (c - ball.centre).norm() - r - ball.radius);
      }
    } else {
      const Eigen::Vector3d& a = ws.o[ui];
      const Eigen::Vector3d& b = ws.o[ui + 1];
      const double r = g.radius;
      const Eigen::Vector3d d = b - a;
      const double dd = d.squaredNorm();
      for (const Ball& ball : balls) {
        const double t = dd > 0.0 ? std::clamp((ball.centre - a).dot(d) / dd, 0.0, 1.0) : 0.0;
        const double c = (a + t * d - ball.centre).norm() - r - ball.radius;
        best = std::min(best, c);
        if (exact && ball.exact) *exact = std::min(*exact, c);
      }
    }
    out[ui] = best;
  }
}

/// The smallest of linkClearances: a lower bound on the whole arm's distance to the balls; `exact`
/// as in linkClearances.
double clearanceBound(const RobotModel& model, const Workspace& ws, const std::vector<Ball>& balls,
                      std::vector<double>& scratch, double& exact) {
  scratch.resize(static_cast<size_t>(model.dof()));
  linkClearances(model, ws, balls, scratch.data(), nullptr, &exact);
  return *std::min_element(scratch.begin(), scratch.end());
}

/// Reusable buffers of freeByBounds, one per thread.
struct BoundsScratch {
  Eigen::VectorXd q, dq, delta;
  std::vector<double> clearance, step, curvature, rate, enough, beyond;
  std::vector<double> jerk, accel;  // third-order bounds (linkMotionJerk), with `rate`
  std::vector<std::uint8_t> links;  // per link: its swept box meets an added obstacle
  std::vector<Aabb> within;         // per link: its swept box (empty: not known)
  std::vector<std::pair<int, int>> intervals;
  std::vector<Ball> near;  // the balls an item meets
  std::vector<std::int32_t> hits;
};

/// checkMotion(q0, q1, resolution, false).valid, between two nodes within the joint limits, for
/// the obstacles of `only` (padded) that the motion's link boxes meet, contained in `balls`
/// (the others it cannot touch), when self-collision either is not
/// checked or was free before: the same interior check points, certified in bisection order.
/// At a point where link i's clearance bound exceeds the padding's reach `pad` by c_i, every
/// point within min_i k_i intervals is certified, k_i the intervals over which link i moves
/// less than c_i (the first-order bound, or where it falls short the higher-order one: third
/// order against balls, second order against cells); only points no bound certifies get an
/// exact collision check. A cellsOnly() checker gives the exact answer and
/// the padded links' clearances to its cells at once (CollisionChecker::cellClearances), tight
/// where they decide. A point where a capsule link's exact clearance to an exact ball is below
/// the padding `link_pad` (kProvenMargin) collides without the exact check.
bool freeByBounds(const CollisionChecker& only, CollisionWorkspace& ws,
                  const Eigen::Ref<const Eigen::VectorXd>& q0,
                  const Eigen::Ref<const Eigen::VectorXd>& q1, double resolution,
                  const std::vector<Ball>& balls, double pad, double link_pad, BoundsScratch& sc) {
  const RobotModel& model = only.model();
  const auto n = static_cast<size_t>(model.dof());
  sc.dq = q1 - q0;
  const Eigen::VectorXd& dq = sc.dq;
  const int segments = CollisionChecker::checkSegments(dq, resolution);
  sc.step.resize(n);
  sc.clearance.resize(n);
  sc.enough.resize(n);
  sc.beyond.resize(n);
  const bool cells = only.cellsOnly();
  sc.delta = dq / segments;
  only.linkMotionBounds(sc.delta, sc.step);
  sc.curvature.resize(n);
  sc.rate.resize(n);
  sc.jerk.resize(n);
  sc.accel.resize(n);
  // Higher-order bounds (all joints revolute): the cell tests take the second-order ones
  // (linkMotionCurvature, linkMotionRates), the balls the third-order ones (linkMotionJerk,
  // linkMotionTaylor); both keep their rates in sc.rate.
  const bool higher_order = cells ? only.linkMotionCurvature(sc.delta, sc.curvature)
                                  : only.linkMotionJerk(sc.delta, sc.jerk);
  // How far link i moves over s intervals from the point whose rates are in sc.rate (cells):
  // the first-order bound, or the second-order one where it is smaller.
  auto moves = [&](size_t i, double s) {
    return CollisionChecker::movesWithin(s, sc.step[i], higher_order, sc.rate[i], sc.curvature[i]);
  };
  // The frames the links the bounds take need (link i lies between frames i and i + 1); the
  // cell tests take them all.
  int frames = cells ? model.dof() : 0;
  for (size_t i = 0; i < n; ++i)
    if (sc.links[i]) frames = std::max(frames, static_cast<int>(i) + 1);
  sc.intervals.clear();
  if (segments > 1) sc.intervals.emplace_back(1, segments - 1);
  while (!sc.intervals.empty()) {
    const auto [lo, hi] = sc.intervals.back();
    sc.intervals.pop_back();
    const int m = lo + (hi - lo) / 2;
    sc.q = q0 + (static_cast<double>(m) / segments) * dq;
    forwardFrames(model, ws.robot, sc.q, frames);
    if (higher_order && cells) only.linkMotionRates(ws.robot, sc.delta, sc.rate, sc.links);
    double margin = pad;  // what the clearances must exceed
    double exact = kInf;
    if (cells) {
      // Cells are visited only where the blocks' bound would certify fewer than
      // kRefineIntervals intervals: refining further costs more than the checks it saves.
      // Clearances beyond the interval's far end certify nothing more: cells farther are not
      // visited.
      const double whole = std::max(m - lo, hi - m) + 1.0;
      const double span = std::min(whole, kRefineIntervals);
      for (size_t i = 0; i < n; ++i) {
        sc.enough[i] = moves(i, span) + 1e-9;
        sc.beyond[i] = moves(i, whole) + 2e-9;
      }
      if (only.cellClearances(ws, sc.enough, sc.clearance, sc.links, sc.beyond, sc.within))
        return false;
      margin = 0.0;
    } else {
      linkClearances(model, ws.robot, balls, sc.clearance.data(), sc.links.data(), &exact);
    }
    // Certified intervals on either side of m (-1: none, the point itself not cleared); the
    // clearances become the slacks.
    for (size_t i = 0; i < n; ++i) sc.clearance[i] -= margin + 1e-9;
    const double need = std::max(m - lo, hi - m);  // certifies the whole interval
    // Over the links the bounds take (the others' clearances are +∞): stepsWithinAll.
    auto reachOf = [&](bool higher) {
      if (cells)
        return CollisionChecker::stepsWithinAll(sc.clearance, sc.step, higher, sc.rate,
                                                sc.curvature, 1e9);
      return CollisionChecker::stepsWithinAllCubic(sc.clearance, sc.step, higher, sc.rate, sc.accel,
                                                   sc.jerk, need, sc.links);
    };
    double reach = reachOf(higher_order && cells);
    if (higher_order && !cells && reach >= 0.0 && reach < need) {
      // Where they may certify more: the third-order bounds.
      only.linkMotionTaylor(ws.robot, sc.delta, sc.rate, sc.accel, sc.links);
      reach = reachOf(true);
    }
    int k = 0;
    if (reach < 0.0) {
      if (!cells && (exact < link_pad - kProvenMargin || only.inCollision(ws, sc.q))) return false;
    } else {
      k = static_cast<int>(std::min(reach, 1e9));
    }
    if (m - k - 1 >= lo) sc.intervals.emplace_back(lo, m - k - 1);
    if (m + k + 1 <= hi) sc.intervals.emplace_back(m + k + 1, hi);
  }
  return true;
}

/// An occupancy shape's blocks of cells (voxelBlocks) in the world: each block's box, and the
/// world boxes of its cells, block b's at cells[first[b] … first[b + 1]).
struct WorldBlocks {
  std::vector<Aabb> blocks;
  std::vector<Aabb> cells;
  std::vector<int> first;
};

WorldBlocks occupancyBlocks(const Shape& s) {
  const detail::VoxelBlocks vb = detail::voxelBlocks(s);
  const detail::CellWorldBox cellBox(s);
  WorldBlocks out;
  out.blocks.reserve(static_cast<size_t>(vb.blocks()));
  out.cells.reserve(vb.centres.size());
  out.first.push_back(0);
  for (int k = 0; k < vb.blocks(); ++k) {
    Aabb block;
    for (int c = vb.first[static_cast<size_t>(k)]; c < vb.first[static_cast<size_t>(k) + 1]; ++c) {
      const Aabb cell = cellBox(vb.centres[static_cast<size_t>(c)]);
      block.extend(cell.lower);
      block.extend(cell.upper);
      out.cells.push_back(cell);
    }
    out.blocks.push_back(block);
    out.first.push_back(static_cast<int>(out.cells.size()));
  }
  return out;
}

}  // namespace

RoadmapIndex::RoadmapIndex(const Roadmap& rm) {
  nodes_ = BoxTree(rm.node_box);
  std::vector<Aabb> boxes;
  for (EdgeId e = 0; e < rm.numEdges(); ++e)
    if (e < rm.reverse[static_cast<size_t>(e)]) {
      connection_edge_.push_back(e);
      boxes.push_back(rm.swept[static_cast<size_t>(e)]);
    }
  connections_ = BoxTree(boxes);
}

void RoadmapIndex::nodes(const Aabb& box, std::vector<NodeId>& out) const {
  nodes_.query(box, out);
  for (const auto& [u, b] : extra_nodes_)
    if (b.overlaps(box)) out.push_back(u);
}

void RoadmapIndex::setExtras(const Roadmap& rm, NodeId first_node, EdgeId first_edge) {
  extra_nodes_.clear();
  extra_connections_.clear();
  for (NodeId u = first_node; u < rm.numNodes(); ++u)
    extra_nodes_.emplace_back(u, rm.node_box[static_cast<size_t>(u)]);
  for (EdgeId e = first_edge; e < rm.numEdges(); ++e)
    if (e < rm.reverse[static_cast<size_t>(e)])
      extra_connections_.emplace_back(e, rm.swept[static_cast<size_t>(e)]);
}

void RoadmapIndex::connections(const Aabb& box, std::vector<EdgeId>& out) const {
  const size_t first = out.size();
  connections_.query(box, out);
  for (size_t k = first; k < out.size(); ++k)
    out[k] = connection_edge_[static_cast<size_t>(out[k])];
  for (const auto& [e, b] : extra_connections_)
    if (b.overlaps(box)) out.push_back(e);
}

RoadmapRecheck recheckRegion(Roadmap& rm, const CollisionChecker& checker,
                             const RoadmapIndex& index, const Aabb& region, double resolution,
                             RecheckScope scope, int threads) {
  RoadmapRecheck out;
  const bool added = scope == RecheckScope::Added;
  const bool removed = scope == RecheckScope::Removed;
  // Only the items whose flag can flip in this scope are checked.
  auto wanted = [&](std::uint8_t flag) { return added ? flag != 0 : removed ? flag == 0 : true; };

  tbb::enumerable_thread_specific<CollisionWorkspace> wss(
      [&checker] { return CollisionWorkspace(checker); });
  tbb::enumerable_thread_specific<BoundsScratch> scratch;
  // Added obstacles only: bounding balls of the added shapes give cheap clearance bounds that
  // certify most check points (see freeByBounds); a padded capsule reaches p beyond its link, a
  // padded box √3·p beyond its box (its corners).
  const RobotModel& model = checker.model();
  bool boxes = false;
  for (int j = 0; j < model.dof(); ++j)
    boxes = boxes || model.linkGeometry(j).kind != LinkGeometry::Kind::Capsule;
  const double pad = checker.options().padding * (boxes ? std::sqrt(3.0) : 1.0);
  // Bounds certify obstacle clearance only: with self-collision checks on, they serve where
  // self-collision cannot have changed (additions).
  const bool bounds = added || !checker.options().self_collision;
  std::vector<Ball> balls;
  std::vector<Aabb> ball_box;  // per ball: its obstacle's world box within the region
  // Per ball: the world boxes of the cells its block holds, ball b's at
  // ball_cells[ball_first[b] … ball_first[b + 1]) (none for a shape obstacle).
  std::vector<Aabb> ball_cells;
  std::vector<int> ball_first{0};
  if (bounds)
    for (const Obstacle& o : checker.world().obstacles) {
      // `cells_end`: where the ball's cells end in ball_cells.
      auto add = [&](const Aabb& b, const Ball& ball, size_t cells_end) {
        balls.push_back(ball);
        ball_box.push_back({b.lower.cwiseMax(region.lower), b.upper.cwiseMin(region.upper)});
        ball_first.push_back(static_cast<int>(cells_end));
      };
      if (o.shape.kind == Shape::Kind::Occupancy) {
        WorldBlocks wb = occupancyBlocks(o.shape);
        const size_t offset = ball_cells.size();
        if (offset == 0)
          ball_cells = std::move(wb.cells);
        else
          ball_cells.insert(ball_cells.end(), wb.cells.begin(), wb.cells.end());
        for (size_t k = 0; k < wb.blocks.size(); ++k) {
          const Aabb& b = wb.blocks[k];
          add(b, {0.5 * (b.lower + b.upper), 0.5 * (b.upper - b.lower).norm()},
              offset + static_cast<size_t>(wb.first[k + 1]));
        }
        continue;
      }
      // The smaller of the ball about the shape's origin and the ball about its world box.
      const Aabb b = shapeAabb(o.shape);
      const Ball around_box{0.5 * (b.lower + b.upper), 0.5 * (b.upper - b.lower).norm()};
      const Ball around_origin{o.shape.pose.translation(), shapeBoundingRadius(o.shape)};
      Ball ball = around_origin.radius < around_box.radius ? around_origin : around_box;
      ball.exact = o.shape.kind == Shape::Kind::Sphere && ball.radius == o.shape.radius &&
                   ball.centre == o.shape.pose.translation();
      add(b, ball, ball_cells.size());
    }

  // Candidates: the items whose boxes meet the region; with added obstacles, those whose boxes
  // meet one of their boxes (within the region), each with the balls of the obstacles it meets
  // (found in parallel, by a tree of the balls' boxes). An item that meets none of them cannot
  // touch them.
  std::vector<NodeId> nodes;
  std::vector<EdgeId> conn;
  const bool near_lists = added && bounds;
  BoxTree ball_tree;
  constexpr size_t kDirectBalls = 4;  // fewer: no tree
  if (near_lists) {
    if (ball_box.size() > kDirectBalls) ball_tree = BoxTree(ball_box);
    // The boxes' queries in parallel, marking what they meet; the marks give sorted lists.
    std::vector<std::uint8_t> seen_node(static_cast<size_t>(rm.numNodes()), 0);
    std::vector<std::uint8_t> seen_edge(static_cast<size_t>(rm.numEdges()), 0);
    parallelFor(
        ball_box.size(), threads,
        [&](const tbb::blocked_range<size_t>& r) {
          std::vector<std::int32_t> hits;
          for (size_t b = r.begin(); b != r.end(); ++b) {
            if (ball_box[b].empty()) continue;
            hits.clear();
            index.nodes(ball_box[b], hits);
            for (NodeId u : hits)
              std::atomic_ref(seen_node[static_cast<size_t>(u)]).store(1, kRelaxed);
            hits.clear();
            index.connections(ball_box[b], hits);
            for (EdgeId e : hits)
              std::atomic_ref(seen_edge[static_cast<size_t>(e)]).store(1, kRelaxed);
          }
        },
        1);
    for (NodeId u = 0; u < rm.numNodes(); ++u)
      if (seen_node[static_cast<size_t>(u)]) nodes.push_back(u);
    for (EdgeId e = 0; e < rm.numEdges(); ++e)
      if (seen_edge[static_cast<size_t>(e)]) conn.push_back(e);
  } else {
    index.nodes(region, nodes);
    index.connections(region, conn);
    std::erase_if(conn, [&](EdgeId e) { return !rm.linksMayTouch(e, region); });
    sortUnique(nodes);
    sortUnique(conn);
  }
  std::erase_if(nodes, [&](NodeId u) { return !wanted(rm.node_free[static_cast<size_t>(u)]); });
  std::erase_if(conn, [&](EdgeId e) { return !wanted(rm.collision_free[static_cast<size_t>(e)]); });
  // The balls an item's bound takes: all of them, or (with added obstacles) those whose boxes
  // the item's box meets (a connection: one of its links' swept boxes, and for a block of cells,
  // one of its cells' boxes). sc.links marks the links whose swept boxes meet them: a padded
  // link's box at every check point lies in its swept box, so the other links touch none of
  // these obstacles anywhere on the connection.
  auto nearBalls = [&](const Aabb& item_box, EdgeId e,
                       BoundsScratch& sc) -> const std::vector<Ball>& {
    const int n = rm.dof;
    const size_t first = e < 0 ? 0 : static_cast<size_t>(e / 2) * static_cast<size_t>(n);
    const AabbF* link_box = e >= 0 && rm.link_swept.size() >= first + static_cast<size_t>(n)
                                ? rm.link_swept.data() + first
                                : nullptr;
    // Per link: its swept box, for the cell tests (cells outside it it cannot touch).
    sc.within.clear();
    if (link_box && checker.cellsOnly())
      for (size_t j = 0; j < static_cast<size_t>(n); ++j) {
        const AabbF& l = link_box[j];
        sc.within.push_back({Eigen::Vector3d(l.lower[0], l.lower[1], l.lower[2]),
                             Eigen::Vector3d(l.upper[0], l.upper[1], l.upper[2])});
      }
    if (!near_lists) {
      sc.links.assign(static_cast<size_t>(n), 1);
      return balls;
    }
    sc.near.clear();
    sc.hits.clear();
    // (Bounds take the least over the balls: any order.) A few balls are tested directly, by
    // the links' boxes alone where there are any (they lie in the item's box).
    if (ball_box.size() <= kDirectBalls) {
      for (size_t b = 0; b < ball_box.size(); ++b)
        if (link_box ? !ball_box[b].empty() : ball_box[b].overlaps(item_box))
          sc.hits.push_back(static_cast<std::int32_t>(b));
    } else {
      ball_tree.query(item_box, sc.hits);
    }
    sc.links.assign(static_cast<size_t>(n), e < 0 ? 1 : 0);
    for (std::int32_t b : sc.hits) {
      const Aabb& box = ball_box[static_cast<size_t>(b)];
      sc.near.push_back(balls[static_cast<size_t>(b)]);
      if (!link_box) {
        std::fill(sc.links.begin(), sc.links.end(), 1);
        continue;
      }
      const auto c0 = static_cast<size_t>(ball_first[static_cast<size_t>(b)]);
      const auto c1 = static_cast<size_t>(ball_first[static_cast<size_t>(b) + 1]);
      bool met = false;
      for (size_t j = 0; j < static_cast<size_t>(n); ++j) {
        const AabbF& link = link_box[j];
        if (!link.overlaps(box)) continue;
        bool meets = c0 == c1;  // a shape: its box; a block: one of its cells' boxes
        for (size_t c = c0; c < c1 && !meets; ++c) meets = link.overlaps(ball_cells[c]);
        if (meets) sc.links[j] = 1;
        met = met || meets;
      }
      if (!met) sc.near.pop_back();
    }
    return sc.near;
  };

  // Nodes.
  std::vector<std::uint8_t> node_valid(nodes.size());
  parallelFor(
      nodes.size(), threads,
      [&](const tbb::blocked_range<size_t>& r) {
        CollisionWorkspace& ws = wss.local();
        BoundsScratch& sc = scratch.local();
        for (size_t k = r.begin(); k != r.end(); ++k) {
          if (added && checker.cellsOnly()) {  // a valid node: only the new cells can block it
            forwardKinematics(model, ws.robot, rm.configs.col(nodes[k]));
            sc.enough.assign(static_cast<size_t>(model.dof()), 0.0);
            sc.clearance.resize(static_cast<size_t>(model.dof()));
            node_valid[k] = checker.cellClearances(ws, sc.enough, sc.clearance) ? 0 : 1;
            continue;
          }
          if (bounds && (added || model.withinLimits(rm.configs.col(nodes[k])))) {
            forwardFrames(model, ws.robot, rm.configs.col(nodes[k]), model.dof());
            const std::vector<Ball>& near =
                nearBalls(rm.node_box[static_cast<size_t>(nodes[k])], -1, sc);
            double exact = kInf;
            if (clearanceBound(model, ws.robot, near, sc.clearance, exact) > pad + 1e-9) {
              node_valid[k] = 1;
              continue;
            }
            if (exact < checker.options().padding - kProvenMargin) {  // collides (freeByBounds)
              node_valid[k] = 0;
              continue;
            }
          }
          node_valid[k] = checker.isValid(ws, rm.configs.col(nodes[k])) ? 1 : 0;
        }
      },
      4);
  for (size_t k = 0; k < nodes.size(); ++k) {
    std::uint8_t& f = rm.node_free[static_cast<size_t>(nodes[k])];
    if (f != node_valid[k]) out.nodes_changed.push_back(nodes[k]);
    f = node_valid[k];
  }
  out.nodes_checked = std::move(nodes);

  // Connections: those in the region and every one at a node whose validity flipped.
  std::vector<EdgeId> at_changed;
  for (NodeId u : out.nodes_changed)
    for (const Arc& a : rm.graph.successors(u)) {
      const EdgeId e = std::min(a.edge, rm.reverse[static_cast<size_t>(a.edge)]);
      if (wanted(rm.collision_free[static_cast<size_t>(e)])) at_changed.push_back(e);
    }
  sortUnique(at_changed);
  mergeSorted(conn, std::move(at_changed));
  std::vector<std::uint8_t> free(conn.size());
  parallelFor(
      conn.size(), threads,
      [&](const tbb::blocked_range<size_t>& r) {
        CollisionWorkspace& ws = wss.local();
        BoundsScratch& sc = scratch.local();
        const size_t links_per = static_cast<size_t>(rm.dof);
        for (size_t k = r.begin(); k != r.end(); ++k) {
          // The connections are scattered over the roadmap's arrays: their boxes and ends are
          // fetched a few connections ahead (the nodes' once the ends are in).
          if (k + 8 < r.end()) {
            const auto f = static_cast<size_t>(conn[k + 8]);
            const char* l =
                reinterpret_cast<const char*>(rm.link_swept.data() + (f / 2) * links_per);
            __builtin_prefetch(l);
            __builtin_prefetch(l + 64);
            __builtin_prefetch(l + 128);
            __builtin_prefetch(rm.swept.data() + f);
            __builtin_prefetch(rm.graph.sources().data() + f);
            __builtin_prefetch(rm.graph.targets().data() + f);
          }
          if (k + 4 < r.end()) {
            const EdgeId f = conn[k + 4];
            __builtin_prefetch(rm.configs.col(rm.graph.source(f)).data());
            __builtin_prefetch(rm.configs.col(rm.graph.target(f)).data());
            __builtin_prefetch(rm.node_free.data() + rm.graph.source(f));
            __builtin_prefetch(rm.node_free.data() + rm.graph.target(f));
          }
          const EdgeId e = conn[k];
          const NodeId u = rm.graph.source(e), v = rm.graph.target(e);
          if (!rm.node_free[static_cast<size_t>(u)] || !rm.node_free[static_cast<size_t>(v)]) {
            free[k] = 0;
            continue;
          }
          if (bounds) {
            const std::vector<Ball>& near = nearBalls(rm.swept[static_cast<size_t>(e)], e, sc);
            if (near_lists && near.empty()) {  // no link's swept box meets an added obstacle
              free[k] = 1;
              continue;
            }
            free[k] = freeByBounds(checker, ws, rm.configs.col(u), rm.configs.col(v), resolution,
                                   near, pad, checker.options().padding, sc)
                          ? 1
                          : 0;
            continue;
          }
          const MotionCheck m =
              checker.checkMotion(ws, rm.configs.col(u), rm.configs.col(v), resolution, false);
          free[k] = m.valid ? 1 : 0;
        }
      },
      4);
  out.edges_checked.reserve(2 * conn.size());
  for (size_t k = 0; k < conn.size(); ++k)
    for (EdgeId e : {conn[k], rm.reverse[static_cast<size_t>(conn[k])]}) {
      const auto i = static_cast<size_t>(e);
      out.edges_checked.push_back(e);
      if (rm.collision_free[i] != free[k]) out.edges_changed.push_back(e);
      rm.collision_free[i] = free[k];
    }
  // Sorted already when every connection's reverse is the next id (a built roadmap's are).
  for (std::vector<EdgeId>* v : {&out.edges_checked, &out.edges_changed})
    if (!std::is_sorted(v->begin(), v->end())) std::sort(v->begin(), v->end());
  return out;
}

std::vector<EdgeId> edgesMissingEnergy(const Roadmap& rm) {
  std::vector<EdgeId> out;
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    if (rm.collision_free[i] && !std::isfinite(rm.energy[i]) &&
        rm.energy_status[i] == EdgeStatus::Ok)
      out.push_back(e);
  }
  return out;
}

void updateHazards(Roadmap& rm, const RobotModel& model, double padding,
                   const std::vector<HazardZone>& zones, const std::vector<EdgeId>& edges,
                   double resolution, int threads) {
  for (EdgeId e : edges) rm.hazard[static_cast<size_t>(e)] = 1.0;
  CheckerOptions options;
  options.padding = padding;
  options.refuse_base_overlap = false;  // a zone may cover the base
  for (const HazardZone& z : zones) {
    World w;
    w.obstacles.push_back({z.name, z.shape});
    const CollisionChecker zone(model, w, options);
    const Aabb zbox = shapeAabb(z.shape);
    std::vector<EdgeId> cand;
    for (EdgeId e : edges)
      if (e <= rm.reverse[static_cast<size_t>(e)] && rm.linksMayTouch(e, zbox)) cand.push_back(e);
    std::vector<std::uint8_t> crosses(cand.size(), 0);
    tbb::enumerable_thread_specific<CollisionWorkspace> wss(
        [&zone] { return CollisionWorkspace(zone); });
    parallelFor(cand.size(), threads, [&](const tbb::blocked_range<size_t>& r) {
      CollisionWorkspace& ws = wss.local();
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const EdgeId e = cand[k];
        crosses[k] = zone.checkMotion(ws, rm.configs.col(rm.graph.source(e)),
                                      rm.configs.col(rm.graph.target(e)), resolution, true)
                             .valid
                         ? 0
                         : 1;
      }
    });
    const double factor = z.forbidden ? kInf : z.multiplier;
    for (size_t k = 0; k < cand.size(); ++k) {
      if (!crosses[k]) continue;
      for (EdgeId e : {cand[k], rm.reverse[static_cast<size_t>(cand[k])]}) {
        double& h = rm.hazard[static_cast<size_t>(e)];
        h = std::max(h, factor);
      }
    }
  }
}

void fillEdgeEnergies(Roadmap& rm, const EdgeSimulator& sim, const std::vector<EdgeId>& edges,
                      int threads, const BuildProgress& progress) {
  const int n = rm.dof;
  std::vector<EdgeEndpoints> todo;
  std::vector<EdgeId> ids;
  for (EdgeId e : edges) {
    const auto i = static_cast<size_t>(e);
    rm.energy[i] = kInf;
    for (int j = 0; j < n; ++j)
      rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)] = kInf;
    if (!rm.collision_free[i]) continue;
    todo.push_back({rm.graph.source(e), rm.graph.target(e)});
    ids.push_back(e);
  }
  BatchProgress bp;
  if (progress) bp = [&progress](size_t done, size_t total) { progress("energies", done, total); };
  const EdgeEnergies res = simulateEdges(sim, rm.configs, todo, threads, bp);
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto i = static_cast<size_t>(ids[k]);
    rm.energy[i] = res.energy[k];
    rm.energy_status[i] = res.status[k];
    rm.energy_simulated[i] = res.simulated[k];
    rm.duration[i] = res.duration[k];
    rm.settle[i] = res.settle[k];
    for (int j = 0; j < n; ++j)
      rm.joint_energy[i * static_cast<size_t>(n) + static_cast<size_t>(j)] =
          res.joint_energy[k * static_cast<size_t>(n) + static_cast<size_t>(j)];
  }
  rm.has_energy = true;
}

}  // namespace armplan
