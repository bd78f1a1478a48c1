// A run's outputs: console summary, path and trajectory CSV, SVG plots, and writing them all
// (summary.json is summary_json.cpp's, view.html viewer.cpp's).
#include "armplan/scenario/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "../util/chart.hpp"
#include "../util/json_text.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/error.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/scenario/viewer.hpp"
#include "run_steps.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using detail::num;

std::string idList(const std::vector<NodeId>& p) {
  std::string s;
  for (size_t i = 0; i < p.size(); ++i) s += (i ? " " : "") + std::to_string(p[i]);
  return s;
}

const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

/// 2-D convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Projection onto (x, up) with up = −gravity (or y if gravity is along x or zero).
struct Projection {
  Eigen::Vector3d up;
  Eigen::Vector3d right;
  explicit Projection(const Eigen::Vector3d& gravity) {
    up = gravity.norm() > 0 ? Eigen::Vector3d(-gravity.normalized()) : Eigen::Vector3d::UnitY();
    right = Eigen::Vector3d::UnitX() - up * up.x();
    if (right.norm() < 1e-6) right = Eigen::Vector3d::UnitY() - up * up.y();
    right.normalize();
  }
  [[nodiscard]] Eigen::Vector2d operator()(const Eigen::Vector3d& p) const {
    return {p.dot(right), p.dot(up)};
  }
};

/// Outline polygons of a shape's projection (one per convex piece).
std::vector<std::vector<Eigen::Vector2d>> outlines(const Shape& s, const Projection& P) {
  std::vector<std::vector<Eigen::Vector3d>> pieces(1);
  auto circle = [&](const Eigen::Vector3d& c, double r, std::vector<Eigen::Vector3d>& out) {
    for (int a = 0; a < 24; ++a)
      for (int b = 0; b < 12; ++b) {
        const double th = 2 * M_PI * a / 24, ph = M_PI * b / 11;
        out.push_back(c + r * Eigen::Vector3d(std::cos(th) * std::sin(ph),
                                              std::sin(th) * std::sin(ph), std::cos(ph)));
      }
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      for (int c = 0; c < 8; ++c)
        pieces[0].push_back(s.pose * Eigen::Vector3d((c & 1 ? 0.5 : -0.5) * s.size.x(),
                                                     (c & 2 ? 0.5 : -0.5) * s.size.y(),
                                                     (c & 4 ? 0.5 : -0.5) * s.size.z()));
      break;
    case Shape::Kind::Sphere:
      circle(s.pose.translation(), s.radius, pieces[0]);
      break;
    case Shape::Kind::Cylinder:
      for (int a = 0; a < 48; ++a)
        for (double z : {-0.5 * s.length, 0.5 * s.length})
          pieces[0].push_back(s.pose * Eigen::Vector3d(s.radius * std::cos(2 * M_PI * a / 48),
                                                       s.radius * std::sin(2 * M_PI * a / 48), z));
      break;
    case Shape::Kind::Capsule:
      circle(s.pose * Eigen::Vector3d(0, 0, -0.5 * s.length), s.radius, pieces[0]);
      circle(s.pose * Eigen::Vector3d(0, 0, 0.5 * s.length), s.radius, pieces[0]);
      break;
    case Shape::Kind::Prism: {
      pieces.clear();
      std::vector<std::array<int, 3>> tris;
      if (isConvexPolygon(s.polygon)) {
        pieces.emplace_back();
        for (const auto& v : s.polygon)
          for (double z : {-0.5 * s.height, 0.5 * s.height})
            pieces.back().push_back(s.pose * Eigen::Vector3d(v.x(), v.y(), z));
      } else {
        for (const auto& t : triangulatePolygon(s.polygon)) {
          pieces.emplace_back();
          for (int k : t)
            for (double z : {-0.5 * s.height, 0.5 * s.height})
              pieces.back().push_back(s.pose *
                                      Eigen::Vector3d(s.polygon[static_cast<size_t>(k)].x(),
                                                      s.polygon[static_cast<size_t>(k)].y(), z));
        }
      }
      break;
    }
    case Shape::Kind::Mesh:
      for (const auto& v : s.vertices) pieces[0].push_back(s.pose * v);
      break;
    case Shape::Kind::Occupancy:  // one piece per voxel
      pieces.clear();
      for (const auto& v : s.voxels) {
        pieces.emplace_back();
        for (int c = 0; c < 8; ++c)
          pieces.back().push_back(
              s.pose * (v + 0.5 * s.voxel_size *
                                Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1)));
      }
      break;
  }
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (const auto& piece : pieces) {
    std::vector<Eigen::Vector2d> p2;
    for (const auto& p : piece) p2.push_back(P(p));
    out.push_back(hull(p2));
  }
  return out;
}

