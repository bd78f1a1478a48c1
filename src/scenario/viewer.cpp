// view.html: the run's data (link poses at trajectory rows, world versions, tip paths, node tips,
// power and energy per joint, summary.json) as JSON inside the page, with three.js inlined.
#include "armplan/scenario/viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>

#include "../util/json_text.hpp"
#include "armplan/robot/kinematics.hpp"
#include "viewer_assets.hpp"

namespace armplan {
namespace {

using detail::jsonString;
using detail::num;

/// `v` with at most `decimals` decimals and no trailing zeros (positions: 0.1 mm at 4).
void fixed(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[48];
  int len = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  if (std::memchr(buf, '.', static_cast<size_t>(len)) != nullptr) {
    while (len > 0 && buf[len - 1] == '0') --len;
    if (len > 0 && buf[len - 1] == '.') --len;
  }
  if (len == 2 && buf[0] == '-' && buf[1] == '0') len = 0;  // "-0" → "0"
  out.append(len == 0 ? "0" : std::string(buf, static_cast<size_t>(len)));
}

/// Position and unit quaternion (x, y, z, w) of a pose, 4 decimals each, comma-separated.
void poseNumbers(std::string& out, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Quaterniond qt(R);
  qt.normalize();
  const double c[7] = {p.x(), p.y(), p.z(), qt.x(), qt.y(), qt.z(), qt.w()};
  for (int k = 0; k < 7; ++k) {
    if (k) out += ',';
    fixed(out, c[k], k < 3 ? 4 : 5);
  }
}

std::string poseJson(const Eigen::Isometry3d& pose) {
  std::string s = "[";
  poseNumbers(s, pose.translation(), pose.linear());
  return s + "]";
}

/// A shape as the page builds it: kind, pose (parent ← shape) and its parameters.
std::string shapeJson(const Shape& s) {
  std::string j =
      "{\"kind\":\"" + std::string(toString(s.kind)) + "\",\"pose\":" + poseJson(s.pose);
  auto list = [&](const char* key, auto&& each, size_t count) {
    j += ",\"" + std::string(key) + "\":[";
    for (size_t i = 0; i < count; ++i) {
      if (i) j += ',';
      each(i);
    }
    j += ']';
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      list(
          "size", [&](size_t i) { fixed(j, s.size[static_cast<long>(i)], 5); }, 3);
      break;
    case Shape::Kind::Sphere:
      j += ",\"radius\":" + num(s.radius, 6);
      break;
    case Shape::Kind::Cylinder:
    case Shape::Kind::Capsule:
      j += ",\"radius\":" + num(s.radius, 6) + ",\"length\":" + num(s.length, 6);
      break;
    case Shape::Kind::Prism:
      list(
          "polygon", [&](size_t i) { fixed(j, s.polygon[i / 2][static_cast<long>(i % 2)], 5); },
          2 * s.polygon.size());
      j += ",\"height\":" + num(s.height, 6);
      break;
    case Shape::Kind::Mesh:
      list(
          "vertices", [&](size_t i) { fixed(j, s.vertices[i / 3][static_cast<long>(i % 3)], 5); },
          3 * s.vertices.size());
      list(
          "triangles", [&](size_t i) { j += std::to_string(s.triangles[i / 3][i % 3]); },
          3 * s.triangles.size());
      break;
    case Shape::Kind::Occupancy:
      j += ",\"voxel_size\":" + num(s.voxel_size, 9);
      list(
          "voxels", [&](size_t i) { fixed(j, s.voxels[i / 3][static_cast<long>(i % 3)], 5); },
          3 * s.voxels.size());
      break;
  }
  return j + "}";
}

/// Link i's geometry in frame i + 1 of the forward kinematics: a capsule between the origins of
/// frames i and i + 1 (as the checker places it), or shapes posed in frame i + 1.
std::string linkJson(const LinkGeometry& g) {
  if (g.kind == LinkGeometry::Kind::Capsule) return "{\"capsule\":" + num(g.radius, 6) + "}";
  std::vector<Shape> shapes = g.shapes;
  if (g.kind == LinkGeometry::Kind::Box) {
    Shape b;
    b.kind = Shape::Kind::Box;
    b.size = g.box_size;
    b.pose = g.box_pose;
    shapes = {b};
  }
  std::string j = "{\"shapes\":[";
  for (size_t k = 0; k < shapes.size(); ++k) j += (k ? "," : "") + shapeJson(shapes[k]);
  return j + "]}";
}

/// Shapes of every world version, each distinct (role, name, shape) once.
class ShapeTable {
 public:
  int index(const std::string& role, const std::string& name, const Shape& shape) {
    std::string entry = "{\"role\":\"" + role + "\",\"name\":" + jsonString(name) +
                        ",\"shape\":" + shapeJson(shape) + "}";
    auto [it, fresh] = ids_.emplace(entry, static_cast<int>(entries_.size()));
    if (fresh) entries_.push_back(std::move(entry));
    return it->second;
  }
  [[nodiscard]] std::string json() const {
    std::string j = "[";
    for (size_t k = 0; k < entries_.size(); ++k) j += (k ? ",\n" : "") + entries_[k];
    return j + "]";
  }

