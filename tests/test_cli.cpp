// The arm_plan command line: exit codes, error messages with file:line:col: field, output
// files and the no-overwrite rule, stale roadmap files, no path, partial runs, output budgets,
// compare; and the scenario parser's number syntax and validation.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "armplan/error.hpp"
#include "armplan/scenario/executor.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "armplan/scenario/report.hpp"
#include "armplan/scenario/scenario.hpp"
#include "shell.hpp"

using namespace armplan;
namespace fs = std::filesystem;

namespace {

using test::Output;
using test::sh;

const std::string kCli = ARMPLAN_CLI;

/// A fresh directory per test, unique per process (concurrent test runs do not collide).
std::string tempDir(const std::string& name) {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("armplan_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = (fs::path(dir) / name).string();
  std::ofstream(p) << text;
  return p;
}

/// A small, fast scenario (no energies) with `extra` appended.
std::string tiny(const std::string& extra = "", const std::string& start = "[0.3, 0.2]",
                 const std::string& goal = "[2.0, -0.4]") {
  return "name: tiny\nrobot:\n  lengths: [0.5, 0.4]\n  masses: [1.0, 1.0]\nsimulation: {energy: "
         "false}\n"
         "roadmap: {nodes: 40, k: 6, seed: 3}\nstart: {q: " +
         start + "}\ngoal: {q: " + goal + "}\n" + extra;
}

}  // namespace

TEST(Cli, HelpAndUsage) {
  Output o = sh(kCli + " --help");
  EXPECT_EQ(o.code, 0);
  EXPECT_NE(o.text.find("usage: arm_plan"), std::string::npos);
  for (const char* c : {"run", "check", "compare"}) {
    o = sh(kCli + " " + c + " --help");
    EXPECT_EQ(o.code, 0) << c;
    EXPECT_NE(o.text.find(std::string("usage: arm_plan ") + c), std::string::npos) << o.text;
  }
  o = sh(kCli + " frobnicate");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.text.find("unknown command"), std::string::npos);
  o = sh(kCli + " run");
  EXPECT_EQ(o.code, 2);
  o = sh(kCli + " run x.yaml --threads many");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.text.find("--threads"), std::string::npos);
}

TEST(Cli, BadInputNamesFileLineColumnAndField) {
  const std::string d = tempDir("bad");
  struct Case {
    std::string yaml, expect;
  };
  const std::vector<Case> cases = {
      {"robot: [1, 2\n", "bad.yaml:2:1: yaml:"},
      {tiny().replace(tiny().find("lengths"), 7, "lenghts"),
       "bad.yaml:3:3: robot.lenghts: unknown key"},
      {tiny("planner: bfs\n"), "bad.yaml:9:10: planner: unknown planner 'bfs'"},
      {tiny("", "[0.3, .inf]"), "bad.yaml:7:18: start.q[1]: expected a finite number"},
      {tiny("", "[0.3]"), "bad.yaml:7:12: start.q: expected 2 numbers, got 1"},
      {tiny("roadmap: {nodes: 10}\n"), "bad.yaml:9:1: roadmap: duplicate key"},
      {tiny("obstacles:\n  - {name: w, shape: box, xyz: [0.7, 0.2, 0], size: [0.2, 0.2, 1]}\n"),
       "bad.yaml:7:8: start: start configuration"},
      {tiny("obstacles:\n  - {name: w, shape: box, size: [0.2, -1, 1]}\n"),
       "bad.yaml:10:33: obstacles[0].size: every extent must be > 0"},
      {tiny("", "[0.3, 0.2]", "[2.0, 4.0]"), "bad.yaml:8:7: goal: joint 2 value 4"},
      {"name: t\nrobot: {lengths: [0.5, 0.4]}\nsimulation: {energy: false}\nstart: {q: [0, 0]}\n"
       "goal: {tip: [3, 0, 0]}\n",
       "bad.yaml:5:7: goal: tip"},
      {"name: t\nrobot: {lengths: [0.5, 0.4]}\nmotors: {preset: geared}\nsimulation: {dt: 0.01}\n"
       "start: {q: [0, 0]}\ngoal: {q: [1, 0]}\n",
       "bad.yaml:4:18: simulation.dt: simulation.dt = 0.01 s is unstable"},
      {tiny("events:\n  - {at: {time: 1}, remove_obstacle: {name: ghost}}\n"),
       "no obstacle named 'ghost'"},
      {tiny("costs: {energy: 0, length: 0}\n"), "costs: at least one weight"},
      {"name: t\nrobot: {lengths: [0.5, 0.4]}\nsimulation: {plant: {mass_scale: 0}}\n"
       "start: {q: [0, 0]}\ngoal: {q: [1, 0]}\n",
       "bad.yaml:3:34: simulation.plant.mass_scale: must be in (0, 1000], got 0"},
      {"name: t\nrobot: {lengths: [0.5, 0.4]}\nsimulation: {plant: {payload: 1}}\n"
       "start: {q: [0, 0]}\ngoal: {q: [1, 0]}\n",
       "simulation.plant.payload: unknown key"},
  };
  for (const Case& c : cases) {
    const std::string f = write(d, "bad.yaml", c.yaml);
    const Output o = sh("cd " + d + " && " + kCli + " check bad.yaml");
    EXPECT_EQ(o.code, 2) << c.yaml << "\n" << o.text;
    EXPECT_NE(o.text.find(c.expect), std::string::npos)
        << "expected '" << c.expect << "' in: " << o.text;
  }
  const Output missing = sh(kCli + " check " + d + "/nope.yaml");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.text.find("nope.yaml: cannot open scenario file"), std::string::npos);
}