class Svg {
 public:
  Svg(double x0, double y0, double x1, double y1, int width, int height)
      : x0_(x0), y0_(y0), height_(height) {
    sx_ = width / std::max(x1 - x0, 1e-9);
    sy_ = height / std::max(y1 - y0, 1e-9);
    s_ = std::min(sx_, sy_);
  }
  void equalAspect() { sx_ = sy_ = s_; }
  [[nodiscard]] double X(double x) const { return (x - x0_) * sx_; }
  [[nodiscard]] double Y(double y) const { return height_ - (y - y0_) * sy_; }
  void polygon(const std::vector<Eigen::Vector2d>& p, const std::string& style) {
    body_ << "<polygon points=\"";
    for (const auto& v : p) body_ << num(X(v.x()), 6) << "," << num(Y(v.y()), 6) << " ";
    body_ << "\" " << style << "/>\n";
  }
  void polyline(const std::vector<Eigen::Vector2d>& p, const std::string& style) {
    body_ << "<polyline fill=\"none\" points=\"";
    for (const auto& v : p) body_ << num(X(v.x()), 6) << "," << num(Y(v.y()), 6) << " ";
    body_ << "\" " << style << "/>\n";
  }
  void circle(const Eigen::Vector2d& c, double r_px, const std::string& style) {
    body_ << "<circle cx=\"" << num(X(c.x()), 6) << "\" cy=\"" << num(Y(c.y()), 6) << "\" r=\""
          << r_px << "\" " << style << "/>\n";
  }
  void raw(const std::string& s) { body_ << s; }
  [[nodiscard]] std::string str(int margin_left, int margin_top, int total_w, int total_h,
                                const std::string& header) const {
    std::ostringstream os;
    os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << total_w << "\" height=\""
       << total_h << "\" viewBox=\"0 0 " << total_w << " " << total_h
       << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
       << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
       << header << "<g transform=\"translate(" << margin_left << "," << margin_top << ")\">\n"
       << body_.str() << "</g>\n</svg>\n";
    return os.str();
  }

 private:
  double x0_, y0_;
  int height_;
  double sx_, sy_, s_;
  std::ostringstream body_;
};

std::vector<std::vector<Eigen::Vector2d>> armPolyline(const RobotModel& model, Workspace& ws,
                                                      const Eigen::VectorXd& q,
                                                      const Projection& P) {
  forwardKinematics(model, ws, q);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= model.dof(); ++i) pts.push_back(P(ws.o[static_cast<size_t>(i)]));
  pts.push_back(P(tipPose(model, ws).translation()));
  return {pts};
}

