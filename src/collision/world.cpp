// Shapes of the world: validation, bounds, polygon triangulation, closed meshes.
#include "armplan/collision/world.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <type_traits>

#include "armplan/error.hpp"

namespace armplan {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

double signedArea(const std::vector<Eigen::Vector2d>& p) {
  double area = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * area;
}

bool segmentsCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

void positive(double v, const std::string& where, const char* field) {
  if (!std::isfinite(v) || v <= 0.0 || v > kMaxWorldExtent)
    throw Error(where + ": " + field + " must be in (0, " + std::to_string(kMaxWorldExtent) +
                "] m, got " + std::to_string(v));
}

void withinWorld(double v, const std::string& where, const char* field) {
  if (!std::isfinite(v) || std::abs(v) > kMaxWorldExtent)
    throw Error(where + ": " + field + " must be finite and within ±" +
                std::to_string(kMaxWorldExtent) + " m, got " + std::to_string(v));
}

}  // namespace

std::optional<size_t> World::findObstacle(const std::string& name) const {
  for (size_t i = 0; i < obstacles.size(); ++i)
    if (obstacles[i].name == name) return i;
  return std::nullopt;
}

bool isConvexPolygon(const std::vector<Eigen::Vector2d>& p) {
  const double sign = signedArea(p) >= 0 ? 1.0 : -1.0;
  for (size_t i = 0; i < p.size(); ++i)
    if (sign * cross(p[i], p[(i + 1) % p.size()], p[(i + 2) % p.size()]) < -1e-12) return false;
  return true;
}

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Eigen::Vector2d>& polygon) {
  const int n = static_cast<int>(polygon.size());
  if (n < 3 || std::abs(signedArea(polygon)) < 1e-14)
    throw Error("polygon must have at least 3 vertices and non-zero area");
  // Ear clipping on a circular list, O(n^2): clipping an ear changes the ear status of its
  // two neighbours only, so only they are re-tested; a full re-scan runs before giving up.
  const bool ccw = signedArea(polygon) > 0;
  std::vector<int> prev(static_cast<size_t>(n)), next(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, c = (i + 1) % n;
    prev[static_cast<size_t>(i)] = ccw ? a : c;
    next[static_cast<size_t>(i)] = ccw ? c : a;
  }
  auto pt = [&](int k) -> const Eigen::Vector2d& { return polygon[static_cast<size_t>(k)]; };
  // Only reflex (or flat) corners can lie inside a convex corner's triangle; a clip can turn a
  // neighbour from reflex to convex, never back, so the reflex list only shrinks.
  auto corner = [&](int b) {
    return cross(pt(prev[static_cast<size_t>(b)]), pt(b), pt(next[static_cast<size_t>(b)]));
  };
  std::vector<char> reflex(static_cast<size_t>(n)), removed(static_cast<size_t>(n), 0);
  std::vector<int> reflex_list;
  for (int k = 0; k < n; ++k)
    if ((reflex[static_cast<size_t>(k)] = corner(k) <= 1e-15)) reflex_list.push_back(k);
  size_t live_reflex = reflex_list.size();
  auto isEar = [&](int b) {
    const int a = prev[static_cast<size_t>(b)], c = next[static_cast<size_t>(b)];
    if (reflex[static_cast<size_t>(b)]) return false;
    for (int k : reflex_list) {
      if (removed[static_cast<size_t>(k)] || !reflex[static_cast<size_t>(k)] || k == a || k == c)
        continue;
      if (cross(pt(a), pt(b), pt(k)) >= 0 && cross(pt(b), pt(c), pt(k)) >= 0 &&
          cross(pt(c), pt(a), pt(k)) >= 0)
        return false;
    }
    return true;
  };
  std::vector<char> ear(static_cast<size_t>(n));
  std::vector<int> stack;
  auto rescan = [&](int from) {
    int k = from;
    do {
      ear[static_cast<size_t>(k)] = isEar(k) ? 1 : 0;
      if (ear[static_cast<size_t>(k)]) stack.push_back(k);
      k = next[static_cast<size_t>(k)];
    } while (k != from);
  };
  rescan(0);
  std::vector<std::array<int, 3>> tris;
  tris.reserve(static_cast<size_t>(n - 2));
  int remaining = n, last = 0;
  bool rescanned = false;
  while (remaining > 3) {
    if (stack.empty()) {
      if (rescanned) throw Error("polygon is not simple (self-intersecting)");
      rescanned = true;
      rescan(last);
      continue;
    }
    const int b = stack.back();
    stack.pop_back();
    if (removed[static_cast<size_t>(b)] || !ear[static_cast<size_t>(b)]) continue;
    const int a = prev[static_cast<size_t>(b)], c = next[static_cast<size_t>(b)];
    tris.push_back({a, b, c});
    removed[static_cast<size_t>(b)] = 1;
    next[static_cast<size_t>(a)] = c;
    prev[static_cast<size_t>(c)] = a;
    --remaining;
    rescanned = false;
    last = a;
    for (int k : {a, c}) {
      const bool was = reflex[static_cast<size_t>(k)], now = corner(k) <= 1e-15;
      reflex[static_cast<size_t>(k)] = now;
      if (was && !now) --live_reflex;
      if (!was && now) {  // only through rounding; kept so no corner is missed
        reflex_list.push_back(k);
        ++live_reflex;
      }
    }
    if (2 * live_reflex < reflex_list.size())
      std::erase_if(reflex_list, [&](int k) {
        return removed[static_cast<size_t>(k)] || !reflex[static_cast<size_t>(k)];
      });
    for (int k : {a, c}) {
      ear[static_cast<size_t>(k)] = isEar(k) ? 1 : 0;
      if (ear[static_cast<size_t>(k)]) stack.push_back(k);
    }
  }
  const int a = prev[static_cast<size_t>(last)], c = next[static_cast<size_t>(last)];
  tris.push_back({a, last, c});
  return tris;
}