// URDF robots and mesh files named by a scenario (relative to it): a missing file, a malformed
// URDF, a link that does not exist and a mesh that does not load are exit 2 with the scenario
// position, the file and what is wrong; motors assigned by joint name must name a joint.
TEST(Cli, UrdfAndMeshFileErrorsNameTheFileAndTheReason) {
  const std::string d = tempDir("urdf");
  write(d, "arm.urdf", R"(<robot name="arm"><link name="a"/><link name="b">
  <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
)");
  write(d, "broken.urdf", "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n");
  write(d, "junk.stl", "solid junk\nnot a facet\n");
  const std::string base =
      "name: u\nsimulation: {energy: false}\nroadmap: {nodes: 30, k: 6, seed: 1}\n"
      "start: {q: [0.1, 0.1]}\ngoal: {q: [1.0, 0.5]}\n";
  struct Case {
    std::string yaml, expect;
  };
  const std::vector<Case> cases = {
      {"robot: {urdf: none.urdf}\n" + base, "bad.yaml:1:15: robot.urdf: ./none.urdf: cannot open"},
      {"robot: {urdf: broken.urdf}\n" + base, "broken.urdf:3:"},
      {"robot: {urdf: arm.urdf, tip_link: hand}\n" + base, "tip_link: there is no link 'hand'"},
      {"robot: {urdf: arm.urdf, base_link: c, tip_link: b}\n" + base, "is not below link 'c'"},
      {"robot: {lengths: [0.5, 0.4], tip_link: c}\n" + base, "robot.tip_link: only used with urdf"},
      {"robot: {urdf: arm.urdf}\nmotors: {joints: [{joint: j3, gear_ratio: 10}]}\n" + base,
       "bad.yaml:2:27: motors.joints[0].joint: no joint named 'j3' (joints: j1, j2"},
      {"robot: {urdf: arm.urdf}\nobstacles:\n  - {name: m, shape: mesh, file: junk.stl}\n" + base,
       "bad.yaml:3:34: obstacles[0].file: mesh file './junk.stl': cannot be read"},
      {"robot: {urdf: arm.urdf}\nobstacles:\n  - {name: m, shape: mesh, file: gone.obj}\n" + base,
       "gone.obj': no such file"},
      {"robot: {urdf: arm.urdf}\nobstacles:\n  - {name: m, shape: mesh, file: junk.stl, vertices: "
       "[]}\n" +
           base,
       "obstacles[0].vertices: not used"},
      {"robot: {urdf: arm.urdf}\nobstacles:\n  - {name: m, shape: box, size: [1, 1, 1], scale: "
       "2}\n" +
           base,
       "obstacles[0].scale: not used by shape 'box'"},
  };
  for (const Case& c : cases) {
    write(d, "bad.yaml", c.yaml);
    const Output o = sh("cd " + d + " && " + kCli + " check bad.yaml");
    EXPECT_EQ(o.code, 2) << c.yaml << "\n" << o.text;
    EXPECT_NE(o.text.find(c.expect), std::string::npos)
        << "expected '" << c.expect << "' in: " << o.text;
  }
  // The good URDF plans, with a motor assigned by joint name and the scenario run from another
  // folder (paths are relative to the scenario file).
  write(d, "good.yaml",
        "robot: {urdf: arm.urdf}\nmotors: {joints: [{joint: j2, gear_ratio: 20}]}\n" + base);
  const Output ok = sh(kCli + " check " + d + "/good.yaml");
  EXPECT_EQ(ok.code, 0) << ok.text;
}