/// Refuses, before anything is written, an executed trajectory with more rows than the budget
/// (a bound: every RK4 step of every executed edge or smooth leg, settle included).
void checkTrajectoryRows(const Scenario& s, const Setup& setup, const RunResult& run) {
  const Roadmap& rm = run.roadmap;
  double rows = 0.0, seconds = 0.0;
  const double dt = setup.sim ? setup.sim->simulation().dt : kUntimedSampleStep;
  const double settle = setup.sim ? setup.sim->controller().max_settle_time : 0.0;
  if (run.mode == TrajectoryMode::Smooth) {
    for (const ExecutedLeg& leg : run.legs) {
      seconds += leg.followed;
      rows += (leg.followed + 2.0 * settle) / dt + 3.0;
    }
  } else {
    for (const ExecutedEdge& ex : run.executed) {
      const auto i = static_cast<size_t>(ex.edge);
      seconds += rm.duration[i] + rm.settle[i];
      rows += (rm.duration[i] + 2.0 * rm.settle[i]) / dt + 3.0;
    }
  }
  const double budget = WorkBudget{}.trajectory_rows * setup.budget_scale;
  if (rows > budget) {
    std::ostringstream os;
    os.precision(3);
    os << "the executed motion lasts " << seconds << " s: trajectory.csv would hold up to " << rows
       << " rows, above the budget of " << budget
       << (setup.sim ? "; raise simulation.dt" : "; raise the joint velocity limits")
       << " or turn outputs.trajectory and outputs.plots off (raise it with --budget FACTOR)";
    throw Error(s.where(setup.sim ? "simulation.dt" : "robot") + os.str());
  }
}

}  // namespace

Trajectory executedTrajectory(const Setup& setup, const RunResult& run) {
  Trajectory tr;
  const Roadmap& rm = run.roadmap;
  const int n = rm.dof;
  tr.dof = n;
  std::vector<double> offset(static_cast<size_t>(n), 0.0);
  auto push = [&](double t, const double* q, const double* qd, const double* i, const double* v,
                  const double* e) {
    tr.t.push_back(t);
    for (int j = 0; j < n; ++j) {
      tr.q.push_back(q[j]);
      tr.qd.push_back(qd[j]);
      tr.current.push_back(i ? i[j] : 0.0);
      tr.voltage.push_back(v ? v[j] : 0.0);
      tr.energy.push_back((e ? e[j] : 0.0) + offset[static_cast<size_t>(j)]);
    }
  };
  if (setup.sim) {
    EdgeWorkspace ws(*setup.sim);
    EdgeTrace trace;
    if (!run.executed.empty()) {
      Eigen::VectorXd energize;
      (void)setup.sim->energizeEnergy(ws, rm.configs.col(run.executed.front().from), &energize);
      for (int j = 0; j < n; ++j) offset[static_cast<size_t>(j)] = energize[j];
    }
    auto traced = [&](double start, size_t samples) {
      for (size_t k = 0; k < samples; ++k) {
        const size_t o = k * static_cast<size_t>(n);
        push(start + trace.t[k], &trace.q[o], &trace.qd[o], &trace.current[o], &trace.voltage[o],
             &trace.energy[o]);
      }
      const size_t o = (samples - 1) * static_cast<size_t>(n);
      for (int j = 0; j < n; ++j)
        offset[static_cast<size_t>(j)] += trace.energy[o + static_cast<size_t>(j)];
    };
    if (run.mode == TrajectoryMode::Smooth) {
      // Each leg's motion tracked until the next took over, or to rest (settling included).
      for (const ExecutedLeg& leg : run.legs) {
        (void)setup.sim->simulate(ws, leg.motion.trajectory, &trace);
        const bool cut = leg.followed < leg.motion.trajectory.duration();
        traced(leg.start_time, detail::lastSampleAt(trace, cut ? leg.followed : kInf) + 1);
      }
    } else {
      for (const ExecutedEdge& ex : run.executed) {
        (void)setup.sim->simulate(ws, rm.configs.col(ex.from), rm.configs.col(ex.to), &trace);
        traced(ex.start_time, trace.samples());
      }
    }
  } else {
    QuinticProfile prof;
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (const ExecutedEdge& ex : run.executed) {
      const double T = rm.duration[static_cast<size_t>(ex.edge)];
      prof.reset(rm.configs.col(ex.from), rm.configs.col(ex.to), T);
      const int steps = std::max(2, static_cast<int>(std::ceil(T / kUntimedSampleStep)));
      for (int k = 0; k <= steps; ++k) {
        prof.evaluate(T * k / steps, q, qd, qdd);
        push(ex.start_time + T * k / steps, q.data(), qd.data(), nullptr, nullptr, nullptr);
      }
    }
  }
  return tr;
}

