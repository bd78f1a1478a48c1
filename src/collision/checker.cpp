// Configuration and motion checks of the arm against the world with FCL, links padded.
#include "armplan/collision/checker.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>

#include "armplan/collision/box_tree.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/kinematics.hpp"
#include "cell_tests.hpp"
#include "checker_impl.hpp"
#include "fcl_pieces.hpp"
#include "voxel_blocks.hpp"

namespace armplan {

using namespace detail;  // NOLINT(google-build-using-namespace): the checker's own pieces

namespace {

struct CollideData {
  ContactQuery query;
  bool hit = false;
  int obstacle = -1;
};

bool collideCallback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
  auto* d = static_cast<CollideData*>(raw);
  if (d->hit) return true;
  if (touches(a, b, d->query)) {
    d->hit = true;
    d->obstacle = std::max(tagOf(a).obstacle, tagOf(b).obstacle);
  }
  return d->hit;
}

}  // namespace

CollisionWorkspace::CollisionWorkspace(const CollisionChecker& checker)
    : robot(checker.model()), impl(std::make_unique<Impl>()) {
  const RobotModel& model = checker.model();
  std::vector<fcl::CollisionObjectd*> objects;
  for (size_t k = 0; k < checker.impl_->obstacles.size(); ++k) {
    const ObstacleGeometry& g = checker.impl_->obstacles[k];
    auto obj = std::make_unique<PieceObject>(g.geometry, g.pose);
    obj->setUserData(g.tag.get());
    if (checker.impl_->in_manager[k]) objects.push_back(obj.get());
    impl->obstacles.push_back(std::move(obj));
  }
  for (const ObstacleGeometry& g : checker.impl_->base) {
    auto obj = std::make_unique<PieceObject>(g.geometry, g.pose);
    obj->setUserData(g.tag.get());
    impl->base.push_back(std::move(obj));
  }
  // In one batch: the tree is built top-down (balanced), not by one insertion per piece.
  impl->manager.registerObjects(objects);
  impl->manager.setup();
  const double pad = checker.options().padding;
  for (int i = 0; i < model.dof(); ++i) {
    impl->first_piece.push_back(static_cast<int>(impl->links.size()));
    const auto& pieces = checker.impl_->links[static_cast<size_t>(i)];
    if (model.linkGeometry(i).kind == LinkGeometry::Kind::Capsule) {
      auto cap = std::make_shared<fcl::Capsuled>(model.linkGeometry(i).radius + pad, 1e-6);
      cap->computeLocalAABB();
      impl->capsules.push_back(cap);
      impl->links.push_back(std::make_unique<PieceObject>(cap));
      impl->links.back()->setUserData(&checker.impl_->capsule_tag);
      impl->link_of.push_back(i);
    }
    for (const LinkPiece& piece : pieces) {
      impl->capsules.push_back(nullptr);
      impl->links.push_back(std::make_unique<PieceObject>(piece.geometry));
      impl->links.back()->setUserData(piece.tag.get());
      impl->link_of.push_back(i);
    }
  }
  impl->first_piece.push_back(static_cast<int>(impl->links.size()));
  for (const auto& piece : impl->links) impl->piece_ptrs.push_back(piece.get());
  {
    Workspace zero(model);
    forwardKinematics(model, zero, Eigen::VectorXd::Zero(model.dof()));
    for (int i = 0; i < model.dof(); ++i) {
      const auto ui = static_cast<size_t>(i);
      const bool fixed = model.linkGeometry(i).kind == LinkGeometry::Kind::Capsule &&
                         model.joint(i).type == JointType::Revolute;
      impl->capsule_length.push_back(fixed ? std::max((zero.o[ui + 1] - zero.o[ui]).norm(), 1e-9)
                                           : 0.0);
    }
  }
  for (const auto& pieces : checker.impl_->cell_pieces) {
    impl->cell_first.push_back(static_cast<int>(impl->cell_world.size()));
    impl->cell_world.resize(impl->cell_world.size() + pieces.size());
  }
  impl->cell_first.push_back(static_cast<int>(impl->cell_world.size()));
  impl->cell_map = impl->cell_world;
}

CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;

