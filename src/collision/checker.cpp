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
#include "fcl_pieces.hpp"
#include "voxel_blocks.hpp"

namespace armplan {

using namespace detail;  // NOLINT(google-build-using-namespace): the checker's own pieces

namespace {

struct ObstacleGeometry {
  GeometryPtr geometry;
  Eigen::Isometry3d pose;
  std::unique_ptr<PieceTag> tag;
};

/// One collision shape of a link: its geometry (shared by every workspace) and its pose in the
/// link's frame; capsule links get a per-workspace capsule instead.
struct LinkPiece {
  GeometryPtr geometry;
  Eigen::Isometry3d local;
  std::unique_ptr<PieceTag> tag;
};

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

/// FCL pieces of shapes posed in the world, tagged as obstacle `index` (-1: part of the robot).
std::vector<ObstacleGeometry> worldPieces(const Shape& shape, int index) {
  std::vector<ObstacleGeometry> out;
  auto mesh = closedMesh(shape);
  for (auto& [geom, local] : fclGeometries(shape)) {
    auto tag =
        std::make_unique<PieceTag>(PieceTag{index, mesh, local.inverse() * referencePoint(shape)});
    out.push_back({geom, shape.pose * local, std::move(tag)});
  }
  return out;
}

/// True if the world-posed pieces `a` and `b` touch.
bool piecesTouch(const std::vector<ObstacleGeometry>& a, const std::vector<ObstacleGeometry>& b) {
  ContactQuery query;
  for (const ObstacleGeometry& x : a)
    for (const ObstacleGeometry& y : b) {
      fcl::CollisionObjectd ox(x.geometry, x.pose), oy(y.geometry, y.pose);
      ox.setUserData(x.tag.get());
      oy.setUserData(y.tag.get());
      ox.computeAABB();
      oy.computeAABB();
      if (ox.getAABB().overlap(oy.getAABB()) && touches(&ox, &oy, query)) return true;
    }
  return false;
}

}  // namespace

bool overlapsBase(const RobotModel& model, const Shape& shape) {
  if (model.baseShapes().empty()) return false;
  const Aabb box = shapeAabb(shape);
  const std::vector<ObstacleGeometry> pieces = worldPieces(shape, 0);
  for (const Shape& b : model.baseShapes())
    if (shapeAabb(b).overlaps(box) && piecesTouch(pieces, worldPieces(b, -1))) return true;
  return false;
}

namespace {

/// Tells whether a cell of an occupancy map's grid (by its centre in the map frame) overlaps
/// the robot's base shapes.
class BaseCellTest {
 public:
  BaseCellTest(const RobotModel& model, const Shape& map)
      : model_(model), map_(map), cell_box_(map) {
    if (map.kind != Shape::Kind::Occupancy || !(map.voxel_size > 0.0))
      throw Error("the base's cells: the map must be an occupancy shape");
    for (const Shape& b : model.baseShapes()) base_.extend(shapeAabb(b));
    cell_.kind = Shape::Kind::Box;
    cell_.size = Eigen::Vector3d::Constant(map.voxel_size);
    cell_.pose = map.pose;
  }
  bool operator()(const Eigen::Vector3d& centre) {
    if (!cell_box_(centre).overlaps(base_)) return false;
    cell_.pose.translation() = map_.pose * centre;
    return overlapsBase(model_, cell_);
  }