std::string consoleSummary(const Scenario& s, const Setup& setup, const RunResult& run) {
  const Roadmap& rm = setup.roadmap;
  std::ostringstream os;
  os << std::fixed;
  int free_edges = 0;
  for (auto f : rm.collision_free) free_edges += f;
  os << "scenario   " << s.name << (s.description.empty() ? "" : " — " + s.description) << "\n";
  os << "robot      " << s.robot.name << " (" << rm.dof << " DoF), planner "
     << plannerName(run.planner) << ", heuristic " << (s.energy_heuristic ? "energy bound" : "zero")
     << "\n";
  os << "roadmap    " << rm.numNodes() << " nodes, " << rm.numEdges() << " directed edges ("
     << free_edges << " collision-free), " << setup.roadmap_source << " in " << std::setprecision(3)
     << setup.preprocessing_seconds << " s (pre-processing)\n";
  os << "start/goal node " << setup.start << " -> node " << setup.goal << "\n";
  if (run.initial_path.empty()) {
    os << "initial    no path\n";
  } else {
    os << "initial    " << run.initial_path.size() << " nodes: " << idList(run.initial_path)
       << "\n";
    os << "           cost " << std::setprecision(6) << run.initial_cost << ", search "
       << std::setprecision(3) << run.initial_stats.search_seconds * 1e3 << " ms, "
       << run.initial_stats.expansions << " expansions, max open list "
       << run.initial_stats.max_heap_size << "\n";
  }
  if (rm.has_energy && !run.shortest_path.empty() && std::isfinite(run.shortest_energy)) {
    const double saving = 100.0 * (run.shortest_energy - run.initial_energy) / run.shortest_energy;
    os << "shortest   " << run.shortest_path.size() << " nodes, length " << std::setprecision(3)
       << run.shortest_length << " rad, energy " << std::setprecision(4) << run.shortest_energy
       << " J; the energy-optimal path uses " << run.initial_energy << " J (saves "
       << std::setprecision(1) << saving << " %)\n";
  }
  for (size_t k = 0; k < run.replans.size(); ++k) {
    const ReplanRecord& r = run.replans[k];
    os << "replan " << k + 1 << "   at node " << r.at << " after " << r.edges_traversed
       << " edges (t = " << std::setprecision(2) << r.motion_time << " s): ";
    for (size_t i = 0; i < r.events.size(); ++i) os << (i ? ", " : "") << "'" << r.events[i] << "'";
    os << " [" << r.trigger << "]; " << r.affected_edges << " edge costs changed, update "
       << std::setprecision(3) << r.update_seconds * 1e3 << " ms, search "
       << r.stats.search_seconds * 1e3 << " ms, " << r.stats.expansions << " expansions -> "
       << (r.status == PlanStatus::NoPath ? std::string("no path") : idList(r.path)) << "\n";
  }
  os << "executed   " << run.executed_path.size() << " nodes: " << idList(run.executed_path)
     << "\n";
  if (run.reachedGoal()) {
    if (rm.has_energy) {
      os << "energy     ";
      for (int j = 0; j < rm.dof; ++j)
        os << "joint " << j + 1 << " " << std::setprecision(4) << run.joint_energy[j] << " J, ";
      os << "total " << run.energy << " J\n";
    }
    os << "motion     length " << std::setprecision(3) << run.length << " rad, time "
       << run.duration << " s, cost " << std::setprecision(6) << run.cost << "\n";
    if (run.mode == TrajectoryMode::Smooth) {
      int smooth = 0;
      for (const ExecutedLeg& l : run.legs) smooth += l.motion.status == TrajectoryStatus::Smooth;
      os << "trajectory " << smooth << " of " << run.legs.size()
         << " legs smooth: " << std::setprecision(4) << run.energy << " J in " << run.duration
         << " s; rest-to-rest " << run.rest_to_rest_energy << " J in " << run.rest_to_rest_duration
         << " s (" << std::setprecision(3)
         << 100.0 * (run.rest_to_rest_energy - run.energy) / run.rest_to_rest_energy
         << " % less energy)\n";
    }
  } else {
    os << "result     NO PATH to the goal\n";
  }
  return os.str();
}

