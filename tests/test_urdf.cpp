// URDF import: the shipped UR5e against its DH rows, random URDFs against an independent
// composition of their transforms, SRDF pairs, and the errors of bad files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "armplan/collision/checker.hpp"
#include "armplan/collision/mesh_io.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
#include "chain_properties.hpp"
#include "random_robot.hpp"
#include "urdf_files.hpp"

using namespace armplan;
using namespace armplan::test;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

/// Options naming the chain's base and tip links.
UrdfOptions chainOf(const std::string& base, const std::string& tip) {
  UrdfOptions o;
  o.base_link = base;
  o.tip_link = tip;
  return o;
}

constexpr double kPi = 3.141592653589793;

// A random chain as URDF text, with fixed joints and their links mid-chain, and the same chain
// as plain data for an independent forward composition.
struct RandomUrdf {
  struct Link {
    double mass = 0;
    Vector3d com = Vector3d::Zero();
    Matrix3d inertia = Matrix3d::Zero();  // about the COM, link axes
  };
  struct Joint {
    int type = 0;  // 0 revolute, 1 continuous, 2 prismatic, 3 fixed
    Isometry3d origin = Isometry3d::Identity();
    Vector3d axis = Vector3d::UnitZ();
  };
  std::string xml;
  std::vector<Joint> joints;  // joint k connects link k to link k+1 (link 0 is the base)
  std::vector<Link> links;
  int moving = 0;

  /// World poses of every link at q (moving joints only).
  [[nodiscard]] std::vector<Isometry3d> poses(const VectorXd& q) const {
    std::vector<Isometry3d> T{Isometry3d::Identity()};
    int m = 0;
    for (const Joint& j : joints) {
      Isometry3d motion = Isometry3d::Identity();
      if (j.type == 0 || j.type == 1)
        motion.linear() = Eigen::AngleAxisd(q[m++], j.axis.normalized()).toRotationMatrix();
      if (j.type == 2) motion.translation() = q[m++] * j.axis.normalized();
      T.push_back(T.back() * j.origin * motion);
    }
    return T;
  }
};

RandomUrdf randomUrdf(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 1.0);
  std::bernoulli_distribution coin(0.5), rare(0.25);
  RandomUrdf r;
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\"?>\n<robot name=\"random\">\n";
  auto addLink = [&](int index, bool massless) {
    RandomUrdf::Link l;
    x << "  <link name=\"l" << index << "\">\n";
    if (!massless) {
      const Vector3d o(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)),
          a(3 * u(rng), 3 * u(rng), 3 * u(rng));
      Matrix3d A = test::randomMatrix<3, 3>(rng);
      const Matrix3d I = 0.05 * (A * A.transpose() + 0.1 * Matrix3d::Identity());
      l.mass = 2.0 * pos(rng);
      l.com = o;
      l.inertia = rpy(a) * I * rpy(a).transpose();
      x << "    <inertial><origin xyz=\"" << str(o) << "\" rpy=\"" << str(a) << "\"/><mass value=\""
        << l.mass << "\"/><inertia ixx=\"" << I(0, 0) << "\" ixy=\"" << I(0, 1) << "\" ixz=\""
        << I(0, 2) << "\" iyy=\"" << I(1, 1) << "\" iyz=\"" << I(1, 2) << "\" izz=\"" << I(2, 2)
        << "\"/></inertial>\n";
      x << "    <collision><origin xyz=\"" << str(o)
        << "\" rpy=\"0 0 0\"/><geometry><box size=\"0.05 0.04 0.03\"/></geometry></collision>\n";
    }
    x << "  </link>\n";
    r.links.push_back(l);
  };
  addLink(0, true);
  int index = 0;
  for (int m = 0; m < n; ++m) {
    const int extra = rare(rng) ? 1 : 0;  // a fixed joint and a massive link after this one
    for (int k = 0; k <= extra; ++k) {
      RandomUrdf::Joint j;
      j.type = k == 1 ? 3 : (rare(rng) ? 2 : (coin(rng) ? 0 : 1));
      const Vector3d xyz(0.4 * u(rng), 0.4 * u(rng), 0.4 * u(rng)),
          a(3 * u(rng), 3 * u(rng), 3 * u(rng));
      j.origin = pose(xyz, a);
      j.axis = Vector3d(u(rng), u(rng), u(rng) + 1e-3) * (0.5 + pos(rng));
      addLink(index + 1, false);
      const char* type[] = {"revolute", "continuous", "prismatic", "fixed"};
      x << "  <joint name=\"j" << index << "\" type=\"" << type[j.type]
        << "\">\n    <parent link=\"l" << index << "\"/><child link=\"l" << index + 1
        << "\"/>\n    <origin xyz=\"" << str(xyz) << "\" rpy=\"" << str(a) << "\"/>\n";
      if (j.type != 3) x << "    <axis xyz=\"" << str(j.axis) << "\"/>\n";
      if (j.type == 0 || j.type == 2)
        x << "    <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"2\"/>\n";
      if (j.type != 3) x << "    <dynamics damping=\"0.1\" friction=\"0.05\"/>\n";
      x << "  </joint>\n";
      r.joints.push_back(j);
      ++index;
    }
  }
  x << "</robot>\n";
  r.xml = x.str();
  r.moving = n;
  return r;
}

}  // namespace