 private:
  const RobotModel& model_;
  const Shape& map_;
  Aabb base_;
  detail::CellWorldBox cell_box_;
  Shape cell_;
};

}  // namespace

std::vector<Eigen::Vector3d> withoutBaseReturns(const RobotModel& model, const Shape& map,
                                                const std::vector<Eigen::Vector3d>& points) {
  BaseCellTest on_base(model, map);
  if (model.baseShapes().empty()) return points;
  const double h = map.voxel_size;
  const Eigen::Isometry3d to_map = map.pose.inverse();
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    if (!on_base(((to_map * p).array() / h).floor().matrix() * h +
                 Eigen::Vector3d::Constant(0.5 * h)))
      out.push_back(p);
  return out;
}

Shape withoutBaseCells(const RobotModel& model, Shape map) {
  BaseCellTest on_base(model, map);
  if (!model.baseShapes().empty()) std::erase_if(map.voxels, std::ref(on_base));
  return map;
}

namespace {

/// The world-posed pieces of the robot's base shapes.
std::vector<ObstacleGeometry> basePieces(const RobotModel& model) {
  std::vector<ObstacleGeometry> out;
  for (const Shape& b : model.baseShapes())
    for (ObstacleGeometry& g : worldPieces(b, -1)) out.push_back(std::move(g));
  return out;
}

/// An occupancy obstacle's cells for the direct piece tests (cell_tests.hpp), in blocks: a
/// link piece touches the map iff it touches one of its cell boxes. A cell whose centre is
/// within half the cell's edge of the piece is a hit (the centre moved half an edge towards the
/// piece stays in the cell); one whose centre is farther than half the cell's diagonal is a
/// miss; only the cells in between get the exact test. A tree of the blocks' ball boxes gives
/// the blocks near a piece; blocks farther are skipped by their bounding balls.
struct VoxelMap {
  struct Block {
    Eigen::Vector3d centre;  // map frame
    double radius = 0.0;     // ball about `centre` holding the block's cell boxes [m]
    int first = 0, count = 0;
  };
  Eigen::Isometry3d pose, inverse;       // world ← map, map ← world
  double h = 0.0;                        // cell edge [m]
  std::vector<Eigen::Vector3d> centres;  // map frame, block by block
  std::vector<Block> blocks;
  BoxTree tree;           // the blocks' ball boxes (map frame)
  size_t piece = 0;       // its octree in Impl::obstacles (what other link pieces are tested with)
  bool identity = false;  // the map's frame is the world's
};

VoxelMap voxelMap(const Shape& s, size_t piece) {
  VoxelMap m;
  m.pose = s.pose;
  m.inverse = s.pose.inverse();
  m.identity = s.pose.matrix() == Eigen::Matrix4d::Identity();
  m.h = s.voxel_size;
  m.piece = piece;
  const detail::VoxelBlocks blocks = detail::voxelBlocks(s);
  m.centres = blocks.centres;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * m.h;
  for (int k = 0; k < blocks.blocks(); ++k) {
    VoxelMap::Block b;
    b.first = blocks.first[static_cast<size_t>(k)];
    b.count = blocks.first[static_cast<size_t>(k) + 1] - b.first;
    Aabb box;
    for (int c = b.first; c < b.first + b.count; ++c) box.extend(m.centres[static_cast<size_t>(c)]);
    b.centre = 0.5 * (box.lower + box.upper);
    for (int c = b.first; c < b.first + b.count; ++c)
      b.radius = std::max(b.radius, (m.centres[static_cast<size_t>(c)] - b.centre).norm());
    b.radius += half_diagonal;
    m.blocks.push_back(b);
  }
  std::vector<Aabb> balls;
  balls.reserve(m.blocks.size());
  for (const VoxelMap::Block& b : m.blocks)
    balls.push_back({b.centre.array() - b.radius, b.centre.array() + b.radius});
  m.tree = BoxTree(balls);
  return m;
}

/// A link piece as the cell tests take it, in its link's frame: a segment along the local z
/// axis (half_length either side of the origin; a capsule link: from its frame's origin to the
/// next) with a radius, or a box with half-extents; padding included.
struct CellPieceSpec {
  bool box = false;
  bool link_segment = false;  // a capsule link: o_i → o_{i+1}
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  double half_length = 0.0, radius = 0.0;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// The box of b's image under T (it holds the image of every point of b).
Aabb transformedBox(const Aabb& b, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d c = T * (0.5 * (b.lower + b.upper));
  const Eigen::Vector3d h = T.linear().cwiseAbs() * (0.5 * (b.upper - b.lower));
  return {c - h, c + h};
}

/// The box of a piece's core (its segment, or its turned box) grown by `grow` [m].
Aabb coreBox(const CellPiece& p, double grow) {
  if (p.box) {
    const Eigen::Vector3d e = p.R.cwiseAbs() * p.half + Eigen::Vector3d::Constant(grow);
    return {p.centre - e, p.centre + e};
  }
  const Eigen::Vector3d g = Eigen::Vector3d::Constant(grow);
  return {p.a.cwiseMin(p.b) - g, p.a.cwiseMax(p.b) + g};
}

/// True if one of `pieces` (a map's frame) touches a cell of `vm`. Otherwise `*bound` (if
/// given) is lowered to a lower bound on their distance to every cell, and to `beyond`: blocks
/// farther than `beyond` from a piece are not visited, blocks whose ball bound is at least
/// `enough` count by that bound, the others cell by cell. With `within` (map frame), only the
/// cells that meet that box count. `hits`: scratch.
bool piecesTouchCells(const VoxelMap& vm, const CellPiece* pieces, int count, double enough,
                      double beyond, double* bound, std::vector<std::int32_t>& hits,
                      const Aabb* within = nullptr) {
  const double half = 0.5 * vm.h, half_diagonal = 0.5 * std::sqrt(3.0) * vm.h;
  Aabb centres;  // where the centres of the cells that meet `within` lie
  if (within) centres = {within->lower.array() - half, within->upper.array() + half};
  beyond = std::max({beyond, enough, 0.0});
  double best = bound ? *bound : std::numeric_limits<double>::infinity();
  for (int p = 0; p < count; ++p) {
    const CellPiece& piece = pieces[p];
    const double hit = piece.radius + half, miss = piece.radius + half_diagonal;
    hits.clear();
    vm.tree.query(coreBox(piece, piece.radius + std::max(0.0, std::min(beyond, best))), hits);
    for (const std::int32_t id : hits) {
      const VoxelMap::Block& block = vm.blocks[static_cast<size_t>(id)];
      if (within && !centres.overlaps(
                        {block.centre.array() - block.radius, block.centre.array() + block.radius}))
        continue;  // none of its cells meets `within`
      // The blocks' and cells' tests compare squared distances; roots only where a bound drops.
      const double r = piece.radius + block.radius;
      const double s = squaredCoreDistance(piece, block.centre);
      if (best + r > 0.0 && s > (best + r) * (best + r)) continue;  // farther than the bound
      const double ball = std::sqrt(s) - r;                         // from the block's ball [m]
      if (ball > 0.0 && (ball >= best || ball >= enough)) {
        best = std::min(best, ball);
        continue;
      }
      for (int k = block.first; k < block.first + block.count; ++k) {
        const Eigen::Vector3d& c = vm.centres[static_cast<size_t>(k)];
        if (within &&
            ((c - centres.lower).minCoeff() < 0.0 || (centres.upper - c).minCoeff() < 0.0))
          continue;
        const double sc = squaredCoreDistance(piece, c);
        if (sc <= hit * hit) return true;  // it holds the cell's point nearest the piece
        if (sc > miss * miss) {
          const double lower = best + miss;  // the cell lowers the bound iff √sc < lower
          if (lower > 0.0 && sc < lower * lower) best = std::sqrt(sc) - miss;
          continue;
        }
        if (piece.box) {
          if (boxesOverlap(piece.centre, piece.R, piece.half, c, Eigen::Vector3d::Constant(half)))
            return true;
          best = std::min(best, 0.0);
        } else {
          const Eigen::Vector3d g = Eigen::Vector3d::Constant(half);
          const double d = segmentBoxDistance(piece.a, piece.b, c - g, c + g) - piece.radius;
          if (d <= 0.0) return true;
          best = std::min(best, d);
        }
      }
    }
  }
  if (bound) *bound = std::min(best, beyond);
  return false;
}

}  // namespace

struct CollisionChecker::Impl {
  std::vector<ObstacleGeometry> obstacles;
  std::vector<VoxelMap> voxel_maps;    // occupancy obstacles (their octrees: not in the manager)
  std::vector<bool> in_manager;        // per obstacle piece
  std::vector<ObstacleGeometry> base;  // the robot's base shapes (world)
  std::vector<std::vector<LinkPiece>> links;  // per link (capsule links: none)
  PieceTag capsule_tag;                       // capsules: a link, its centre
  // Cell pieces per link (link frame; a capsule link: its segment), for links whose every
  // piece is a capsule, sphere or box (cell_direct); the others meet maps by FCL's octree.
  std::vector<std::vector<CellPieceSpec>> cell_pieces;
  std::vector<bool> cell_direct;
  bool cells_only = false;           // every obstacle a map, every link direct
  std::vector<Aabb> obstacle_boxes;  // per obstacle: its world box (checkMotion's bounds)
};

struct CollisionWorkspace::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> base;  // the robot's base pieces
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<std::shared_ptr<fcl::Capsuled>> capsules;  // per piece (nullptr if not a capsule)
  std::vector<std::unique_ptr<PieceObject>> links;       // link pieces, link by link
  std::vector<PieceObject*> piece_ptrs;                  // the same, as plain pointers
  std::vector<int> link_of;                              // per piece: its link
  std::vector<int> first_piece;                          // per link + 1: first piece
  std::vector<CellPiece> cell_world, cell_map;           // direct links' pieces, link by link
  std::vector<int> cell_first;                           // per link + 1: first cell piece
  std::vector<std::int32_t> block_hits;                  // a map's blocks near a piece
  std::vector<double> capsule_length;                    // per link: fixed capsule length, or 0
  std::vector<std::uint8_t> certified;                   // checkMotion: points a bound clears
  std::vector<double> step;                              // checkMotion: per link, per interval
  std::vector<double> curvature, rate;                   // checkMotion: second-order bounds
  std::vector<double> slack;                             // checkMotion: per link, at a point
  Eigen::VectorXd delta;                                 // checkMotion: joint step per interval
  bool second_order = false;
  std::vector<int> order;  // bisection order scratch
  std::deque<std::pair<int, int>> intervals;
};

CollisionWorkspace::CollisionWorkspace(const CollisionChecker& checker)
    : robot(checker.model()), impl(std::make_unique<Impl>()) {
  const RobotModel& model = checker.model();
  std::vector<fcl::CollisionObjectd*> objects;
  for (size_t k = 0; k < checker.impl_->obstacles.size(); ++k) {
    const ObstacleGeometry& g = checker.impl_->obstacles[k];
    auto obj = std::make_unique<fcl::CollisionObjectd>(g.geometry, g.pose);
    obj->setUserData(g.tag.get());
    obj->computeAABB();
    if (checker.impl_->in_manager[k]) objects.push_back(obj.get());
    impl->obstacles.push_back(std::move(obj));
  }
  for (const ObstacleGeometry& g : checker.impl_->base) {
    auto obj = std::make_unique<fcl::CollisionObjectd>(g.geometry, g.pose);
    obj->setUserData(g.tag.get());
    obj->computeAABB();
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

namespace {

/// Half-extents of the world box of a box, sphere, capsule or cylinder turned by R (false for
/// other geometries: FCL's box about their bounding sphere serves).
bool exactHalfExtent(const fcl::CollisionGeometryd& g, const Eigen::Matrix3d& R,
                     Eigen::Vector3d& half) {
  switch (g.getNodeType()) {
    case fcl::GEOM_BOX:
      half = R.cwiseAbs() * (0.5 * static_cast<const fcl::Boxd&>(g).side);
      return true;
    case fcl::GEOM_SPHERE:
      half = Eigen::Vector3d::Constant(static_cast<const fcl::Sphered&>(g).radius);
      return true;
    case fcl::GEOM_CAPSULE: {
      const auto& c = static_cast<const fcl::Capsuled&>(g);
      half = (0.5 * c.lz) * R.col(2).cwiseAbs() + Eigen::Vector3d::Constant(c.radius);
      return true;
    }
    case fcl::GEOM_CYLINDER: {
      const auto& c = static_cast<const fcl::Cylinderd&>(g);
      for (int i = 0; i < 3; ++i)
        half[i] = 0.5 * c.lz * std::abs(R(i, 2)) +
                  c.radius * std::sqrt(std::max(0.0, 1.0 - R(i, 2) * R(i, 2)));
      return true;
    }
    default:
      return false;
  }
}

/// Places shape link `i`'s pieces at its frame in `robot` (forward kinematics done): their world
/// boxes, exact where the shape allows, and unless `boxes_only` their poses too.
void placeShapeLink(const Workspace& robot, size_t i, const std::vector<LinkPiece>& pieces,
                    PieceObject* const* objects, bool boxes_only) {
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear() = robot.R[i + 1];
  frame.translation() = robot.o[i + 1];
  for (size_t k = 0; k < pieces.size(); ++k) {
    PieceObject& obj = *objects[k];
    const Eigen::Isometry3d pose = frame * pieces[k].local;
    Eigen::Vector3d half;
    if (!exactHalfExtent(*obj.collisionGeometry(), pose.linear(), half))
      obj.place(pose);
    else if (boxes_only)
      obj.setBox(pose.translation() - half, pose.translation() + half);
    else
      obj.place(pose, pose.translation() - half, pose.translation() + half);
  }
}

}  // namespace

void CollisionChecker::placeLinks(CollisionWorkspace& ws,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) const {
  forwardKinematics(model_, ws.robot, q);
  CollisionWorkspace::Impl& w = *ws.impl;
  for (int i = 0; i < model_.dof(); ++i) {
    const auto ui = static_cast<size_t>(i);
    const auto& pieces = impl_->links[ui];
    if (model_.linkGeometry(i).kind != LinkGeometry::Kind::Capsule) {
      placeShapeLink(ws.robot, ui, pieces,
                     w.piece_ptrs.data() + static_cast<size_t>(w.first_piece[ui]), false);
    } else {
      PieceObject& obj = *w.links[static_cast<size_t>(w.first_piece[ui])];
      const Eigen::Vector3d& a = ws.robot.o[ui];
      const Eigen::Vector3d& b = ws.robot.o[ui + 1];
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

void CollisionChecker::placeLinkBoxes(CollisionWorkspace& ws,
                                      const Eigen::Ref<const Eigen::VectorXd>& q) const {
  forwardKinematics(model_, ws.robot, q);
  CollisionWorkspace::Impl& w = *ws.impl;
  for (int i = 0; i < model_.dof(); ++i) {
    const auto ui = static_cast<size_t>(i);
    const auto& pieces = impl_->links[ui];
    if (model_.linkGeometry(i).kind == LinkGeometry::Kind::Capsule) {
      const auto p = static_cast<size_t>(w.first_piece[ui]);
      const Eigen::Vector3d& a = ws.robot.o[ui];
      const Eigen::Vector3d& b = ws.robot.o[ui + 1];
      const double r = w.capsules[p]->radius;
      w.links[p]->setBox(a.cwiseMin(b).array() - r, a.cwiseMax(b).array() + r);
      continue;
    }
    placeShapeLink(ws.robot, ui, pieces,
                   w.piece_ptrs.data() + static_cast<size_t>(w.first_piece[ui]), true);
  }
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
  // short of the segment's ends, by the second-order ones (ws.robot holds point s).
  auto reachOf = [&](bool second) {
    return stepsWithinAll(w.slack, w.step, second, w.rate, w.curvature,
                          static_cast<double>(segments));
  };
  double reach = reachOf(false);
  if (w.second_order && reach < std::max(s, segments - s)) {
    linkMotionRates(ws.robot, w.delta, w.rate);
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
    w.curvature.resize(w.step.size());
    w.rate.resize(w.step.size());
    w.second_order = linkMotionCurvature(w.delta, w.curvature);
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
      placeLinkBoxes(ws, q);  // the swept boxes need no contact test here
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