CollisionChecker::CollisionChecker(const RobotModel& model, World world, CheckerOptions options)
    : model_(model), world_(std::move(world)), options_(options), impl_(std::make_unique<Impl>()) {
  if (!std::isfinite(options_.padding) || options_.padding < 0.0)
    throw Error("collision padding must be finite and >= 0");
  validateNames(world_);
  for (size_t k = 0; k < world_.obstacles.size(); ++k) {
    const Obstacle& o = world_.obstacles[k];
    validateShape(o.shape, "obstacle '" + o.name + "'");
    std::vector<ObstacleGeometry> pieces = worldPieces(o.shape, static_cast<int>(k));
    if (options_.refuse_base_overlap && !model_.baseShapes().empty()) {
      if (impl_->base.empty()) impl_->base = basePieces(model_);
      if (piecesTouch(pieces, impl_->base))
        throw Error("obstacle '" + o.name +
                    "' overlaps the robot's base (its base shapes): an obstacle cannot be "
                    "inside the arm's own base");
    }
    if (o.shape.kind == Shape::Kind::Occupancy && !pieces.empty())
      impl_->voxel_maps.push_back(voxelMap(o.shape, impl_->obstacles.size()));
    for (ObstacleGeometry& g : pieces) {
      impl_->in_manager.push_back(o.shape.kind != Shape::Kind::Occupancy);
      impl_->obstacles.push_back(std::move(g));
    }
  }
  if (impl_->base.empty()) impl_->base = basePieces(model_);
  // Link pieces: shapes in the link's frame (capsules are built per workspace).
  for (int i = 0; i < model_.dof(); ++i) {
    const LinkGeometry& g = model_.linkGeometry(i);
    auto& pieces = impl_->links.emplace_back();
    if (g.kind == LinkGeometry::Kind::Capsule) continue;
    for (const Shape& raw : g.shapes) {
      const Shape sh = padded(raw, options_.padding);
      const double margin = marginOf(sh, options_.padding);
      auto mesh = closedMesh(sh);
      for (auto& [geom, local] : fclGeometries(sh))
        pieces.push_back({geom, sh.pose * local,
                          std::make_unique<PieceTag>(
                              PieceTag{-1, mesh, local.inverse() * referencePoint(sh), margin})});
    }
  }
  // Cell pieces: capsule links, and links of capsules, spheres and boxes only.
  impl_->cells_only = true;
  for (int i = 0; i < model_.dof(); ++i) {
    const LinkGeometry& g = model_.linkGeometry(i);
    auto& cells = impl_->cell_pieces.emplace_back();
    bool direct = true;
    if (g.kind == LinkGeometry::Kind::Capsule) {
      CellPieceSpec c;
      c.link_segment = true;
      c.radius = g.radius + options_.padding;
      cells.push_back(c);
    } else {
      for (const Shape& raw : g.shapes) {
        const Shape sh = padded(raw, options_.padding);
        CellPieceSpec c;
        c.local = sh.pose;
        if (sh.kind == Shape::Kind::Sphere || sh.kind == Shape::Kind::Capsule) {
          c.radius = sh.radius;
          c.half_length = sh.kind == Shape::Kind::Capsule ? 0.5 * sh.length : 0.0;
        } else if (sh.kind == Shape::Kind::Box) {
          c.box = true;
          c.half = 0.5 * sh.size;
        } else {
          direct = false;
        }
        cells.push_back(c);
      }
    }
    if (!direct) cells.clear();
    impl_->cell_direct.push_back(direct);
    impl_->cells_only = impl_->cells_only && direct;
  }
  for (const Obstacle& o : world_.obstacles) {
    impl_->cells_only = impl_->cells_only && o.shape.kind == Shape::Kind::Occupancy;
    impl_->obstacle_boxes.push_back(shapeAabb(o.shape));
  }
  for (const HazardZone& z : world_.hazards) {
    if (z.shape.kind == Shape::Kind::Occupancy)
      throw Error("hazard zone '" + z.name + "': occupancy is an obstacle kind");
    validateShape(z.shape, "hazard zone '" + z.name + "'");
    if (!std::isfinite(z.multiplier) || z.multiplier < 1.0)
      throw Error("hazard zone '" + z.name + "': multiplier must be finite and >= 1, got " +
                  std::to_string(z.multiplier));
  }
  // reach_[j]: bound on the distance of any arm point beyond joint j from joint j's axis.
  const int n = model_.dof();
  double extent = 0.0;
  for (int i = 0; i < n; ++i) {
    const LinkGeometry& g = model_.linkGeometry(i);
    if (g.kind == LinkGeometry::Kind::Capsule) extent = std::max(extent, g.radius);
    for (const Shape& sh : g.shapes)
      extent = std::max(extent, sh.pose.translation().norm() + shapeBoundingRadius(sh));
  }
  extent += options_.padding;
  extent_ = extent;
  capsule_radius_.assign(static_cast<size_t>(n), -1.0);
  shape_reach_.assign(static_cast<size_t>(n), -1.0);
  for (int i = 0; i < n; ++i) {
    const LinkGeometry& g = model_.linkGeometry(i);
    const auto ui = static_cast<size_t>(i);
    if (g.kind == LinkGeometry::Kind::Capsule) capsule_radius_[ui] = g.radius + options_.padding;
    for (const Shape& sh : g.shapes)
      shape_reach_[ui] = std::max(shape_reach_[ui], sh.pose.translation().norm() +
                                                        shapeBoundingRadius(sh) + options_.padding);
    revolute_ = revolute_ && model_.joint(i).type == JointType::Revolute;
  }
  reach_.assign(static_cast<size_t>(n), 0.0);
  span_.assign(static_cast<size_t>(n), 0.0);
  double tail = extent;
  for (int i = n - 1; i >= 0; --i) {
    const double before = tail;
    const JointSpec& j = model_.joint(i);
    const double stroke = j.type == JointType::Prismatic
                              ? std::max(std::abs(j.limits.lower), std::abs(j.limits.upper))
                              : 0.0;
    if (model_.hasPlacements()) {
      tail += model_.jointTransform(i).translation().norm() + stroke;
    } else {
      double d = std::abs(j.d);
      if (j.type == JointType::Prismatic)
        d = std::max(std::abs(j.d + j.limits.lower), std::abs(j.d + j.limits.upper));
      tail += std::hypot(j.a, d);
    }
    span_[static_cast<size_t>(i)] = tail - before;
    reach_[static_cast<size_t>(i)] = tail;
  }
}