// The shipped URDF equals the same arm built from its DH rows (with Universal Robots' base
// frame turned by π and the tool0 frame of its URDF).
TEST(Urdf, Ur5eEqualsItsDhRows) {
  const RobotSpec urdf = loadUrdf(std::string(ARMPLAN_SCENARIO_DIR) + "/robots/ur5e.urdf");
  ASSERT_EQ(urdf.joints.size(), 6u);
  EXPECT_EQ(urdf.joints[2].name, "elbow_joint");
  RobotSpec dh = ur5e();
  dh.base = pose(Vector3d::Zero(), Vector3d(0, 0, kPi));
  dh.tool = pose(Vector3d::Zero(), Vector3d(0, -kPi / 2, -kPi / 2)) *
            pose(Vector3d::Zero(), Vector3d(kPi / 2, 0, kPi / 2));
  const RobotModel a(dh), b(urdf);
  EXPECT_TRUE(b.hasPlacements());
  Workspace wa(a), wb(b);
  std::mt19937_64 rng(5);
  for (int s = 0; s < 200; ++s) {
    const VectorXd q = test::randomVector(rng, 6, 3.0), qd = test::randomVector(rng, 6, 2.0),
                   qdd = test::randomVector(rng, 6, 5.0);
    EXPECT_LT((tipPose(a, wa, q).matrix() - tipPose(b, wb, q).matrix()).cwiseAbs().maxCoeff(),
              1e-12);
    for (size_t i = 0; i < 6; ++i) EXPECT_LT((wa.com[i] - wb.com[i]).norm(), 1e-12);
    Matrix6Xd Ja(6, 6), Jb(6, 6);
    tipJacobian(a, wa, Ja);
    tipJacobian(b, wb, Jb);
    EXPECT_LT((Ja - Jb).cwiseAbs().maxCoeff(), 1e-12);
    VectorXd ta(6), tb(6);
    inverseDynamics(a, wa, q, qd, qdd, ta);
    inverseDynamics(b, wb, q, qd, qdd, tb);
    EXPECT_LT((ta - tb).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + ta.cwiseAbs().maxCoeff()));
    MatrixXd Ma(6, 6), Mb(6, 6);
    massMatrix(a, wa, q, Ma);
    massMatrix(b, wb, q, Mb);
    EXPECT_LT((Ma - Mb).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Ma.cwiseAbs().maxCoeff()));
  }
  // Collision bodies: one cylinder per link, in frame i where the link frame puts it.
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(b.linkGeometry(i).kind, LinkGeometry::Kind::Shapes);
    ASSERT_EQ(b.linkGeometry(i).shapes.size(), 1u);
    EXPECT_EQ(b.linkGeometry(i).shapes[0].kind, Shape::Kind::Cylinder);
  }
}