void validateShape(const Shape& s, const std::string& where) {
  if (!s.pose.matrix().allFinite()) throw Error(where + ": pose must be finite");
  // A sheared or scaled "rotation" (e.g. from a perception pipeline's float matrices) would
  // make FCL's objects and the bounding boxes disagree.
  const Eigen::Matrix3d R = s.pose.linear();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= 1e-6) || !(R.determinant() > 0.0))
    throw Error(where + ": the pose's rotation is not a rotation (R^T R deviates from I by " +
                std::to_string(off) + ", det " + std::to_string(R.determinant()) + ")");
  for (int i = 0; i < 3; ++i) withinWorld(s.pose.translation()[i], where, "position");
  switch (s.kind) {
    case Shape::Kind::Box:
      for (int i = 0; i < 3; ++i) positive(s.size[i], where, "size");
      break;
    case Shape::Kind::Sphere:
      positive(s.radius, where, "radius");
      break;
    case Shape::Kind::Cylinder:
    case Shape::Kind::Capsule:
      positive(s.radius, where, "radius");
      positive(s.length, where, "length");
      break;
    case Shape::Kind::Prism: {
      positive(s.height, where, "height");
      if (s.polygon.size() < 3)
        throw Error(where + ": polygon needs at least 3 vertices, got " +
                    std::to_string(s.polygon.size()));
      if (s.polygon.size() > kMaxPolygonVertices)
        throw Error(where + ": polygon has " + std::to_string(s.polygon.size()) +
                    " vertices, more than the limit of " + std::to_string(kMaxPolygonVertices));
      for (const auto& v : s.polygon) {
        withinWorld(v.x(), where, "polygon");
        withinWorld(v.y(), where, "polygon");
      }
      const size_t n = s.polygon.size();
      for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 2; j < n; ++j) {
          if (i == 0 && j == n - 1) continue;
          if (segmentsCross(s.polygon[i], s.polygon[(i + 1) % n], s.polygon[j],
                            s.polygon[(j + 1) % n]))
            throw Error(where + ": polygon edges " + std::to_string(i + 1) + " and " +
                        std::to_string(j + 1) + " cross (the polygon must be simple)");
        }
      try {
        (void)triangulatePolygon(s.polygon);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
      break;
    }
    case Shape::Kind::Mesh:
      if (s.vertices.empty() || s.triangles.empty())
        throw Error(where + ": mesh needs vertices and triangles");
      if (s.vertices.size() > kMaxMeshElements || s.triangles.size() > kMaxMeshElements)
        throw Error(where + ": mesh has more than " + std::to_string(kMaxMeshElements) +
                    " vertices or triangles");
      for (const auto& v : s.vertices)
        for (int i = 0; i < 3; ++i) withinWorld(v[i], where, "mesh vertex");
      for (const auto& t : s.triangles)
        for (int k : t)
          if (k < 0 || k >= static_cast<int>(s.vertices.size()))
            throw Error(where + ": triangle index " + std::to_string(k) + " is outside [0, " +
                        std::to_string(s.vertices.size()) + ")");
      break;
    case Shape::Kind::Occupancy: {
      if (!(s.voxel_size >= kMinVoxelSize && s.voxel_size <= kMaxVoxelSize))
        throw Error(where + ": voxel size must be in [" + std::to_string(kMinVoxelSize) + ", " +
                    std::to_string(kMaxVoxelSize) + "] m, got " + std::to_string(s.voxel_size));
      if (s.voxels.size() > kMaxOccupancyVoxels)
        throw Error(where + ": " + std::to_string(s.voxels.size()) +
                    " voxels, more than the limit of " + std::to_string(kMaxOccupancyVoxels));
      std::array<double, 3> last{};
      for (size_t k = 0; k < s.voxels.size(); ++k) {
        std::array<double, 3> cell{};
        for (int i = 0; i < 3; ++i) {
          withinWorld(s.voxels[k][i], where, "voxel centre");
          cell[static_cast<size_t>(i)] = s.voxels[k][i] / s.voxel_size - 0.5;
          if (std::abs(cell[static_cast<size_t>(i)] - std::round(cell[static_cast<size_t>(i)])) >
              1e-6)
            throw Error(where + ": voxel " + std::to_string(k + 1) +
                        " is not the centre of a grid cell ((k + 1/2) * voxel_size)");
          cell[static_cast<size_t>(i)] = std::round(cell[static_cast<size_t>(i)]);
        }
        if (k > 0 && !(last < cell))
          throw Error(where + ": voxels must be distinct and ascending (x, then y, then z)");
        last = cell;
      }
      break;
    }
  }
}