 private:
  std::map<std::string, int> ids_;
  std::vector<std::string> entries_;
};

/// The rows of `tr` the page animates: all, or every k-th (and the last) above kViewerMaxFrames.
std::vector<size_t> frameRows(const Trajectory& tr) {
  std::vector<size_t> rows;
  const size_t n = tr.samples();
  if (n == 0) return rows;
  const size_t stride = (n + kViewerMaxFrames - 1) / kViewerMaxFrames;
  for (size_t k = 0; k < n; k += stride) rows.push_back(k);
  if (rows.back() != n - 1) rows.push_back(n - 1);
  return rows;
}

void appendPoint(std::string& out, const Eigen::Vector3d& p) {
  if (out.back() != '[') out += ',';
  for (int k = 0; k < 3; ++k) {
    if (k) out += ',';
    fixed(out, p[k], 4);
  }
}

}  // namespace

std::string viewerHtml(const Scenario& s, const Setup& setup, const RunResult& run,
                       const Trajectory& tr, const std::string& summary_json) {
  const RobotModel& model = *setup.model;
  const Roadmap& rm = run.roadmap;
  const int n = model.dof();
  const auto un = static_cast<size_t>(n);
  Workspace ws(model);
  std::ostringstream d;
  const Eigen::Vector3d up = model.gravity().norm() > 0
                                 ? Eigen::Vector3d(-model.gravity().normalized())
                                 : Eigen::Vector3d::UnitZ();
  d << "{\"name\":" << jsonString(s.name) << ",\"description\":" << jsonString(s.description)
    << ",\"robot\":" << jsonString(s.robot.name) << ",\"dof\":" << n
    << ",\"up\":" << detail::jsonArray(up, 6) << ",\"has_energy\":" << (s.energy ? "true" : "false")
    << ",\n\"summary\":" << summary_json << ",\n\"links\":[";
  for (int i = 0; i < n; ++i) d << (i ? "," : "") << linkJson(model.linkGeometry(i));
  d << "]";

  // World versions and the initial estimate.
  ShapeTable table;
  d << ",\n\"estimate\":[";
  for (size_t k = 0; k < s.world.obstacles.size(); ++k)
    d << (k ? "," : "")
      << table.index("estimate", s.world.obstacles[k].name, s.world.obstacles[k].shape);
  d << "],\n\"base\":[";  // the robot's base shapes: fixed, drawn as part of the arm
  for (size_t k = 0; k < model.baseShapes().size(); ++k)
    d << (k ? "," : "")
      << table.index("base", "base shape " + std::to_string(k + 1), model.baseShapes()[k]);
  d << "],\n\"worlds\":[";
  for (size_t v = 0; v < run.worlds.size(); ++v) {
    const World& w = run.worlds[v];
    const double t = v < run.world_times.size() ? run.world_times[v] : 0.0;
    d << (v ? ",\n" : "") << "{\"t\":" << num(t, 9) << ",\"event\":"
      << jsonString(v == 0 || v > run.fired.size() ? std::string() : run.fired[v - 1])
      << ",\"shapes\":[";
    bool first = true;
    for (const Obstacle& o : w.obstacles) {
      d << (first ? "" : ",") << table.index("obstacle", o.name, o.shape);
      first = false;
    }
    for (const HazardZone& z : w.hazards) {
      d << (first ? "" : ",") << table.index(z.forbidden ? "forbidden" : "hazard", z.name, z.shape);
      first = false;
    }
    d << "]}";
  }
  d << "],\n\"geometry\":" << table.json();

  // Frames: the pose of every forward-kinematics frame (0 = base … n) and the tip, at rows of
  // the executed trajectory; the series at the same rows.
  const std::vector<size_t> rows = frameRows(tr);
  std::string times = "[", poses = "[", tip = "[", series_a = "[", series_b = "[";
  Eigen::VectorXd q(n);
  for (size_t r : rows) {
    if (times.size() > 1) {
      times += ',';
      poses += ',';
      series_a += ',';
      series_b += ',';
    }
    fixed(times, tr.t[r], 4);
    for (int j = 0; j < n; ++j) q[j] = tr.q[r * un + static_cast<size_t>(j)];
    forwardKinematics(model, ws, q);
    for (int f = 0; f <= n; ++f) {
      if (f) poses += ',';
      poseNumbers(poses, ws.o[static_cast<size_t>(f)], ws.R[static_cast<size_t>(f)]);
    }
    appendPoint(tip, tipPose(model, ws).translation());
    for (size_t j = 0; j < un; ++j) {
      if (j) {
        series_a += ',';
        series_b += ',';
      }
      const size_t k = r * un + j;
      if (s.energy) {
        series_a += num(tr.voltage[k] * tr.current[k], 5);
        series_b += num(tr.energy[k], 6);
      } else {
        fixed(series_a, tr.q[k], 5);
        fixed(series_b, tr.qd[k], 5);
      }
    }
  }
  d << ",\n\"frames\":{\"t\":" << times << "],\n\"pose\":" << poses << "],\n\"tip\":" << tip
    << "]},\n\"series\":{\"a\":" << series_a << "],\n\"b\":" << series_b
    << "],\n\"a_label\":" << jsonString(s.energy ? "electrical power [W]" : "joint position [rad]")
    << ",\"b_label\":" << jsonString(s.energy ? "cumulative energy [J]" : "joint velocity [rad/s]")
    << "}";

  // The initial plan's tip path: the first leg's planned motion (smooth mode), or the straight
  // joint-space edges of the initial path (rest-to-rest edges move along them).
  std::string plan = "[";
  if (!run.legs.empty()) {
    const SmoothTrajectory& traj = run.legs.front().motion.trajectory;
    Eigen::VectorXd qd(n), qdd(n);
    const int samples = 600;
    for (int k = 0; k <= samples; ++k) {
      traj.sample(traj.duration() * k / samples, q, qd, qdd);
      appendPoint(plan, tipPose(model, ws, q).translation());
    }
  } else {
    for (size_t k = 0; k + 1 < run.initial_path.size(); ++k) {
      const Eigen::VectorXd a = rm.configs.col(run.initial_path[k]);
      const Eigen::VectorXd b = rm.configs.col(run.initial_path[k + 1]);
      for (int m = 0; m <= 24; ++m)
        appendPoint(plan, tipPose(model, ws, a + (b - a) * (m / 24.0)).translation());
    }
  }
  d << ",\n\"plan_tip\":" << plan << "]";

  std::string nodes = "[";
  const auto count = static_cast<size_t>(rm.numNodes());
  const size_t stride = std::max<size_t>(1, (count + kViewerMaxNodes - 1) / kViewerMaxNodes);
  for (size_t i = 0; i < count; i += stride) appendPoint(nodes, rm.tips.col(static_cast<long>(i)));
  d << ",\n\"nodes\":" << nodes
    << "],\"start_tip\":" << detail::jsonArray(rm.tips.col(setup.start), 6)
    << ",\"goal_tip\":" << detail::jsonArray(rm.tips.col(setup.goal), 6);

  d << ",\n\"replans\":[";
  for (size_t k = 0; k < run.replans.size(); ++k) {
    const ReplanRecord& r = run.replans[k];
    std::string events;
    for (size_t e = 0; e < r.events.size(); ++e) events += (e ? ", " : "") + r.events[e];
    d << (k ? ",\n" : "") << "{\"t\":" << num(r.motion_time, 9)
      << ",\"events\":" << jsonString(events) << ",\"trigger\":" << jsonString(r.trigger)
      << ",\"motion\":" << jsonString(toString(r.motion))
      << ",\"found\":" << (r.status == PlanStatus::NoPath ? "false" : "true") << "}";
  }
  d << "]}";

  // '<' only occurs inside JSON strings: escaped, the data cannot close its script element.
  std::string data;
  for (char c : d.str()) {
    if (c == '<')
      data += "\\u003c";
    else
      data += c;
  }
  std::string page(detail::viewerPage());
  const std::string marker = "<!--ARMPLAN:SCRIPTS-->";
  const size_t at = page.find(marker);
  std::string scripts = "<script type=\"application/json\" id=\"armplan-data\">" + data +
                        "</script>\n<script>" + std::string(detail::threeJs()) +
                        "</script>\n<script>" + std::string(detail::orbitControlsJs()) +
                        "</script>\n<script>" + std::string(detail::viewerJs()) + "</script>\n";
  page.replace(at, marker.size(), scripts);
  return page;
}

}  // namespace armplan
