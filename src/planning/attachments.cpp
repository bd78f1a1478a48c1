// Attached configurations of a MotionPlanner: a start or goal anywhere in free space joins the
// roadmap as a node with checked, simulated edges to its nearest nodes; the roadmap's arrays
// hold the base roadmap followed by the attachments.
#include <algorithm>
#include <limits>
#include <memory>
#include <utility>

#include "armplan/actuation/reference_profile.hpp"
#include "armplan/roadmap/roadmap_update.hpp"
#include "armplan/robot/kinematics.hpp"
#include "attachment.hpp"

namespace armplan {

AttachResult MotionPlanner::setStart(const Eigen::VectorXd& q) {
  return attach(q, true);
}

AttachResult MotionPlanner::setGoal(const Eigen::VectorXd& q) {
  return attach(q, false);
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

  auto a = std::make_unique<Attachment>();
  a->q = q;
  a->box = checker.linkAabb(ws, q);
  {
    Workspace rws(model_);
    forwardKinematics(model_, rws, q);
    a->tip = tipPose(model_, rws).translation();
    a->potential = potentialEnergy(model_, rws);
  }
  // Nearest valid base nodes in joint space.
  std::vector<std::pair<double, NodeId>> near;
  for (NodeId u = 0; u < base_nodes_; ++u)
    if (rm.node_free[static_cast<size_t>(u)]) near.emplace_back((rm.configs.col(u) - q).norm(), u);
  const size_t k =
      std::min(near.size(), static_cast<size_t>(std::max(1, options_.attach_neighbours)));
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  const double min_duration =
      sim_ ? sim_->controller().min_duration : ControllerParams{}.min_duration;
  std::vector<Aabb> links(static_cast<size_t>(n));
  for (size_t j = 0; j < k; ++j) {
    const NodeId v = near[j].second;
    const MotionCheck m =
        checker.checkMotion(ws, q, rm.configs.col(v), options_.roadmap.resolution, false, links);
    for (const Aabb& b : links) a->link_swept.emplace_back(b);
    Attachment::Directed d;
    d.free = m.valid ? 1 : 0;
    d.swept = m.swept;
    d.length = near[j].first;
    d.energy = std::numeric_limits<double>::quiet_NaN();
    d.joint_energy.assign(static_cast<size_t>(n), std::numeric_limits<double>::quiet_NaN());
    Attachment::Directed back = d;
    d.duration = quinticDuration(model_, q, rm.configs.col(v), min_duration);
    back.duration = quinticDuration(model_, rm.configs.col(v), q, min_duration);
    out.free_edges += 2 * d.free;
    a->neighbours.push_back(v);
    a->out.push_back(std::move(d));
    a->in.push_back(std::move(back));
  }
  if (out.free_edges == 0) return {AttachStatus::Isolated, kNoNode, 0};

  // Keep the other role's attachment (as last written), replace this role's.
  const NodeId other = as_start ? planner_->goal() : planner_->start();
  Attachment* kept = nullptr;
  for (auto& att : attachments_)
    if (att->node == other) kept = att.get();
  std::unique_ptr<Attachment> kept_owned;
  for (auto& att : attachments_)
    if (att.get() == kept) kept_owned = std::move(att);
  attachments_.clear();
  if (kept_owned) {
    // Refresh its record from the roadmap (world updates may have changed its flags).
    Attachment& b = *kept_owned;
    b.node_free = rm.node_free[static_cast<size_t>(b.node)];
    for (size_t j = 0; j < b.neighbours.size(); ++j)
      for (int dir = 0; dir < 2; ++dir) {
        Attachment::Directed& d = dir == 0 ? b.out[j] : b.in[j];
        const auto e = static_cast<size_t>(b.first_edge + 2 * static_cast<EdgeId>(j) + dir);
        d.free = rm.collision_free[e];
        d.hazard = rm.hazard[e];
        d.energy = rm.energy[e];
        d.duration = rm.duration[e];
        d.status = rm.energy_status[e];
        d.cost = rm.cost[e];
        d.joint_energy.assign(rm.joint_energy.begin() + static_cast<std::ptrdiff_t>(e * n),
                              rm.joint_energy.begin() + static_cast<std::ptrdiff_t>((e + 1) * n));
      }
    attachments_.push_back(std::move(kept_owned));
  }
  Attachment* fresh = a.get();
  attachments_.push_back(std::move(a));
  rebuildAttachments();

  // The new edges' hazards, energies and costs.
  std::vector<EdgeId> edges;
  for (size_t j = 0; j < fresh->neighbours.size(); ++j) {
    edges.push_back(fresh->first_edge + 2 * static_cast<EdgeId>(j));
    edges.push_back(fresh->first_edge + 2 * static_cast<EdgeId>(j) + 1);
  }
  if (!world_.hazards.empty())
    updateHazards(rm, model_, roadmap_checks_.padding, world_.hazards, edges,
                  options_.roadmap.resolution, options_.roadmap.threads);
  if (sim_) fillEdgeEnergies(rm, *sim_, edges, options_.roadmap.threads);
  for (EdgeId e : edges) rm.cost[static_cast<size_t>(e)] = edgeCost(rm, e, options_.costs, kappa_);
  const NodeId kept_node = kept ? kept->node : other;
  restartSearch(as_start ? fresh->node : kept_node, as_start ? kept_node : fresh->node);
  out.status = AttachStatus::Attached;
  out.node = fresh->node;
  return out;
}

void MotionPlanner::rebuildAttachments() {
  Roadmap& rm = roadmap_;
  const int n = rm.dof;
  const auto N0 = static_cast<size_t>(base_nodes_), E0 = static_cast<size_t>(base_edges_);
  std::vector<std::pair<NodeId, NodeId>> pairs;
  pairs.reserve(E0);
  for (EdgeId e = 0; e < base_edges_; ++e)
    pairs.emplace_back(rm.graph.source(e), rm.graph.target(e));
  size_t extra_nodes = attachments_.size(), extra_edges = 0;
  for (const auto& a : attachments_) extra_edges += 2 * a->neighbours.size();
  const size_t N = N0 + extra_nodes, E = E0 + extra_edges;
  rm.resize(static_cast<int>(N), static_cast<int>(E));
  size_t node = N0, edge = E0;
  for (auto& a : attachments_) {
    a->node = static_cast<NodeId>(node);
    a->first_edge = static_cast<EdgeId>(edge);
    const auto col = static_cast<Eigen::Index>(node);
    rm.configs.col(col) = a->q;
    rm.tips.col(col) = a->tip;
    rm.potential[node] = a->potential;
    rm.node_free[node] = a->node_free;
    rm.node_box[node] = a->box;
    std::copy(a->link_swept.begin(), a->link_swept.end(),
              rm.link_swept.begin() + static_cast<std::ptrdiff_t>(edge / 2 * n));
    for (size_t j = 0; j < a->neighbours.size(); ++j)
      for (int dir = 0; dir < 2; ++dir, ++edge) {
        const Attachment::Directed& d = dir == 0 ? a->out[j] : a->in[j];
        pairs.emplace_back(dir == 0 ? a->node : a->neighbours[j],
                           dir == 0 ? a->neighbours[j] : a->node);
        rm.length[edge] = d.length;
        rm.duration[edge] = d.duration;
        rm.energy[edge] = d.energy;
        std::copy(d.joint_energy.begin(), d.joint_energy.end(),
                  rm.joint_energy.begin() + static_cast<std::ptrdiff_t>(edge * n));
        rm.energy_status[edge] = d.status;
        rm.energy_simulated[edge] = 1;
        rm.collision_free[edge] = d.free;
        rm.hazard[edge] = d.hazard;
        rm.swept[edge] = d.swept;
        rm.cost[edge] = d.cost;
      }
    ++node;
  }
  rm.graph = DirectedGraph(static_cast<int>(N), pairs);
  index_->setExtras(rm, base_nodes_, base_edges_);
}

}  // namespace armplan