TEST(Cli, RunWritesOutputsAndNeverOverwritesWithoutForce) {
  const std::string d = tempDir("run");
  const std::string f = write(d, "tiny.yaml", tiny("outputs: {roadmap_json: true}\n"));
  Output o = sh(kCli + " run " + f + " --out " + d + "/out");
  ASSERT_EQ(o.code, 0) << o.text;
  for (const char* name : {"summary.json", "path.csv", "trajectory.csv", "roadmap.json",
                           "workspace.svg", "joints.svg"})
    EXPECT_TRUE(fs::exists(fs::path(d) / "out" / name)) << name;
  EXPECT_NE(o.text.find("executed"), std::string::npos);
  std::ifstream js(fs::path(d) / "out" / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("\"status\": \"reached goal\""), std::string::npos);
  const auto before = fs::last_write_time(fs::path(d) / "out" / "summary.json");
  o = sh(kCli + " run " + f + " --out " + d + "/out");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.text.find("exists; not overwriting it (use --force)"), std::string::npos) << o.text;
  EXPECT_EQ(fs::last_write_time(fs::path(d) / "out" / "summary.json"), before);
  o = sh(kCli + " run " + f + " --out " + d + "/out --force --quiet --planner astar");
  EXPECT_EQ(o.code, 0) << o.text;
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(Cli, ForceReplacesOnlyOutputsArmPlanWroteAndAFailedRunLeavesNoSummary) {
  const std::string d = tempDir("force");
  const std::string f = write(d, "tiny.yaml", tiny());
  const fs::path out = fs::path(d) / "out";
  const std::string run = kCli + " run " + f + " --quiet --out " + out.string();
  // A folder armplan did not write into: its files are never replaced, even with --force.
  fs::create_directories(out);
  write(out.string(), "summary.json", "mine");
  Output o = sh(run + " --force");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("was not written by arm_plan"), std::string::npos) << o.text;
  EXPECT_EQ(slurp(out / "summary.json"), "mine");
  fs::remove(out / "summary.json");
  // armplan's own outputs are replaced with --force; an earlier run's extra outputs go too.
  o = sh(run + " --roadmap-json");
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_TRUE(fs::exists(out / "roadmap.json"));
  EXPECT_TRUE(fs::exists(out / kOutputManifest));
  o = sh(run + " --force --planner astar");
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_FALSE(fs::exists(out / "roadmap.json"));
  EXPECT_NE(slurp(out / "summary.json").find("\"planner\": \"astar\""), std::string::npos);
  // An output changed since armplan wrote it is the user's now.
  const std::string edited = slurp(out / "path.csv") + "# my note\n";
  write(out.string(), "path.csv", edited);
  o = sh(run + " --force");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("path.csv: was not written by arm_plan, or was changed since"),
            std::string::npos)
      << o.text;
  EXPECT_EQ(slurp(out / "path.csv"), edited);
  // A symlink in place of an output is not followed, even when the manifest names the file.
  const std::string victim = write(d, "victim.txt", "precious");
  fs::remove(out / "path.csv");
  fs::create_symlink(victim, out / "path.csv");
  o = sh(run + " --force");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_EQ(slurp(victim), "precious");
  fs::remove(out / "path.csv");
  // A forced run that then fails leaves no summary of the earlier run behind.
  o = sh(run + " --force");
  ASSERT_EQ(o.code, 0) << o.text;
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  o = sh(run + " --force --budget 1e-9");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  // Options a command does not use are refused, not ignored.
  for (const std::string& bad : {" check " + f + " --out x", " check " + f + " --force",
                                 " compare " + f + " --planner astar", " run " + f + " a b"}) {
    o = sh(kCli + bad);
    EXPECT_EQ(o.code, 2) << bad << ": " << o.text;
  }
}