Aabb shapeAabb(const Shape& s) {
  Aabb box;
  auto addLocalBox = [&](const Eigen::Vector3d& half) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(),
                                   (c & 4 ? 1 : -1) * half.z());
      box.extend(s.pose * corner);
    }
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      addLocalBox(0.5 * s.size);
      break;
    case Shape::Kind::Sphere:
      box.extend(s.pose.translation());
      box.inflate(s.radius);
      break;
    case Shape::Kind::Cylinder:
      addLocalBox({s.radius, s.radius, 0.5 * s.length});
      break;
    case Shape::Kind::Capsule:
      addLocalBox({s.radius, s.radius, 0.5 * s.length + s.radius});
      break;
    case Shape::Kind::Prism:
      for (const auto& v : s.polygon)
        for (double z : {-0.5 * s.height, 0.5 * s.height})
          box.extend(s.pose * Eigen::Vector3d(v.x(), v.y(), z));
      break;
    case Shape::Kind::Mesh:
      for (const auto& v : s.vertices) box.extend(s.pose * v);
      break;
    case Shape::Kind::Occupancy: {
      if (s.voxels.empty()) break;
      Eigen::Vector3d lo = s.voxels.front(), hi = lo;
      for (const auto& c : s.voxels) {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
      const Eigen::Vector3d half = 0.5 * (hi - lo) + Eigen::Vector3d::Constant(0.5 * s.voxel_size);
      const Eigen::Vector3d mid = 0.5 * (lo + hi);
      for (int c = 0; c < 8; ++c)
        box.extend(s.pose *
                   (mid + Eigen::Vector3d((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(),
                                          (c & 4 ? 1 : -1) * half.z())));
      break;
    }
  }
  return box;
}