CollisionChecker::~CollisionChecker() = default;

void CollisionChecker::placeLinks(CollisionWorkspace& ws,
                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                  bool boxes_only) const {
  forwardKinematics(model_, ws.robot, q);
  CollisionWorkspace::Impl& w = *ws.impl;
  for (int i = 0; i < model_.dof(); ++i) {
    const auto ui = static_cast<size_t>(i);
    const auto& pieces = impl_->links[ui];
    if (model_.linkGeometry(i).kind != LinkGeometry::Kind::Capsule) {
      placeShapeLink(ws.robot, ui, pieces,
                     w.piece_ptrs.data() + static_cast<size_t>(w.first_piece[ui]), boxes_only);
    } else {
      PieceObject& obj = *w.links[static_cast<size_t>(w.first_piece[ui])];
      const Eigen::Vector3d& a = ws.robot.o[ui];
      const Eigen::Vector3d& b = ws.robot.o[ui + 1];
      if (boxes_only) {
        const double r = w.capsules[static_cast<size_t>(w.first_piece[ui])]->radius;
        obj.setBox(a.cwiseMin(b).array() - r, a.cwiseMax(b).array() + r);
        continue;
      }
      const Eigen::Vector3d d = b - a;
      const double len = d.norm();
      fcl::Capsuled& cap = *w.capsules[static_cast<size_t>(w.first_piece[ui])];
      // A revolute joint's link keeps its length: the one of q = 0, so boxes and results do
      // not depend on what the workspace placed before; a prismatic one's is this
      // configuration's.
      const double fixed = w.capsule_length[ui];
      if (const double lz = fixed > 0.0 ? fixed : std::max(len, 1e-9); cap.lz != lz) {
        cap.lz = lz;
        cap.computeLocalAABB();
      }
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      if (len > 1e-12) {
        // The rotation of least angle taking z to the unit axis u (any one serves a capsule).
        const Eigen::Vector3d u = d / len;
        const double c = 1.0 + u.z();
        if (c > 1e-6) {
          const double k = 1.0 / c;
          pose.linear() << 1.0 - k * u.x() * u.x(), -k * u.x() * u.y(), u.x(), -k * u.x() * u.y(),
              1.0 - k * u.y() * u.y(), u.y(), -u.x(), -u.y(), u.z();
        } else {
          pose.linear() =
              Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
        }
      }
      pose.translation() = 0.5 * (a + b);
      const double r = cap.radius;
      obj.place(pose, a.cwiseMin(b).array() - r, a.cwiseMax(b).array() + r);
    }
  }
}