TEST(Cli, DefaultRunWorksFromAnyDirectoryIntoAFreshFolder) {
  const std::string d = tempDir("default");
  const Output o = sh("cd " + d + " && " + kCli);
  ASSERT_EQ(o.code, 0) << o.text;
  int folders = 0;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_directory() && e.path().filename().string().rfind("armplan-", 0) == 0) {
      ++folders;
      EXPECT_TRUE(fs::exists(e.path() / "summary.json"));
      EXPECT_TRUE(fs::exists(e.path() / "energy.svg"));
    }
  EXPECT_EQ(folders, 1);
  EXPECT_NE(o.text.find("energy     joint 1"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("saves"), std::string::npos) << o.text;
}

TEST(Cli, RoadmapFileIsReusedAndAStaleOneRefused) {
  const std::string d = tempDir("roadmap");
  const std::string f = write(d, "tiny.yaml", tiny());
  Output o = sh(kCli + " run " + f + " --out " + d + "/a --roadmap " + d + "/rm.bin");
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("built and saved"), std::string::npos);
  o = sh(kCli + " run " + f + " --out " + d + "/b --roadmap " + d + "/rm.bin");
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("loaded from"), std::string::npos);
  // Another seed is another roadmap: the file is stale.
  o = sh(kCli + " run " + f + " --out " + d + "/c --roadmap " + d + "/rm.bin --seed 9");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.text.find("another setup"), std::string::npos) << o.text;
  o = sh(kCli + " check " + f + " --roadmap " + d + "/rm.bin --seed 9");
  EXPECT_EQ(o.code, 2);
  o = sh(kCli + " run " + f + " --out " + d + "/c --roadmap " + d + "/rm.bin --seed 9 --force");
  EXPECT_EQ(o.code, 0) << o.text;
}

TEST(Cli, NoPathIsExitOneAndCompareAgrees) {
  const std::string d = tempDir("nopath");
  // A wall the 2-link arm cannot pass separates start and goal (joint limits ±π).
  const std::string walled = write(
      d, "walled.yaml",
      tiny("obstacles:\n  - {name: wall, shape: box, xyz: [0.0, 0.6, 0], size: [0.1, 0.9, 1]}\n"
           "  - {name: floor_wall, shape: box, xyz: [0.0, -0.6, 0], size: [0.1, 0.9, 1]}\n",
           "[0.3, 0.2]", "[2.8, 0.2]"));
  Output o = sh(kCli + " run " + walled + " --out " + d + "/out");
  EXPECT_EQ(o.code, 1) << o.text;
  EXPECT_NE(o.text.find("NO PATH"), std::string::npos);
  const std::string f = write(d, "tiny.yaml", tiny());
  o = sh(kCli + " compare " + f + " --out " + d + "/cmp");
  EXPECT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("identical path costs: yes"), std::string::npos) << o.text;
  EXPECT_TRUE(fs::exists(fs::path(d) / "cmp" / "compare.txt"));
}