double shapeBoundingRadius(const Shape& s) {
  switch (s.kind) {
    case Shape::Kind::Box:
      return 0.5 * s.size.norm();
    case Shape::Kind::Sphere:
      return s.radius;
    case Shape::Kind::Cylinder:
      return std::hypot(s.radius, 0.5 * s.length);
    case Shape::Kind::Capsule:
      return s.radius + 0.5 * s.length;
    case Shape::Kind::Prism: {
      double r = 0.0;
      for (const auto& v : s.polygon) r = std::max(r, std::hypot(v.norm(), 0.5 * s.height));
      return r;
    }
    case Shape::Kind::Mesh: {
      double r = 0.0;
      for (const auto& v : s.vertices) r = std::max(r, v.norm());
      return r;
    }
    case Shape::Kind::Occupancy: {
      double r = 0.0;
      for (const auto& c : s.voxels) r = std::max(r, c.norm());
      return s.voxels.empty() ? 0.0 : r + 0.5 * std::sqrt(3.0) * s.voxel_size;
    }
  }
  return 0.0;
}

bool isClosedMesh(const std::vector<Eigen::Vector3d>& vertices,
                  const std::vector<std::array<int, 3>>& triangles) {
  // Canonical vertex per position, then each directed edge must appear once and its reverse
  // once.
  std::map<std::array<double, 3>, int> id;
  std::vector<int> canon(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i)
    canon[i] =
        id.try_emplace({vertices[i].x(), vertices[i].y(), vertices[i].z()}, static_cast<int>(i))
            .first->second;
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = canon[static_cast<size_t>(t[static_cast<size_t>(k)])];
      const int b = canon[static_cast<size_t>(t[static_cast<size_t>((k + 1) % 3)])];
      if (a == b) return false;  // degenerate triangle
      if (++directed[{a, b}] > 1) return false;
    }
  for (const auto& [e, count] : directed)
    if (!directed.contains({e.second, e.first})) return false;
  return !triangles.empty();
}

double windingNumber(const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const Eigen::Vector3d& p) {
  // Van Oosterom & Strackee: tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|).
  double total = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[static_cast<size_t>(t[0])] - p;
    const Eigen::Vector3d b = vertices[static_cast<size_t>(t[1])] - p;
    const Eigen::Vector3d c = vertices[static_cast<size_t>(t[2])] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * 3.141592653589793);
}

namespace {

template <class T>
bool sameField(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, Eigen::Isometry3d>)
    return a.matrix() == b.matrix();
  else
    return a == b;
}

}  // namespace

const char* toString(Shape::Kind kind) {
  switch (kind) {
    case Shape::Kind::Box:
      return "box";
    case Shape::Kind::Sphere:
      return "sphere";
    case Shape::Kind::Cylinder:
      return "cylinder";
    case Shape::Kind::Capsule:
      return "capsule";
    case Shape::Kind::Prism:
      return "prism";
    case Shape::Kind::Mesh:
      return "mesh";
    case Shape::Kind::Occupancy:
      return "occupancy";
  }
  return "?";
}

bool operator==(const Shape& a, const Shape& b) {
  // Visit a's fields and b's in step: the k-th field of one against the k-th of the other.
  std::vector<const void*> fields;
  forEachShapeField(b, [&](const auto& f) { fields.push_back(&f); });
  size_t k = 0;
  bool same = true;
  forEachShapeField(a, [&](const auto& f) {
    using T = std::remove_cvref_t<decltype(f)>;
    same = same && sameField(f, *static_cast<const T*>(fields[k]));
    ++k;
  });
  return same;
}

}  // namespace armplan

namespace armplan {

void validateNames(const World& world) {
  std::set<std::string> seen;
  for (const Obstacle& o : world.obstacles)
    if (!seen.insert(o.name).second) throw Error("two obstacles are named '" + o.name + "'");
  seen.clear();
  for (const HazardZone& z : world.hazards)
    if (!seen.insert(z.name).second) throw Error("two hazard zones are named '" + z.name + "'");
}

}  // namespace armplan
