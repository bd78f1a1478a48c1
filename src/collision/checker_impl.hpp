#pragma once
// Internal: the collision checker's state (checker.cpp) and the pieces its parts share: the base
// shapes (base_shapes.cpp), the occupancy maps' cell tests (voxel_map.cpp), the link pieces'
// placement (fcl_pieces.cpp) and the motion checks (motion_check.cpp).

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/capsule.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "armplan/collision/box_tree.hpp"
#include "armplan/collision/checker.hpp"
#include "armplan/robot/kinematics.hpp"
#include "cell_tests.hpp"
#include "fcl_pieces.hpp"

namespace armplan::detail {

/// One FCL piece of an obstacle (or of the robot's base) posed in the world, with its tag.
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

/// FCL pieces of `shape` posed in the world, tagged as obstacle `index` (-1: part of the robot).
std::vector<ObstacleGeometry> worldPieces(const Shape& shape, int index);
/// True if the world-posed pieces `a` and `b` touch.
bool piecesTouch(const std::vector<ObstacleGeometry>& a, const std::vector<ObstacleGeometry>& b);
/// The world-posed pieces of the robot's base shapes.
std::vector<ObstacleGeometry> basePieces(const RobotModel& model);

/// An occupancy obstacle's cells in blocks, its octree at Impl::obstacles[piece].
VoxelMap voxelMap(const Shape& s, size_t piece);
/// The box of b's image under T (it holds the image of every point of b).
Aabb transformedBox(const Aabb& b, const Eigen::Isometry3d& T);
/// The box of a piece's core (its segment, or its turned box) grown by `grow` [m].
Aabb coreBox(const CellPiece& p, double grow);
/// True if one of `pieces` (a map's frame) touches a cell of `vm`. Otherwise `*bound` (if
/// given) is lowered to a lower bound on their distance to every cell, and to `beyond`: blocks
/// farther than `beyond` from a piece are not visited, blocks whose ball bound is at least
/// `enough` count by that bound, the others cell by cell. With `within` (map frame), only the
/// cells that meet that box count. `hits`: scratch.
bool piecesTouchCells(const VoxelMap& vm, const CellPiece* pieces, int count, double enough,
                      double beyond, double* bound, std::vector<std::int32_t>& hits,
                      const Aabb* within = nullptr);

/// Places shape link `i`'s pieces at its frame in `robot` (forward kinematics done): their world
/// boxes, exact where the shape allows, and unless `boxes_only` their poses too.
void placeShapeLink(const Workspace& robot, size_t i, const std::vector<LinkPiece>& pieces,
                    PieceObject* const* objects, bool boxes_only);

}  // namespace armplan::detail

namespace armplan {

struct CollisionChecker::Impl {
  std::vector<detail::ObstacleGeometry> obstacles;
  std::vector<detail::VoxelMap>
      voxel_maps;                // occupancy obstacles (their octrees: not in the manager)
  std::vector<bool> in_manager;  // per obstacle piece
  std::vector<detail::ObstacleGeometry> base;         // the robot's base shapes (world)
  std::vector<std::vector<detail::LinkPiece>> links;  // per link (capsule links: none)
  detail::PieceTag capsule_tag;                       // capsules: a link, its centre
  // Cell pieces per link (link frame; a capsule link: its segment), for links whose every
  // piece is a capsule, sphere or box (cell_direct); the others meet maps by FCL's octree.
  std::vector<std::vector<detail::CellPieceSpec>> cell_pieces;
  std::vector<bool> cell_direct;
  bool cells_only = false;           // every obstacle a map, every link direct
  std::vector<Aabb> obstacle_boxes;  // per obstacle: its world box (checkMotion's bounds)
};

struct CollisionWorkspace::Impl {
  std::vector<std::unique_ptr<detail::PieceObject>> obstacles;
  std::vector<std::unique_ptr<detail::PieceObject>> base;  // the robot's base pieces
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<std::shared_ptr<fcl::Capsuled>> capsules;     // per piece (nullptr if not a capsule)
  std::vector<std::unique_ptr<detail::PieceObject>> links;  // link pieces, link by link
  std::vector<detail::PieceObject*> piece_ptrs;             // the same, as plain pointers
  std::vector<int> link_of;                                 // per piece: its link
  std::vector<int> first_piece;                             // per link + 1: first piece
  std::vector<detail::CellPiece> cell_world, cell_map;      // direct links' pieces, link by link
  std::vector<int> cell_first;                              // per link + 1: first cell piece
  std::vector<std::int32_t> block_hits;                     // a map's blocks near a piece
  std::vector<double> capsule_length;                       // per link: fixed capsule length, or 0
  std::vector<std::uint8_t> certified;                      // checkMotion: points a bound clears
  std::vector<double> step;                                 // checkMotion: per link, per interval
  std::vector<double> jerk, rate, accel;                    // checkMotion: third-order bounds
  std::vector<double> slack;                                // checkMotion: per link, at a point
  Eigen::VectorXd delta;                                    // checkMotion: joint step per interval
  bool third_order = false;
  std::vector<int> order;  // bisection order scratch
  std::deque<std::pair<int, int>> intervals;
};

}  // namespace armplan