void CollisionChecker::placeCellPieces(CollisionWorkspace& ws,
                                       std::span<const std::uint8_t> links) const {
  CollisionWorkspace::Impl& w = *ws.impl;
  for (int i = 0; i < model_.dof(); ++i) {
    const auto ui = static_cast<size_t>(i);
    if (!links.empty() && !links[ui]) continue;
    const auto& specs = impl_->cell_pieces[ui];
    Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
    frame.linear() = ws.robot.R[ui + 1];
    frame.translation() = ws.robot.o[ui + 1];
    for (size_t k = 0; k < specs.size(); ++k) {
      const CellPieceSpec& c = specs[k];
      CellPiece& p = w.cell_world[static_cast<size_t>(w.cell_first[ui]) + k];
      p.box = c.box;
      p.radius = c.radius;
      p.half = c.half;
      if (c.link_segment) {
        p.a = ws.robot.o[ui];
        p.b = ws.robot.o[ui + 1];
        continue;
      }
      const Eigen::Isometry3d pose = frame * c.local;
      p.centre = pose.translation();
      p.R = pose.linear();
      const Eigen::Vector3d axis = c.half_length * p.R.col(2);
      p.a = p.centre - axis;
      p.b = p.centre + axis;
    }
  }
}

const CellPiece* CollisionChecker::cellPiecesInMap(CollisionWorkspace& ws, size_t map,
                                                   std::span<const std::uint8_t> links) const {
  const VoxelMap& vm = impl_->voxel_maps[map];
  CollisionWorkspace::Impl& w = *ws.impl;
  if (vm.identity) return w.cell_world.data();
  for (size_t i = 0; i + 1 < w.cell_first.size(); ++i) {
    if (!links.empty() && !links[i]) continue;
    for (auto k = static_cast<size_t>(w.cell_first[i]);
         k < static_cast<size_t>(w.cell_first[i + 1]); ++k) {
      const CellPiece& from = w.cell_world[k];
      CellPiece& to = w.cell_map[k];
      to.box = from.box;
      to.radius = from.radius;
      to.half = from.half;
      to.a = vm.inverse * from.a;
      to.b = vm.inverse * from.b;
      to.centre = vm.inverse * from.centre;
      to.R = vm.inverse.linear() * from.R;
    }
  }
  return w.cell_map.data();
}

int CollisionChecker::firstObstacleHit(CollisionWorkspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q) const {
  placeLinks(ws, q);
  CollideData data;
  CollisionWorkspace::Impl& w = *ws.impl;
  for (auto& link : w.links) {
    w.manager.collide(link.get(), &data, collideCallback);
    if (data.hit) return data.obstacle;
  }
  // Occupancy maps: capsule, sphere and box pieces by their cells (see VoxelMap), the other
  // links' pieces by the octree.
  if (!impl_->voxel_maps.empty()) placeCellPieces(ws);
  for (size_t m = 0; m < impl_->voxel_maps.size(); ++m) {
    const VoxelMap& vm = impl_->voxel_maps[m];
    fcl::CollisionObjectd* tree = w.obstacles[vm.piece].get();
    const CellPiece* pieces = cellPiecesInMap(ws, m);
    for (int i = 0; i < model_.dof(); ++i) {
      const auto ui = static_cast<size_t>(i);
      if (impl_->cell_direct[ui]) {
        const int first = w.cell_first[ui];
        if (piecesTouchCells(vm, pieces + first, w.cell_first[ui + 1] - first, 0.0, 0.0, nullptr,
                             w.block_hits))
          return tagOf(tree).obstacle;
        continue;
      }
      for (int p = w.first_piece[ui]; p < w.first_piece[ui + 1]; ++p) {
        const auto& link = w.links[static_cast<size_t>(p)];
        if (link->getAABB().overlap(tree->getAABB()) && touches(link.get(), tree, data.query))
          return tagOf(tree).obstacle;
      }
    }
  }
  return -1;
}

bool CollisionChecker::cellsOnly() const {
  return impl_->cells_only;
}

bool CollisionChecker::cellClearances(CollisionWorkspace& ws, std::span<const double> enough,
                                      std::span<double> clearance,
                                      std::span<const std::uint8_t> links,
                                      std::span<const double> beyond,
                                      std::span<const Aabb> within) const {
  const auto n = static_cast<size_t>(model_.dof());
  if (!impl_->cells_only) throw Error("cellClearances: the checker is not cellsOnly()");
  if (enough.size() != n || clearance.size() != n || (!links.empty() && links.size() != n) ||
      (!beyond.empty() && beyond.size() != n) || (!within.empty() && within.size() != n))
    throw Error(
        "cellClearances: enough, clearance, links, beyond and within need one entry per link");
  placeCellPieces(ws, links);
  CollisionWorkspace::Impl& w = *ws.impl;
  std::fill(clearance.begin(), clearance.end(), std::numeric_limits<double>::infinity());
  for (size_t m = 0; m < impl_->voxel_maps.size(); ++m) {
    const VoxelMap& vm = impl_->voxel_maps[m];
    const CellPiece* pieces = cellPiecesInMap(ws, m, links);
    for (size_t i = 0; i < n; ++i) {
      if (!links.empty() && !links[i]) continue;
      Aabb box;  // within[i] in the map's frame (the box of its image)
      if (!within.empty()) box = vm.identity ? within[i] : transformedBox(within[i], vm.inverse);
      const int first = w.cell_first[i];
      if (piecesTouchCells(vm, pieces + first, w.cell_first[i + 1] - first, enough[i],
                           beyond.empty() ? enough[i] : beyond[i], &clearance[i], w.block_hits,
                           within.empty() ? nullptr : &box))
        return true;
    }
  }
  return false;
}