std::vector<std::string> outputFiles(const Scenario& s) {
  std::vector<std::string> f = {"summary.json", "path.csv"};
  if (s.outputs.trajectory) f.push_back("trajectory.csv");
  if (s.outputs.roadmap_json) f.push_back("roadmap.json");
  if (s.outputs.viewer) f.push_back("view.html");
  if (s.outputs.plots) {
    f.push_back("workspace.svg");
    f.push_back("joints.svg");
    if (s.energy) f.push_back("energy.svg");
  }
  return f;
}

std::string workspaceSvg(const Scenario& s, const Setup& setup, const RunResult& run) {
  const Roadmap& rm = run.roadmap;
  const RobotModel& model = *setup.model;
  const Projection P(model.gravity());
  Workspace ws(model);
  // Extent: tips, arm reach, obstacles, zones.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  auto grow = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (int i = 0; i < rm.numNodes(); ++i) grow(P(rm.tips.col(i)));
  for (NodeId u : run.executed_path)
    for (const auto& pts : armPolyline(model, ws, rm.configs.col(u), P))
      for (const auto& p : pts) grow(p);
  const World& final_world = run.worlds.back();
  std::vector<std::pair<std::vector<std::vector<Eigen::Vector2d>>, std::string>> shapes;
  for (const Obstacle& o : s.world.obstacles)  // the initial estimate, dashed
    shapes.push_back(
        {outlines(o.shape, P), "fill=\"none\" stroke=\"#555\" stroke-dasharray=\"4,3\""});
  for (const HazardZone& z : final_world.hazards)
    shapes.push_back({outlines(z.shape, P),
                      z.forbidden ? "fill=\"#f4a582\" fill-opacity=\"0.6\" stroke=\"#b2182b\""
                                  : "fill=\"#fddbc7\" fill-opacity=\"0.7\" stroke=\"#d6604d\""});
  for (const Obstacle& o : final_world.obstacles)
    shapes.push_back(
        {outlines(o.shape, P), "fill=\"#9e9e9e\" fill-opacity=\"0.75\" stroke=\"#424242\""});
  for (const auto& [polys, style] : shapes)
    for (const auto& poly : polys)
      for (const auto& p : poly) grow(p);
  const Eigen::Vector2d pad = 0.05 * (hi - lo).cwiseMax(Eigen::Vector2d::Constant(0.1));
  lo -= pad;
  hi += pad;
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const int size = 760;
  Svg svg(lo.x(), lo.y(), lo.x() + span, lo.y() + span, size, size);
  svg.equalAspect();
  for (const auto& [polys, style] : shapes)
    for (const auto& poly : polys) svg.polygon(poly, style);
  for (int i = 0; i < rm.numNodes(); ++i) svg.circle(P(rm.tips.col(i)), 1.6, "fill=\"#90a4ae\"");
  // Arm poses along the executed path.
  for (size_t k = 0; k < run.executed_path.size(); ++k) {
    const bool end = k == 0 || k + 1 == run.executed_path.size();
    for (const auto& pts : armPolyline(model, ws, rm.configs.col(run.executed_path[k]), P))
      svg.polyline(pts, end ? "stroke=\"#263238\" stroke-width=\"3\" stroke-linecap=\"round\""
                            : "stroke=\"#78909c\" stroke-width=\"1.2\" stroke-opacity=\"0.6\"");
  }
  auto tipPath = [&](const std::vector<NodeId>& p) {
    std::vector<Eigen::Vector2d> pts;
    for (NodeId u : p) pts.push_back(P(rm.tips.col(u)));
    return pts;
  };
  svg.polyline(tipPath(run.initial_path), "stroke=\"#d32f2f\" stroke-width=\"2.5\"");
  if (!run.replans.empty()) {
    // Executed motion from the first replan on, in green.
    std::vector<NodeId> after;
    const size_t from = static_cast<size_t>(run.replans.front().edges_traversed);
    for (size_t k = from; k < run.executed_path.size(); ++k) after.push_back(run.executed_path[k]);
    svg.polyline(tipPath(after), "stroke=\"#2e7d32\" stroke-width=\"2.5\"");
  }
  if (!run.executed_path.empty()) {
    svg.circle(P(rm.tips.col(run.executed_path.front())), 6, "fill=\"#1565c0\"");
    svg.circle(P(rm.tips.col(setup.goal)), 6, "fill=\"#ffb300\" stroke=\"#333\"");
  }
  // Axes in metres along the bottom (world x, "right") and left ("up") edges, at round ticks.
  std::ostringstream axes;
  axes << "<rect width=\"" << size << "\" height=\"" << size
       << "\" fill=\"none\" stroke=\"#9e9e9e\"/>\n";
  for (const bool vertical : {false, true}) {
    const double a0 = vertical ? lo.y() : lo.x(), a1 = a0 + span;
    const std::vector<double> ticks = detail::roundTicks(a0, a1, 6);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (double v : ticks) {
      if (v < a0 - 1e-9 * step || v > a1 + 1e-9 * step) continue;
      const std::string label = detail::tickLabel(v, step);
      if (vertical) {
        const std::string y = num(svg.Y(v), 6);
        axes << "<line x1=\"-5\" x2=\"0\" y1=\"" << y << "\" y2=\"" << y
             << "\" stroke=\"#555\"/><text x=\"-8\" y=\"" << num(svg.Y(v) + 4, 6)
             << "\" text-anchor=\"end\" class=\"ytick\">" << label << "</text>\n";
      } else {
        const std::string x = num(svg.X(v), 6);
        axes << "<line x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << size << "\" y2=\""
             << size + 5 << "\" stroke=\"#555\"/><text x=\"" << x << "\" y=\"" << size + 18
             << "\" text-anchor=\"middle\" class=\"xtick\">" << label << "</text>\n";
      }
    }
  }
  axes << "<text x=\"" << size / 2 << "\" y=\"" << size + 34
       << "\" text-anchor=\"middle\">world x [m]</text>\n<text transform=\"translate(-44,"
       << size / 2 << ") rotate(-90)\" text-anchor=\"middle\">up [m]</text>\n";
  svg.raw(axes.str());
  std::ostringstream header;
  header << "<text x=\"20\" y=\"22\" font-size=\"15\">" << detail::xmlEscape(s.name)
         << ": workspace (world x right, up = −gravity)</text>\n"
         << "<text x=\"20\" y=\"40\" fill=\"#d32f2f\">initial path</text>"
         << "<text x=\"120\" y=\"40\" fill=\"#2e7d32\">replanned (executed)</text>"
         << "<text x=\"290\" y=\"40\" fill=\"#555\">dashed: initial estimate; grey: final "
            "world</text>\n";
  return svg.str(60, 50, size + 80, size + 100, header.str());
}

