// The robot's base shapes against obstacles: what overlaps them, and the occupancy cells and
// sensed points they account for.
#include <functional>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"
#include "checker_impl.hpp"
#include "voxel_blocks.hpp"

namespace armplan {

using namespace detail;  // NOLINT(google-build-using-namespace): the checker's own pieces

namespace detail {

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

bool piecesTouch(const std::vector<ObstacleGeometry>& a, const std::vector<ObstacleGeometry>& b) {
  ContactQuery query;
  for (const ObstacleGeometry& x : a)
    for (const ObstacleGeometry& y : b) {
      PieceObject ox(x.geometry, x.pose), oy(y.geometry, y.pose);
      ox.setUserData(x.tag.get());
      oy.setUserData(y.tag.get());
      if (ox.getAABB().overlap(oy.getAABB()) && touches(&ox, &oy, query)) return true;
    }
  return false;
}

std::vector<ObstacleGeometry> basePieces(const RobotModel& model) {
  std::vector<ObstacleGeometry> out;
  for (const Shape& b : model.baseShapes())
    for (ObstacleGeometry& g : worldPieces(b, -1)) out.push_back(std::move(g));
  return out;
}

}  // namespace detail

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

}  // namespace armplan