TEST(Urdf, SrdfDisabledCollisionsBecomeAllowedPairs) {
  // The UR5e's links by URDF name: a link fixed to a moving one counts as it (tool0 and flange
  // are wrist_3_link's, base_link_inertia is the base's), pairs with the base are kBaseLink's,
  // adjacent pairs, pairs inside one model link and repeats are dropped; the model skips
  // exactly the remaining pairs.
  const std::string dir = tempDir(), urdf = std::string(ARMPLAN_SCENARIO_DIR) + "/robots/ur5e.urdf";
  const std::string srdf = dir + "/ur5e.srdf";
  write(srdf, R"(<?xml version="1.0"?>
<robot name="ur5e">
  <group name="arm"><chain base_link="base_link" tip_link="tool0"/></group>
  <disable_collisions link1="base_link" link2="shoulder_link" reason="Adjacent"/>
  <disable_collisions link1="shoulder_link" link2="wrist_1_link" reason="Never"/>
  <disable_collisions link1="wrist_1_link" link2="shoulder_link" reason="Never"/>
  <disable_collisions link1="wrist_3_link" link2="flange" reason="Adjacent"/>
  <disable_collisions link1="tool0" link2="upper_arm_link" reason="Never"/>
  <disable_collisions link1="base_link_inertia" link2="forearm_link" reason="Never"/>
</robot>
)");
  UrdfOptions o;
  o.srdf = srdf;
  const RobotSpec spec = loadUrdf(urdf, o);
  const std::vector<std::pair<int, int>> expected{{kBaseLink, 2}, {0, 3}, {1, 5}};
  EXPECT_EQ(spec.allowed_collisions, expected);
  const RobotModel model(spec);
  for (int i = kBaseLink; i < 6; ++i)
    for (int j = kBaseLink; j < 6; ++j) {
      const std::pair<int, int> p(std::min(i, j), std::max(i, j));
      EXPECT_EQ(
          model.collisionAllowed(i, j),  // adjacent: never checked
          std::abs(i - j) < 2 || std::find(expected.begin(), expected.end(), p) != expected.end())
          << i << " " << j;
    }
  EXPECT_TRUE(loadUrdf(urdf).allowed_collisions.empty());

  // Errors name the SRDF, the line and the reason.
  auto fails = [&](const std::string& text) {
    write(srdf, text);
    return expectError([&] { (void)loadUrdf(urdf, o); });
  };
  EXPECT_NE(
      fails("<robot>\n<disable_collisions link1=\"wrist_1_link\" link2=\"gripper\"/>\n</robot>")
          .find("ur5e.srdf:2: <disable_collisions>: link2 'gripper' is not a link of the URDF"),
      std::string::npos);
  EXPECT_NE(fails("<robot>\n\n<disable_collisions link1=\"wrist_1_link\"/></robot>")
                .find("ur5e.srdf:3: <disable_collisions>: the attribute link2 is missing"),
            std::string::npos);
  EXPECT_NE(fails("<robot><disable_collisions").find("ur5e.srdf:1:"), std::string::npos);
  EXPECT_NE(fails("<semantic/>").find("not an SRDF"), std::string::npos);
  o.srdf = dir + "/missing.srdf";
  EXPECT_NE(expectError([&] { (void)loadUrdf(urdf, o); }).find("cannot open the SRDF"),
            std::string::npos);
}

// Random URDFs (any origins and axes, fixed joints and massive links mid-chain, continuous and
// prismatic joints) against the composition of their transforms written here: tool pose,
// potential energy, and kinetic energy from finite-difference link velocities.
TEST(Urdf, RandomChainsMatchTheirTransforms) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 6;
    const RandomUrdf r = randomUrdf(rng, n);
    const RobotModel model(parseUrdf(r.xml, {}, "random.urdf"));
    ASSERT_EQ(model.dof(), n);
    Workspace ws(model);
    const Vector3d g = model.gravity();
    for (int s = 0; s < 4; ++s) {
      const VectorXd q = test::randomVector(rng, n, 2.5), qd = test::randomVector(rng, n, 1.5);
      const auto T = r.poses(q);
      EXPECT_LT((tipPose(model, ws, q).matrix() - T.back().matrix()).cwiseAbs().maxCoeff(), 1e-12);
      double pe = 0;
      for (size_t k = 0; k < T.size(); ++k) pe -= r.links[k].mass * g.dot(T[k] * r.links[k].com);
      pe += r.links[0].mass * g.dot(r.links[0].com);  // the base does not move
      EXPECT_NEAR(potentialEnergy(model, ws, q), pe, 1e-10 * (1 + std::abs(pe)));
      const double h = 1e-6;
      const auto Tp = r.poses(q + h * qd), Tm = r.poses(q - h * qd);
      double ke = 0;
      for (size_t k = 1; k < T.size(); ++k) {
        const RandomUrdf::Link& l = r.links[k];
        const Vector3d v = (Tp[k] * l.com - Tm[k] * l.com) / (2 * h);
        const Matrix3d W = (Tp[k].linear() - Tm[k].linear()) / (2 * h) * T[k].linear().transpose();
        const Vector3d w(W(2, 1), W(0, 2), W(1, 0));
        ke += 0.5 * l.mass * v.squaredNorm() +
              0.5 * w.dot(T[k].linear() * l.inertia * T[k].linear().transpose() * w);
      }
      EXPECT_NEAR(kineticEnergy(model, ws, q, qd), ke, 1e-7 * (1 + ke)) << "trial " << trial;
    }
    // The Lagrangian identities (RNEA = Dq̈ + Cq̇ + G + friction, Ḋ − 2C skew, forward
    // dynamics inverting RNEA, kinetic energy, G = ∂PE/∂q) on the imported model.
    int states = 0;
    test::checkChainProperties(model, rng, states);
    // Joint friction and limits came through.
    EXPECT_DOUBLE_EQ(model.joint(0).viscous_friction, 0.1);
    EXPECT_DOUBLE_EQ(model.joint(0).coulomb_friction, 0.05);
  }
}