bool CollisionChecker::inCollision(CollisionWorkspace& ws,
                                   const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (firstObstacleHit(ws, q) >= 0) return true;
  if (!options_.self_collision) return false;
  ContactQuery query;
  const auto& links = ws.impl->links;
  const auto& link_of = ws.impl->link_of;
  for (size_t a = 0; a < links.size(); ++a)
    for (size_t b = a + 1; b < links.size(); ++b)
      if (!model_.collisionAllowed(link_of[a], link_of[b]) &&
          links[a]->getAABB().overlap(links[b]->getAABB()) &&
          touches(links[a].get(), links[b].get(), query))
        return true;
  // The base, against every link but the first (it turns in the base) and the allowed ones.
  for (const auto& base : ws.impl->base)
    for (size_t a = 0; a < links.size(); ++a)
      if (!model_.collisionAllowed(kBaseLink, link_of[a]) &&
          links[a]->getAABB().overlap(base->getAABB()) &&
          touches(links[a].get(), base.get(), query))
        return true;
  return false;
}

void CollisionChecker::selfContacts(CollisionWorkspace& ws,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    std::vector<std::pair<int, int>>& out) const {
  out.clear();
  placeLinks(ws, q);
  ContactQuery query;
  const auto& links = ws.impl->links;
  const auto& link_of = ws.impl->link_of;
  for (size_t a = 0; a < links.size(); ++a)
    for (size_t b = a + 1; b < links.size(); ++b) {
      const std::pair<int, int> pair{link_of[a], link_of[b]};
      if (pair.second < pair.first + 2 || std::find(out.begin(), out.end(), pair) != out.end())
        continue;
      if (links[a]->getAABB().overlap(links[b]->getAABB()) &&
          touches(links[a].get(), links[b].get(), query))
        out.push_back(pair);
    }
  ContactQuery base_query;
  for (const auto& base : ws.impl->base)
    for (size_t a = 0; a < links.size(); ++a) {
      const std::pair<int, int> pair{kBaseLink, link_of[a]};
      if (pair.second < 1 || std::find(out.begin(), out.end(), pair) != out.end()) continue;
      if (links[a]->getAABB().overlap(base->getAABB()) &&
          touches(links[a].get(), base.get(), base_query))
        out.push_back(pair);
    }
}

bool CollisionChecker::isValid(CollisionWorkspace& ws,
                               const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return model_.withinLimits(q) && !inCollision(ws, q);
}

double CollisionChecker::clearance(CollisionWorkspace& ws,
                                   const Eigen::Ref<const Eigen::VectorXd>& q) const {
  placeLinks(ws, q);
  double best = std::numeric_limits<double>::infinity();
  fcl::DistanceRequestd req;
  req.gjk_solver_type = fcl::GST_INDEP;
  req.distance_tolerance = 1e-9;
  fcl::DistanceResultd res;
  for (auto& link : ws.impl->links)
    for (auto& obs : ws.impl->obstacles) {
      res.clear();
      const double d = fcl::distance(link.get(), obs.get(), req, res);
      const bool inside =
          d > 0.0 && (insideMesh(link.get(), obs.get()) || insideMesh(obs.get(), link.get()));
      best = std::min(best, inside ? 0.0 : std::max(d - tagOf(link.get()).margin, 0.0));
    }
  return best;
}

Aabb CollisionChecker::linkAabb(CollisionWorkspace& ws,
                                const Eigen::Ref<const Eigen::VectorXd>& q) const {
  placeLinks(ws, q);
  Aabb box;
  for (auto& link : ws.impl->links) {
    const fcl::AABBd& b = link->getAABB();
    box.extend(b.min_);
    box.extend(b.max_);
  }
  return box;
}

}  // namespace armplan