std::string seriesSvg(const std::string& title, const std::string& y_label,
                      const std::vector<double>& t, const std::vector<double>& y, int dof) {
  detail::ChartOptions o;
  o.title = title;
  o.x_label = "time [s]";
  o.y_label = y_label;
  o.width = 760;
  o.x_tight = true;
  std::vector<detail::ChartSeries> lines(static_cast<size_t>(std::max(dof, 0)));
  for (int j = 0; j < dof; ++j) {
    detail::ChartSeries& c = lines[static_cast<size_t>(j)];
    c.name = "joint " + std::to_string(j + 1);
    c.colour = kPalette[j % 10];
    c.x = t;
    c.y.reserve(t.size());
    for (size_t k = 0; k < t.size(); ++k)
      c.y.push_back(y[k * static_cast<size_t>(dof) + static_cast<size_t>(j)]);
  }
  return detail::lineChartSvg(o, lines);
}

std::vector<std::string> writeOutputs(OutputFolder& folder, const Scenario& s, const Setup& setup,
                                      const RunResult& run) {
  const bool traced = s.outputs.trajectory || s.outputs.plots || s.outputs.viewer;
  if (traced) checkTrajectoryRows(s, setup, run);
  std::vector<std::string> written;
  auto put = [&](const std::string& name, const std::string& content) {
    written.push_back(folder.write(name, content));
  };
  const Roadmap& rm = run.roadmap;
  const int n = rm.dof;
  {
    std::ostringstream os;
    os << "step,node,time";
    for (int j = 0; j < n; ++j) os << ",q" << j + 1;
    os << ",tip_x,tip_y,tip_z,edge_energy,cumulative_energy\n";
    double cum = rm.has_energy ? run.energize_energy : 0.0;
    for (size_t k = 0; k < run.executed_path.size(); ++k) {
      const NodeId u = run.executed_path[k];
      double edge_e = 0.0, time = run.duration;
      if (k > 0) {
        const ExecutedEdge& ex = run.executed[k - 1];
        edge_e = rm.has_energy ? ex.energy : 0.0;
        cum += edge_e;
      }
      if (k < run.executed.size()) time = run.executed[k].start_time;
      os << k << "," << u << "," << num(time, 9);
      for (int j = 0; j < n; ++j) os << "," << num(rm.configs(j, u), 12);
      os << "," << num(rm.tips(0, u), 9) << "," << num(rm.tips(1, u), 9) << ","
         << num(rm.tips(2, u), 9) << "," << num(edge_e, 12) << "," << num(cum, 12) << "\n";
    }
    put("path.csv", os.str());
  }
  Trajectory tr;
  if (traced) tr = executedTrajectory(setup, run);
  if (s.outputs.trajectory) {
    std::ostringstream os;
    os << "t";
    for (const char* col : {"q", "qd", "i", "V", "E"})
      for (int j = 0; j < n; ++j) os << "," << col << j + 1;
    os << "\n";
    for (size_t k = 0; k < tr.samples(); ++k) {
      os << num(tr.t[k], 9);
      for (const auto* v : {&tr.q, &tr.qd, &tr.current, &tr.voltage, &tr.energy})
        for (int j = 0; j < n; ++j)
          os << "," << num((*v)[k * static_cast<size_t>(n) + static_cast<size_t>(j)], 9);
      os << "\n";
    }
    put("trajectory.csv", os.str());
  }
  if (s.outputs.roadmap_json) put("roadmap.json", roadmapToJson(rm));
  if (s.outputs.plots) {
    put("workspace.svg", workspaceSvg(s, setup, run));
    put("joints.svg", seriesSvg(s.name + ": joint positions", "q [rad]", tr.t, tr.q, n));
    if (s.energy)
      put("energy.svg", seriesSvg(s.name + ": cumulative electrical energy per joint", "energy [J]",
                                  tr.t, tr.energy, n));
  }
  const std::string summary = summaryJson(s, setup, run);
  if (s.outputs.viewer) put("view.html", viewerHtml(s, setup, run, tr, summary));
  // Last: a summary exists only once every other output of the run has been written.
  put("summary.json", summary);
  return written;
}

std::string compareTable(const Setup& setup, const std::vector<RunResult>& runs) {
  std::ostringstream os;
  os << std::fixed;
  os << "planner   nodes   edges  path nodes      path cost  search [ms]  expansions  max open"
        "  replans  replan [ms]  replan exp.\n";
  for (const RunResult& r : runs) {
    double replan_ms = 0.0;
    std::int64_t replan_exp = 0;
    for (const ReplanRecord& rec : r.replans) {
      replan_ms += rec.stats.search_seconds * 1e3;
      replan_exp += rec.stats.expansions;
    }
    os << std::left << std::setw(8) << plannerName(r.planner) << std::right << std::setw(7)
       << setup.roadmap.numNodes() << std::setw(8) << setup.roadmap.numEdges() << std::setw(12)
       << r.initial_path.size() << std::setw(15) << std::setprecision(6) << r.initial_cost
       << std::setw(13) << std::setprecision(3) << r.initial_stats.search_seconds * 1e3
       << std::setw(12) << r.initial_stats.expansions << std::setw(10)
       << r.initial_stats.max_heap_size << std::setw(9) << r.replans.size() << std::setw(13)
       << replan_ms << std::setw(13) << replan_exp << "\n";
  }
  return os.str();
}

}  // namespace armplan