TEST(ScenarioParser, NumbersAndDefaults) {
  const Scenario s = parseScenario(
      "robot: {lengths: [0.5, 0.4]}\nsimulation: {energy: false}\nstart: {q: [pi/2, -pi]}\n"
      "goal: {q: [3*pi/4, 0.5*pi]}\n",
      "mem");
  EXPECT_DOUBLE_EQ((*s.start.q)[0], M_PI / 2);
  EXPECT_DOUBLE_EQ((*s.start.q)[1], -M_PI);
  EXPECT_DOUBLE_EQ((*s.goal.q)[0], 3 * M_PI / 4);
  EXPECT_DOUBLE_EQ((*s.goal.q)[1], M_PI / 2);
  EXPECT_EQ(s.planner, PlannerKind::MPDStarLite);
  EXPECT_EQ(s.costs.length, 1.0);  // without energies the cost is the length
  for (const char* bad : {"nan", "1e999", "pi/0", "2pi", "0x10", "inf"}) {
    const std::string y =
        std::string("robot: {lengths: [0.5, 0.4]}\nsimulation: {energy: false}\nstart: {q: [") +
        bad + ", 0]}\ngoal: {q: [0, 0]}\n";
    EXPECT_THROW((void)parseScenario(y, "mem"), Error) << bad;
  }
  // The embedded default scenario parses and names itself.
  EXPECT_EQ(parseScenario(defaultScenarioYaml(), "default").name, "case1_divider");
}

TEST(Cli, HostileNamesAndOutputFoldersAreRefusedOrContained) {
  const std::string d = tempDir("hostile");
  // Invalid UTF-8 in a name is refused with its position (it would break summary.json).
  std::string raw = tiny();
  raw.replace(raw.find("name: tiny"), 10, "name: bad\xff\xfe");
  const Output utf = sh(kCli + " check " + write(d, "raw.yaml", raw));
  EXPECT_EQ(utf.code, 2) << utf.text;
  EXPECT_NE(utf.text.find("raw.yaml:1:7: name: is not valid UTF-8"), std::string::npos) << utf.text;
  // A name with path separators stays one folder inside the working directory.
  std::string esc = tiny();
  esc.replace(esc.find("name: tiny"), 10, "name: x/../../../escaped");
  const std::string f = write(d, "esc.yaml", esc);
  const Output run = sh("cd " + d + " && " + kCli + " run " + f + " --quiet");
  EXPECT_EQ(run.code, 0) << run.text;
  int inside = 0;
  for (const auto& entry : fs::directory_iterator(d))
    if (entry.is_directory() && entry.path().filename().string().rfind("armplan-x_", 0) == 0)
      ++inside;
  EXPECT_EQ(inside, 1);
  EXPECT_FALSE(fs::exists(fs::path(d).parent_path().parent_path() / "escaped"));
  // --force replaces only armplan's own roadmap files.
  const std::string victim = write(d, "victim.txt", "precious");
  const Output v =
      sh(kCli + " run " + f + " --quiet --force --out " + d + "/vout --roadmap " + victim);
  EXPECT_EQ(v.code, 2) << v.text;
  EXPECT_NE(v.text.find("not an armplan roadmap file"), std::string::npos) << v.text;
  std::ifstream vin(victim);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(vin), {}), "precious");
  // --out that is a file, a symlink loop or under a file: exit 2 before any work.
  write(d, "afile", "x");
  fs::create_symlink("loop_b", fs::path(d) / "loop_a");
  fs::create_symlink("loop_a", fs::path(d) / "loop_b");
  for (const std::string out : {"afile", "loop_a", "afile/sub"}) {
    const Output o = sh("cd " + d + " && " + kCli + " run " + f + " --quiet --out " + out);
    EXPECT_EQ(o.code, 2) << out << ": " << o.text;
    EXPECT_NE(o.text.find(out + ":"), std::string::npos) << o.text;
    EXPECT_EQ(o.text.find("internal error"), std::string::npos) << o.text;
  }
}

