// view.html's data is the run's: read back from the page (JSON, parsed here with yaml-cpp),
// every frame's link poses equal forward kinematics at a row of the executed trajectory, the
// world versions are the run's in order with their obstacles and zones, the summary is
// summary.json's, and the page stays within its size limit and cannot close its data early.
// The page in a real browser is tests/viewer/check_viewer.py.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "armplan/robot/kinematics.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "armplan/scenario/viewer.hpp"

using namespace armplan;

namespace {

std::string path(const std::string& name) {
  return std::string(ARMPLAN_SCENARIO_DIR) + "/" + name + ".yaml";
}

YAML::Node pageData(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"armplan-data\">";
  const size_t a = page.find(open);
  EXPECT_NE(a, std::string::npos);
  const size_t b = page.find("</script>", a);
  const std::string data = page.substr(a + open.size(), b - a - open.size());
  EXPECT_EQ(data.find('<'), std::string::npos) << "the data holds a raw '<'";
  return YAML::Load(data);
}

class ViewerData : public ::testing::TestWithParam<std::string> {};

TEST_P(ViewerData, FramesWorldsAndSummaryAreTheRuns) {
  const Scenario s = loadScenario(path(GetParam()));
  const auto setup = prepare(s);
  const RunResult run = execute(s, *setup, s.planner);
  ASSERT_TRUE(run.reachedGoal());
  const Trajectory tr = executedTrajectory(*setup, run);
  const std::string summary = summaryJson(s, *setup, run);
  const std::string page = viewerHtml(s, *setup, run, tr, summary);
  EXPECT_LE(page.size(), 5u << 20);
  EXPECT_EQ(page.find("<!--ARMPLAN:SCRIPTS-->"), std::string::npos);
  const YAML::Node d = pageData(page);
  const RobotModel& model = *setup->model;
  const int n = model.dof();
  ASSERT_EQ(d["dof"].as<int>(), n);
  ASSERT_EQ(d["links"].size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    EXPECT_EQ(d["links"][i]["capsule"].IsDefined(),
              model.linkGeometry(i).kind == LinkGeometry::Kind::Capsule);
  EXPECT_EQ(d["summary"]["energy"].as<double>(), YAML::Load(summary)["energy"].as<double>());
  EXPECT_EQ(d["summary"]["executed_path"].size(), run.executed_path.size());

  // Frames: rows of the trajectory, first and last included, at most kViewerMaxFrames (+ last).
  const YAML::Node t = d["frames"]["t"], pose = d["frames"]["pose"], tip = d["frames"]["tip"];
  const size_t frames = t.size();
  ASSERT_GE(frames, 2u);
  EXPECT_LE(frames, kViewerMaxFrames + 1);
  ASSERT_EQ(pose.size(), frames * static_cast<size_t>(n + 1) * 7);
  ASSERT_EQ(tip.size(), frames * 3);
  ASSERT_EQ(d["series"]["a"].size(), frames * static_cast<size_t>(n));
  EXPECT_NEAR(t[0].as<double>(), tr.t.front(), 1e-4);
  EXPECT_NEAR(t[frames - 1].as<double>(), tr.t.back(), 1e-4);
  Workspace ws(model);
  Eigen::VectorXd q(n);
  size_t row = 0;
  for (size_t k = 0; k < frames; ++k) {
    // The row at this frame's time (times are written to 0.1 ms).
    while (row + 1 < tr.samples() && tr.t[row] < t[k].as<double>() - 5e-5) ++row;
    ASSERT_NEAR(tr.t[row], t[k].as<double>(), 5e-5) << "frame " << k;
    for (int j = 0; j < n; ++j) q[j] = tr.q[row * static_cast<size_t>(n) + static_cast<size_t>(j)];
    forwardKinematics(model, ws, q);
    for (int f = 0; f <= n; ++f) {
      const size_t o = (k * static_cast<size_t>(n + 1) + static_cast<size_t>(f)) * 7;
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(pose[o + c].as<double>(), ws.o[static_cast<size_t>(f)][c], 6e-5)
            << "frame " << k << " origin " << f;
      const Eigen::Quaterniond got(pose[o + 6].as<double>(), pose[o + 3].as<double>(),
                                   pose[o + 4].as<double>(), pose[o + 5].as<double>());
      const Eigen::Quaterniond want(ws.R[static_cast<size_t>(f)]);
      ASSERT_NEAR(std::abs(got.dot(want)), 1.0, 1e-4) << "frame " << k << " rotation " << f;
    }
    const Eigen::Vector3d p = tipPose(model, ws).translation();
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(tip[3 * k + c].as<double>(), p[c], 6e-5);
    if (s.energy) {
      const size_t r = row * static_cast<size_t>(n);
      EXPECT_NEAR(d["series"]["b"][k * static_cast<size_t>(n)].as<double>(), tr.energy[r],
                  1e-5 * std::max(1.0, std::abs(tr.energy[r])));
      EXPECT_NEAR(d["series"]["a"][k * static_cast<size_t>(n)].as<double>(),
                  tr.voltage[r] * tr.current[r],
                  1e-4 * std::max(1.0, std::abs(tr.voltage[r] * tr.current[r])));
    }
  }

  // World versions: the run's, in order, each with its obstacles and zones by name.
  const YAML::Node worlds = d["worlds"], geometry = d["geometry"];
  ASSERT_EQ(worlds.size(), run.worlds.size());
  double last = -1.0;
  for (size_t v = 0; v < worlds.size(); ++v) {
    const double tv = worlds[v]["t"].as<double>();
    EXPECT_GE(tv, last);
    last = tv;
    const World& w = run.worlds[v];
    ASSERT_EQ(worlds[v]["shapes"].size(), w.obstacles.size() + w.hazards.size());
    for (size_t i = 0; i < w.obstacles.size(); ++i) {
      const YAML::Node g = geometry[worlds[v]["shapes"][i].as<size_t>()];
      EXPECT_EQ(g["role"].as<std::string>(), "obstacle");
      EXPECT_EQ(g["name"].as<std::string>(), w.obstacles[i].name);
      EXPECT_NEAR(g["shape"]["pose"][0].as<double>(), w.obstacles[i].shape.pose.translation().x(),
                  6e-5);
    }
    for (size_t i = 0; i < w.hazards.size(); ++i) {
      const YAML::Node g = geometry[worlds[v]["shapes"][w.obstacles.size() + i].as<size_t>()];
      EXPECT_EQ(g["role"].as<std::string>(), w.hazards[i].forbidden ? "forbidden" : "hazard");
      EXPECT_EQ(g["name"].as<std::string>(), w.hazards[i].name);
    }
  }
  ASSERT_EQ(d["replans"].size(), run.replans.size());
  for (size_t k = 0; k < run.replans.size(); ++k)
    EXPECT_NEAR(d["replans"][k]["t"].as<double>(), run.replans[k].motion_time, 1e-6);
  EXPECT_EQ(d["estimate"].size(), s.world.obstacles.size());
  ASSERT_EQ(d["base"].size(), setup->model->baseShapes().size());
  for (size_t k = 0; k < d["base"].size(); ++k)
    EXPECT_EQ(geometry[d["base"][k].as<size_t>()]["role"].as<std::string>(), "base");
  EXPECT_EQ(d["nodes"].size(),
            3 * std::min<size_t>(static_cast<size_t>(run.roadmap.numNodes()), kViewerMaxNodes));
}

// The default scenario (capsules), the UR5e cell (URDF cylinders, a mesh, a replan), the PUMA
// cell (box payload on the last link), case 8 (a hazard zone declared while moving).
INSTANTIATE_TEST_SUITE_P(Shipped, ViewerData,
                         ::testing::Values("default", "ur5e_cell", "puma560_cell",
                                           "case8_hot_zones"),
                         [](const auto& info) { return info.param; });

// workspace.svg's axes: metres at round ticks (k · {1, 2, 5} · 10^e), evenly spaced, at least
// three per axis, inside the plotted square.
TEST(Report, WorkspaceAxesHaveRoundTicks) {
  for (const char* name : {"default", "ur5e_cell"}) {
    const Scenario s = loadScenario(path(name));
    const auto setup = prepare(s);
    const RunResult run = execute(s, *setup, s.planner);
    const std::string svg = workspaceSvg(s, *setup, run);
    for (const std::string cls : {"xtick", "ytick"}) {
      std::vector<double> ticks;
      const std::string key = "class=\"" + cls + "\">";
      for (size_t at = svg.find(key); at != std::string::npos; at = svg.find(key, at + 1))
        ticks.push_back(std::stod(svg.substr(at + key.size())));
      ASSERT_GE(ticks.size(), 3u) << name << " " << cls;
      const double step = ticks[1] - ticks[0];
      const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
      EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                  std::abs(mantissa - 5) < 1e-9)
          << name << " " << cls << " step " << step;
      for (size_t k = 0; k < ticks.size(); ++k) {
        EXPECT_NEAR(ticks[k], ticks[0] + step * static_cast<double>(k), 1e-9 * step);
        EXPECT_NEAR(ticks[k] / step, std::round(ticks[k] / step), 1e-9) << ticks[k];
      }
    }
  }
}

TEST(Viewer, OutputsViewerFalseWritesNoPage) {
  Scenario s = loadScenario(path("default"));
  auto has = [](const std::vector<std::string>& f) {
    return std::find(f.begin(), f.end(), "view.html") != f.end();
  };
  EXPECT_TRUE(has(outputFiles(s)));
  s.outputs.viewer = false;
  EXPECT_FALSE(has(outputFiles(s)));
}

}  // namespace
