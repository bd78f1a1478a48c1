// Attached configurations of a MotionPlanner: a start or goal anywhere in free space joins the
// roadmap as a node with checked, simulated edges to its nearest nodes; the roadmap's arrays
// hold the base roadmap followed by the attachments.
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <utility>

#include "../util/parallel.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "attachment.hpp"

namespace armplan {

namespace {

template <class F>
AttachResult timed(AttachResult& last, F&& attach) {
  const auto t0 = std::chrono::steady_clock::now();
  AttachResult r = attach();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  last = r;
  return r;
}

}  // namespace

AttachResult MotionPlanner::setStart(const Eigen::VectorXd& q) {
  return timed(last_attach_, [&] { return attach(q, true); });
}

AttachResult MotionPlanner::setGoal(const Eigen::VectorXd& q) {
  return timed(last_attach_, [&] { return attach(q, false); });
}

AttachResult MotionPlanner::attach(const Eigen::VectorXd& q, bool as_start) {
  AttachResult out;
  Roadmap& rm = roadmap_;
  const int n = model_.dof();
  if (q.size() != n) return {AttachStatus::WrongSize, kNoNode, 0};
  if (!model_.withinLimits(q)) return {AttachStatus::OutsideLimits, kNoNode, 0};
  const CollisionChecker& checker = roadmapChecker();
  CollisionWorkspace ws(checker);
  if (!checker.isValid(ws, q)) return {AttachStatus::InCollision, kNoNode, 0};

  // Nearest valid base nodes in joint space.
  std::vector<std::pair<double, NodeId>> near;
  for (NodeId u = 0; u < base_nodes_; ++u)
    if (rm.node_free[static_cast<size_t>(u)]) near.emplace_back((rm.configs.col(u) - q).norm(), u);
  const size_t k =
      std::min(near.size(), static_cast<size_t>(std::max(1, options_.attach_neighbours)));
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());

  auto a = std::make_unique<Attachment>();
  Roadmap& part = a->part;
  part.dof = n;
  part.resize(1, 2 * static_cast<int>(k));
  part.configs.col(0) = q;
  part.node_box[0] = checker.linkAabb(ws, q);
  {
    Workspace rws(model_);
    forwardKinematics(model_, rws, q);
    part.tips.col(0) = tipPose(model_, rws).translation();
    part.potential[0] = potentialEnergy(model_, rws);
  }
  const double min_duration =
      sim_ ? sim_->controller().min_duration : ControllerParams{}.min_duration;
  // The motions to the neighbours, checked in parallel (each writes its own slots).
  std::vector<MotionCheck> motions(k);
  std::vector<Aabb> link_boxes(k * static_cast<size_t>(n));
  tbb::enumerable_thread_specific<CollisionWorkspace> wss(
      [&checker] { return CollisionWorkspace(checker); });
  detail::parallelFor(
      k, options_.roadmap.threads,
      [&](const tbb::blocked_range<size_t>& r) {
        CollisionWorkspace& local = wss.local();
        for (size_t j = r.begin(); j != r.end(); ++j)
          motions[j] = checker.checkMotion(
              local, q, rm.configs.col(near[j].second), options_.roadmap.resolution, false,
              std::span<Aabb>(link_boxes)
                  .subspan(j * static_cast<size_t>(n), static_cast<size_t>(n)));
      },
      1);
  for (size_t j = 0; j < k; ++j) {
    const NodeId v = near[j].second;
    const MotionCheck& m = motions[j];
    for (size_t l = 0; l < static_cast<size_t>(n); ++l)
      part.link_swept[j * static_cast<size_t>(n) + l] =
          AabbF(link_boxes[j * static_cast<size_t>(n) + l]);
    for (size_t e : {2 * j, 2 * j + 1}) {  // to v, back from v
      part.collision_free[e] = m.valid ? 1 : 0;
      part.swept[e] = m.swept;
      part.length[e] = near[j].first;
    }
    part.duration[2 * j] = quinticDuration(model_, q, rm.configs.col(v), min_duration);
    part.duration[2 * j + 1] = quinticDuration(model_, rm.configs.col(v), q, min_duration);
    out.free_edges += 2 * part.collision_free[2 * j];
    a->neighbours.push_back(v);
  }
  if (out.free_edges == 0) return {AttachStatus::Isolated, kNoNode, 0};

  // Keep the other role's attachment and replace this role's. Every attachment is refreshed
  // from the roadmap first (world updates may have changed its flags and costs), so the
  // previous set can be rebuilt as it was if anything below throws.
  const NodeId old_start = planner_->start(), old_goal = planner_->goal();
  const NodeId other = as_start ? old_goal : old_start;
  // Lazily simulated edges are priced before ids change (attached edges are renumbered).
  if (!lazy_queue_.empty()) repriceQueued();
  for (auto& att : attachments_)
    copyRoadmapItems(rm, att->part, att->node, 0, 1, att->first_edge, 0, att->edges());
  std::vector<std::unique_ptr<Attachment>> previous;
  previous.swap(attachments_);
  try {
    for (const auto& att : previous)
      if (att->node == other) attachments_.push_back(std::make_unique<Attachment>(*att));
    const bool has_kept = !attachments_.empty();
    Attachment* fresh = a.get();
    attachments_.push_back(std::move(a));
    rebuildAttachments();

    // The new edges' hazards, energies and costs.
    std::vector<EdgeId> edges;
    for (EdgeId e = 0; e < fresh->edges(); ++e) edges.push_back(fresh->first_edge + e);
    if (!world_.hazards.empty())
      updateHazards(rm, model_, roadmap_checks_.padding, world_.hazards, edges,
                    options_.roadmap.resolution, options_.roadmap.threads);
    if (sim_) fillEdgeEnergies(rm, *sim_, edges, options_.roadmap.threads);
    for (EdgeId e : edges)
      rm.cost[static_cast<size_t>(e)] = edgeCost(rm, e, options_.costs, kappa_);
    const NodeId kept_node = has_kept ? attachments_.front()->node : other;
    restartSearch(as_start ? fresh->node : kept_node, as_start ? kept_node : fresh->node);
    out.status = AttachStatus::Attached;
    out.node = fresh->node;
    out.first_edge = fresh->first_edge;
    out.edges = fresh->edges();
    return out;
  } catch (...) {
    // The same attachments in the same order give the same ids and arrays as before.
    attachments_.swap(previous);
    rebuildAttachments();
    restartSearch(old_start, old_goal);
    throw;
  }
}

void MotionPlanner::rebuildAttachments() {
  Roadmap& rm = roadmap_;
  std::vector<std::pair<NodeId, NodeId>> pairs;  // the attachments' edges
  int N = base_nodes_, E = base_edges_;
  for (const auto& a : attachments_) {
    ++N;
    E += a->edges();
  }
  rm.resize(N, E);
  NodeId node = base_nodes_;
  EdgeId edge = base_edges_;
  for (auto& a : attachments_) {
    a->node = node;
    a->first_edge = edge;
    copyRoadmapItems(a->part, rm, 0, node, 1, 0, edge, a->edges());
    for (const NodeId v : a->neighbours) {
      pairs.emplace_back(node, v);
      pairs.emplace_back(v, node);
    }
    ++node;
    edge += a->edges();
  }
  rm.graph.replaceEdges(N, base_edges_, pairs);
  index_->setExtras(rm, base_nodes_, base_edges_);
}

}  // namespace armplan