TEST(Urdf, ErrorsNameTheFileTheElementAndTheReason) {
  const std::string dir = tempDir();
  const std::string ok = std::string(ARMPLAN_SCENARIO_DIR) + "/robots/ur5e.urdf";
  auto has = [](const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << msg << "\n  lacks: " << part;
  };
  has(expectError([&] { (void)loadUrdf(dir + "/missing.urdf"); }), "missing.urdf: cannot open");
  has(expectError(
          [&] { (void)parseUrdf("<robot name='x'>\n<link name='a'>\n</robot>", {}, "bad.urdf"); }),
      "bad.urdf:3:");
  has(expectError([&] { (void)parseUrdf("<robt/>", {}, "r.urdf"); }),
      "root element must be <robot>");
  has(expectError([&] { (void)parseUrdf("<robot name=\"a\xdf", {}, "u.urdf"); }),
      "u.urdf: not a URDF (not valid UTF-8)");
  has(expectError([&] { (void)parseUrdf(std::string("<robot\0>", 8), {}, "n.urdf"); }), "NUL byte");
  has(expectError([&] {
        (void)parseUrdf("<robot name='x'><link name='a'/><link name='b'/></robot>", {}, "two.urdf");
      }),
      "two.urdf: not a valid URDF");
  has(expectError([&] { (void)loadUrdf(ok, chainOf("no_such_link", "")); }),
      "there is no link 'no_such_link'");
  has(expectError([&] { (void)loadUrdf(ok, chainOf("", "nothing")); }),
      "tip_link: there is no link 'nothing'");
  has(expectError([&] { (void)loadUrdf(ok, chainOf("forearm_link", "shoulder_link")); }),
      "is not below link 'forearm_link'");
  const std::string two = R"(<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="TYPE"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>MIMIC</joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  auto variant = [&](const std::string& type, const std::string& mimic) {
    std::string s = two;
    s.replace(s.find("TYPE"), 4, type);
    s.replace(s.find("MIMIC"), 5, mimic);
    return s;
  };
  has(expectError([&] { (void)parseUrdf(variant("floating", ""), {}, "f.urdf"); }),
      "f.urdf:3: <joint name=\"j1\">: floating and planar joints are not supported");
  has(expectError([&] { (void)parseUrdf(variant("planar", ""), {}, "p.urdf"); }), "planar");
  has(expectError(
          [&] { (void)parseUrdf(variant("revolute", "<mimic joint=\"j2\"/>"), {}, "m.urdf"); }),
      "mimic joints are not supported");
  const std::string loop = R"(<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="c"/><child link="CHILD"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  auto closing = [&](const std::string& child) {
    std::string s = loop;
    s.replace(s.find("CHILD"), 5, child);
    return s;
  };
  has(expectError([&] { (void)parseUrdf(closing("b"), {}, "c.urdf"); }),
      "c.urdf:5: <joint name=\"j3\">: link 'b' already has the parent joint 'j1' (a closed chain");
  has(expectError([&] { (void)parseUrdf(closing("c"), {}, "c.urdf"); }),
      "link 'c' is its own parent");
  has(expectError([&] { (void)parseUrdf(closing("a"), {}, "c.urdf"); }),
      "the joints form a closed chain through link");
  const std::string branch = R"(<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="b"/><child link="d"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  has(expectError([&] { (void)parseUrdf(branch, chainOf("a", "c"), "b.urdf"); }),
      "b.urdf:5: <joint name=\"j3\">: a moving joint branches off the chain");
  has(expectError([&] { (void)parseUrdf(branch, {}, "b.urdf"); }), "2 leaf links ('c', 'd')");
  const std::string mesh = R"(<robot name="t"><link name="a"/>
  <link name="b"><collision><geometry><mesh filename="FILE"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint></robot>)";
  auto withMesh = [&](const std::string& file) {
    std::string s = mesh;
    s.replace(s.find("FILE"), 4, file);
    return s;
  };
  has(expectError([&] { (void)parseUrdf(withMesh("package://ur/x.stl"), {}, "k.urdf", dir); }),
      "package:// names need a ROS package path");
  has(expectError([&] { (void)parseUrdf(withMesh("nothere.stl"), {}, "k.urdf", dir); }),
      "k.urdf:2: <link name=\"b\">: collision: mesh file '");
  write(dir + "/junk.stl", "this is not a mesh\n");
  has(expectError([&] { (void)parseUrdf(withMesh("junk.stl"), {}, "k.urdf", dir); }), "junk.stl");
  // A continuous joint gets the configured range; a relative mesh path resolves.
  write(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  UrdfOptions o;
  o.continuous_range = 2.0;
  const RobotSpec spec = parseUrdf(withMesh("tri.obj"), o, "k.urdf", dir);
  EXPECT_DOUBLE_EQ(spec.joints[0].limits.upper, 2.0);
  ASSERT_EQ(spec.joints[0].geometry.shapes.size(), 1u);
  EXPECT_EQ(spec.joints[0].geometry.shapes[0].triangles.size(), 1u);
}