TEST(Cli, NumbersOutsideTheirValidatedRangesAndOverBudgetWorkAreRefused) {
  // Each is refused by `check` with exit 2, the field's position and the range or budget; the
  // same file with --budget large enough (work limits only) passes that check.
  const std::string d = tempDir("ranges");
  struct Case {
    std::string yaml, message;
    bool budget;  ///< a work limit (else a validated range)
  };
  const std::string simulated =
      "name: sim\nrobot:\n  lengths: [0.5, 0.4]\n  masses: [1.0, 1.0]\n"
      "roadmap: {nodes: 40, k: 6, seed: 3}\nstart: {q: [0.3, 0.2]}\ngoal: {q: [2.0, -0.4]}\n";
  std::vector<Case> cases = {
      {"name: r\nrobot:\n  lengths: [0.5, 0.4]\n  masses: [1.0, 1.0]\n  limits: {lower: -1e12, "
       "upper: 1e12}\nsimulation: {energy: false}\nstart: {q: [0.3, 0.2]}\ngoal: {q: [2.0, "
       "-0.4]}\n",
       "limits: must be within", false},
      {tiny("obstacles:\n  - {name: big, shape: box, xyz: [0, 3, 0], size: [1e78, 1e78, 1e78]}\n"),
       "size must be in (0, 10000", false},
      {tiny("obstacles:\n  - {name: far, shape: sphere, xyz: [1e9, 0, 0], radius: 1}\n"),
       "position must be finite and within", false},
      {tiny("events:\n  - {name: grow, at: {time: 0}, add_obstacle: {name: b, shape: box, "
            "xyz: [0, 3, 0], size: [1, 1, 1]}}\n  - {name: huge, at: {time: 0}, "
            "resize_obstacle: {name: b, scale: 1e308}}\n"),
       "", false},  // checked when the event fires: see below
      {std::string(tiny()).replace(tiny().find("seed: 3}"), 8, "seed: 3, resolution: 1e-9}"),
       "roadmap.resolution: the roadmap implies up to", true},
      {std::string(simulated).replace(simulated.find("name: sim\n"), 10,
                                      "name: sim\nsimulation: {dt: 1e-9}\n"),
       "simulation.dt: the longest possible edge", true},
      {std::string(simulated).replace(simulated.find("  masses: [1.0, 1.0]\n"), 21,
                                      "  masses: [1.0, 1.0]\n  limits: {velocity: 1e-6}\n"),
       "RK4 steps, above the budget", true},
      {std::string(tiny()).replace(tiny().find("nodes: 40, k: 6"), 15, "nodes: 2000000, k: 1000"),
       "roadmap.nodes: the roadmap implies up to", true},
  };
  std::string polygon = "[";
  for (int k = 0; k <= 2000; ++k)
    polygon += (k ? ", [" : "[") + std::to_string(std::cos(k * 2 * M_PI / 2001)) + ", " +
               std::to_string(std::sin(k * 2 * M_PI / 2001)) + "]";
  cases.push_back({tiny("obstacles:\n  - {name: fine, shape: prism, xyz: [0, 3, 0], polygon: " +
                        polygon + "]}\n"),
                   "obstacles[0]: polygon has 2001 vertices, more than the limit of 2000", false});
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string f = write(d, "case" + std::to_string(i) + ".yaml", c.yaml);
    if (c.message.empty()) {  // the event's resize: refused when it fires, exit 2
      const Output o = sh(kCli + " run " + f + " --quiet --out " + d + "/out" + std::to_string(i));
      EXPECT_EQ(o.code, 2) << o.text;
      EXPECT_NE(o.text.find("must be in (0, 10000"), std::string::npos) << o.text;
      continue;
    }
    const Output o = sh(kCli + " check " + f);
    EXPECT_EQ(o.code, 2) << c.yaml << o.text;
    EXPECT_NE(o.text.find(c.message), std::string::npos) << o.text;
    EXPECT_NE(o.text.find(f + ":"), std::string::npos) << o.text;
    if (c.budget) {
      const Output big = sh(kCli + " check " + f + " --budget 1e6");
      EXPECT_EQ(big.text.find(c.message), std::string::npos) << big.text;
    }
  }
}

TEST(Cli, APartialRunReportsTheMotionItMade) {
  // The arm moves, then an obstacle appears over the goal: no path (exit 1). summary.json,
  // path.csv, trajectory.csv and the replan record agree on what was executed until then.
  const std::string d = tempDir("partial");
  const std::string f = write(
      d, "partial.yaml",
      "name: partial\nrobot:\n  lengths: [0.5, 0.4, 0.3]\n  masses: [2.0, 1.5, 1.0]\n"
      "  limits: {velocity: 1.5, acceleration: 3.0}\nmotors: {preset: geared}\n"
      "simulation: {dt: 0.002, electrical: quasi_static}\n"
      "obstacles:\n  - {name: divider, shape: box, xyz: [0.0, 1.1, 0.0], size: [0.2, 0.9, 1.0]}\n"
      "roadmap: {nodes: 60, k: 8, seed: 1, resolution: 0.04}\n"
      "start: {q: [0.14, -0.8, -0.5]}\ngoal: {q: [3.0, 0.8, 0.5]}\n"
      "events:\n  - name: goal covered\n    at: {path_index: 2}\n"
      "    add_obstacle: {name: crate, shape: box, xyz: [-0.8, -0.3, 0.0], size: [0.3, 0.3, "
      "1.0]}\n");
  const Output o = sh(kCli + " run " + f + " --out " + d + "/out --quiet");
  ASSERT_EQ(o.code, 1) << o.text;
  const fs::path out = fs::path(d) / "out";
  auto number = [](const std::string& text, const std::string& key) {
    const size_t at = text.find("\"" + key + "\": ");
    return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size() + 4));
  };
  const std::string summary = slurp(out / "summary.json");
  const double motion = number(summary, "motion_time");
  EXPECT_GT(motion, 0.5) << summary;
  auto lastLine = [&](const fs::path& p) {
    std::istringstream in(slurp(p));
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return last;
  };
  auto field = [](const std::string& line, int k) {
    std::istringstream in(line);
    std::string cell;
    for (int i = 0; i <= k; ++i) std::getline(in, cell, ',');
    return std::stod(cell);
  };
  EXPECT_NEAR(field(lastLine(out / "path.csv"), 2), motion, 1e-6);  // time of the last node
  EXPECT_NEAR(field(lastLine(out / "trajectory.csv"), 0), motion, 0.05);
  const size_t replans = summary.find("\"replans\"");
  ASSERT_NE(replans, std::string::npos);
  // The event fired while the arm moved (smooth mode): with no path from there it braked to
  // rest along its path, the last leg, which starts where the replan happened.
  const double replanned = number(summary.substr(replans), "motion_time");
  EXPECT_LT(replanned, motion) << summary;
  const size_t last_leg = summary.rfind("{\"edges\"");
  ASSERT_NE(last_leg, std::string::npos);
  EXPECT_NE(summary.find("\"mode\": \"braking\"", last_leg), std::string::npos) << summary;
  EXPECT_NEAR(number(summary.substr(last_leg), "start_time"), replanned, 1e-5) << summary;
}

TEST(Cli, OutputsAboveTheirBudgetAreRefusedBeforeAnythingIsWritten) {
  // A velocity limit that makes one edge last 10^7 s is refused before the roadmap is built
  // (it used to fill memory with trajectory rows); a run whose executed trajectory exceeds the
  // row budget is refused before any file is written.
  const std::string d = tempDir("rows");
  std::string slow_yaml = tiny();
  slow_yaml.replace(slow_yaml.find("  masses:"), 0, "  limits: {velocity: 1.0e-6}\n");
  const Output slow =
      sh(kCli + " run " + write(d, "slow.yaml", slow_yaml) + " --out " + d + "/slow");
  EXPECT_EQ(slow.code, 2) << slow.text;
  EXPECT_NE(slow.text.find("slow.yaml:3:3: robot: the longest possible edge"), std::string::npos)
      << slow.text;
  Scenario s = parseScenario(defaultScenarioYaml(), "default");
  const std::unique_ptr<armplan::Setup> setup = prepare(s);
  const RunResult run = execute(s, *setup, s.planner);
  ASSERT_TRUE(run.reachedGoal());
  setup->budget_scale = 1e-3;  // 2000 rows: the default run has about 16 000
  OutputFolder folder(d + "/out", outputFiles(s), false);
  folder.open();
  try {
    (void)writeOutputs(folder, s, *setup, run);
    ADD_FAILURE() << "a trajectory above its row budget was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.csv would hold"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(!fs::exists(fs::path(d) / "out") || fs::is_empty(fs::path(d) / "out"));
}

TEST(Cli, AcmPrintsThePairsThatMakeSelfCollisionUsable) {
  // The UR5e cell with self-collision on: its start (a tip target solved with the roadmap's
  // padding) is refused, as the wrist links always touch; with the pairs `arm_plan acm`
  // prints pasted into the scenario, it checks and runs.
  const std::string d = tempDir("acm");
  const std::string dir = ARMPLAN_SCENARIO_DIR;
  // The cell without the pairs it ships with.
  std::string cell = slurp(fs::path(dir) / "ur5e_cell.yaml");
  const size_t from = cell.find("# The link pairs"),
               to = cell.find('\n', cell.find("\ncollision:", from) + 1);
  ASSERT_NE(from, std::string::npos);
  cell.erase(from, to + 1 - from);
  ASSERT_EQ(cell.find("\ncollision:"), std::string::npos);
  fs::copy(fs::path(dir) / "robots", fs::path(d) / "robots", fs::copy_options::recursive);
  fs::copy(fs::path(dir) / "meshes", fs::path(d) / "meshes", fs::copy_options::recursive);
  const Output acm = sh(kCli + " acm " + write(d, "cell.yaml", cell));
  ASSERT_EQ(acm.code, 0) << acm.text;
  const size_t at = acm.text.find("collision:\n  allowed_pairs: [[");
  ASSERT_NE(at, std::string::npos) << acm.text;
  EXPECT_NE(acm.text.find("[wrist_1_joint, wrist_3_joint]"), std::string::npos) << acm.text;
  const Output refused =
      sh(kCli + " check " + write(d, "self.yaml", cell + "collision: {self_collision: true}\n"));
  EXPECT_EQ(refused.code, 2) << refused.text;
  std::string pairs = acm.text.substr(at);
  pairs.replace(0, std::string("collision:\n").size(), "collision:\n  self_collision: true\n");
  const std::string with = write(d, "with.yaml", cell + pairs);
  const Output ok = sh(kCli + " run " + with + " --out " + d + "/out --quiet");
  EXPECT_EQ(ok.code, 0) << ok.text << "\n" << pairs;
  EXPECT_EQ(sh(kCli + " acm " + with + " --out x").code, 2);  // acm takes FILE, --seed, --never
  EXPECT_EQ(sh(kCli + " run " + with + " --never").code, 2);  // an option of acm only

  // The same pairs from an SRDF beside the URDF (links by URDF name), as MoveIt ships them.
  write(d, "robots/ur5e.srdf",
        "<robot name=\"ur5e\">\n"
        "  <disable_collisions link1=\"forearm_link\" link2=\"wrist_2_link\" reason=\"Default\"/>\n"
        "  <disable_collisions link1=\"wrist_1_link\" link2=\"tool0\" reason=\"Default\"/>\n"
        "</robot>\n");
  std::string srdf_cell = cell;
  const std::string urdf_key = "urdf: robots/ur5e.urdf";
  ASSERT_NE(srdf_cell.find(urdf_key), std::string::npos);
  srdf_cell.replace(srdf_cell.find(urdf_key), urdf_key.size(),
                    urdf_key + "\n  srdf: robots/ur5e.srdf");
  const Output srdf = sh(kCli + " check " +
                         write(d, "srdf.yaml", srdf_cell + "collision: {self_collision: true}\n"));
  EXPECT_EQ(srdf.code, 0) << srdf.text;
  const Output typo =
      sh(kCli + " check " +
         write(d, "typo.yaml",
               std::string(srdf_cell).replace(srdf_cell.find("ur5e.srdf"), 9, "none.srdf")));
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.text.find("robot.srdf"), std::string::npos) << typo.text;

  // --never adds the pairs that touch in no sample: a superset, on the PUMA 560 cell.
  const std::string puma = std::string(ARMPLAN_SCENARIO_DIR) + "/puma560_cell.yaml";
  const Output always = sh(kCli + " acm " + puma), never = sh(kCli + " acm " + puma + " --never");
  ASSERT_EQ(always.code, 0);
  ASSERT_EQ(never.code, 0);
  auto count = [](const std::string& t) { return std::count(t.begin(), t.end(), '[') - 1; };
  EXPECT_GT(count(never.text), count(always.text)) << never.text;
  EXPECT_NE(never.text.find("[joint2, joint4]"), std::string::npos) << never.text;
}
