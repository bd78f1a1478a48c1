// armplan.Robot: presets, DH rows and URDF files; forward kinematics, inverse dynamics (RNEA),
// the mass matrix, gravity torques and the tool Jacobian, each for one configuration (a
// vector) or many (an (N, dof) array, looped over in C++ without the GIL).
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "armplan/robot/dynamics.hpp"
#include "armplan/robot/kinematics.hpp"
#include "armplan/robot/presets.hpp"
#include "armplan/robot/urdf.hpp"
#include "bindings.hpp"
#include "robot.hpp"

namespace armplan::python {

namespace {

/// Rows of a configuration argument: (dof,) → 1 row, (N, dof) → N rows.
struct Rows {
  size_t count = 1;
  bool batch = false;
};

Rows rowsOf(const InArray& q, int dof, const char* what) {
  if (q.ndim() == 1) {
    requireShape(q, what, {dof});
    return {1, false};
  }
  requireShape(q, what, {-1, dof});
  return {q.shape(0), true};
}

void sameRows(const InArray& a, const Rows& r, int dof, const char* what) {
  if (r.batch)
    requireShape(a, what, {static_cast<long>(r.count), dof});
  else
    requireShape(a, what, {dof});
}

using Vec = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

Robot::Robot(RobotSpec spec)
    : model(std::make_shared<const RobotModel>(std::move(spec))), ws(*model) {}

void Robot::toolPoses(const double* q, size_t count, double* out) {
  const int n = model->dof();
  for (size_t k = 0; k < count; ++k) {
    forwardKinematics(*model, ws, Vec(q + k * static_cast<size_t>(n), n));
    writePose(tipPose(*model, ws), out + 16 * k);
  }
}

void bindRobot(nb::module_& m) {
  nb::class_<Robot>(m, "Robot",
                    "An immutable serial-arm model (kinematics, dynamics, limits, link geometry) "
                    "with its own scratch workspace. Not thread-safe: use one Robot per thread.")
      .def_static(
          "preset",
          [](const std::string& name) {
            if (name == "puma560") return Robot(puma560());
            if (name == "ur5e") return Robot(ur5e());
            if (name == "generic7dof") return Robot(generic7Dof());
            throw Error("preset: unknown robot '" + name + "' (puma560, ur5e, generic7dof)");
          },
          nb::arg("name"), "A preset arm: 'puma560', 'ur5e' or 'generic7dof'.")
      .def_static(
          "planar",
          [](const std::vector<double>& lengths, const std::vector<double>& masses, double radius) {
            return Robot(planarArm(lengths, masses, radius));
          },
          nb::arg("lengths"), nb::arg("masses"), nb::arg("radius") = 0.02,
          "Planar arm in the vertical x-y plane: link lengths [m] and masses [kg], capsule "
          "links of `radius` [m], joints revolute about z with limits ±π.")
      .def_static(
          "from_dh",
          [](InArray rows, std::optional<std::vector<double>> masses, double radius,
             std::vector<double> gravity, double lower, double upper, double velocity,
             double acceleration, const std::string& name) {
            requireShape(rows, "from_dh: rows", {-1, 4});
            RobotSpec spec;
            spec.name = name;
            if (gravity.size() != 3) throw Error("from_dh: gravity must have 3 values");
            spec.gravity = Eigen::Vector3d(gravity[0], gravity[1], gravity[2]);
            const size_t n = rows.shape(0);
            if (masses && masses->size() != n)
              throw Error("from_dh: masses must have one value per row");
            for (size_t i = 0; i < n; ++i) {
              JointSpec j;
              j.a = at(rows, i, 0);
              j.alpha = at(rows, i, 1);
              j.d = at(rows, i, 2);
              j.offset = at(rows, i, 3);
              j.mass = masses ? (*masses)[i] : 1.0;
              j.geometry.radius = radius;
              j.limits.lower = lower;
              j.limits.upper = upper;
              j.limits.velocity = velocity;
              j.limits.acceleration = acceleration;
              spec.joints.push_back(j);
            }
            return Robot(std::move(spec));
          },
          nb::arg("rows"), nb::arg("masses") = nb::none(), nb::arg("radius") = 0.05,
          nb::arg("gravity") = std::vector<double>{0.0, 0.0, -9.81}, nb::arg("lower") = -M_PI,
          nb::arg("upper") = M_PI, nb::arg("velocity") = 1.0, nb::arg("acceleration") = 2.0,
          nb::arg("name") = "robot",
          "Revolute arm from standard DH rows, an (n, 4) array of [a, alpha, d, theta_offset] "
          "(A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α)); links are uniform solid cylinders of `masses` [kg] "
          "and capsules of `radius` [m]; every joint gets the same limits [rad, rad/s, rad/s²].")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::string& base_link, const std::string& tip_link,
             const std::string& srdf, double acceleration) {
            UrdfOptions o;
            o.base_link = base_link;
            o.tip_link = tip_link;
            o.srdf = srdf;
            o.acceleration = acceleration;
            nb::gil_scoped_release release;
            return Robot(loadUrdf(path, o));
          },
          nb::arg("path"), nb::arg("base_link") = "", nb::arg("tip_link") = "",
          nb::arg("srdf") = "", nb::arg("acceleration") = 2.0,
          "The serial chain of a URDF file from `base_link` (empty: the root) to `tip_link` "
          "(empty: the one leaf), with an SRDF's disabled collision pairs if given.")
      .def_prop_ro(
          "dof", [](const Robot& r) { return r.model->dof(); }, "Number of joints.")
      .def_prop_ro("name", [](const Robot& r) { return r.model->spec().name; })
      .def_prop_ro("joint_names",
                   [](const Robot& r) {
                     std::vector<std::string> names;
                     for (int i = 0; i < r.model->dof(); ++i)
                       names.push_back(r.model->joint(i).name);
                     return names;
                   })
      .def_prop_ro(
          "lower", [](const Robot& r) { return doubleArray(r.model->lowerLimits()); },
          "Lower position limits [rad|m].", nb::rv_policy::move)
      .def_prop_ro(
          "upper", [](const Robot& r) { return doubleArray(r.model->upperLimits()); },
          "Upper position limits [rad|m].", nb::rv_policy::move)
      .def_prop_ro(
          "velocity_limits",
          [](const Robot& r) {
            std::vector<double> v;
            for (int i = 0; i < r.model->dof(); ++i) v.push_back(r.model->joint(i).limits.velocity);
            return doubleArray(v);
          },
          "Joint velocity limits [rad/s|m/s].", nb::rv_policy::move)
      .def(
          "tool_pose",
          [](Robot& r, InArray q) {
            const Rows rows = rowsOf(q, r.model->dof(), "tool_pose: q");
            double* out = nullptr;
            OutArray a = rows.batch ? newArray({rows.count, 4, 4}, out) : newArray({4, 4}, out);
            nb::gil_scoped_release release;
            r.toolPoses(q.data(), rows.count, out);
            return a;
          },
          nb::arg("q"),
          "World pose of the tool frame as a 4 × 4 matrix; for an (N, dof) array, (N, 4, 4).")
      .def(
          "frame_poses",
          [](Robot& r, InArray q) {
            const int n = r.model->dof();
            requireShape(q, "frame_poses: q", {n});
            double* out = nullptr;
            OutArray a = newArray({static_cast<size_t>(n) + 1, 4, 4}, out);
            forwardKinematics(*r.model, r.ws, Vec(q.data(), n));
            for (int i = 0; i <= n; ++i) writePose(framePose(r.ws, i), out + 16 * i);
            return a;
          },
          nb::arg("q"), "World poses of frames 0 (base) to dof (last link), (dof + 1, 4, 4).")
      .def(
          "rnea",
          [](Robot& r, InArray q, InArray qd, InArray qdd, bool gravity, bool friction,
             bool armature) {
            const int n = r.model->dof();
            const Rows rows = rowsOf(q, n, "rnea: q");
            sameRows(qd, rows, n, "rnea: qd");
            sameRows(qdd, rows, n, "rnea: qdd");
            double* out = nullptr;
            OutArray a = rows.batch ? newArray({rows.count, static_cast<size_t>(n)}, out)
                                    : newArray({static_cast<size_t>(n)}, out);
            const DynamicsTerms terms{gravity, friction, armature};
            nb::gil_scoped_release release;
            for (size_t k = 0; k < rows.count; ++k) {
              const size_t o = k * static_cast<size_t>(n);
              Eigen::Map<Eigen::VectorXd> tau(out + o, n);
              inverseDynamics(*r.model, r.ws, Vec(q.data() + o, n), Vec(qd.data() + o, n),
                              Vec(qdd.data() + o, n), tau, terms);
            }
            return a;
          },
          nb::arg("q"), nb::arg("qd"), nb::arg("qdd"), nb::arg("gravity") = true,
          nb::arg("friction") = true, nb::arg("armature") = true,
          "Inverse dynamics (RNEA): joint torques τ [N·m|N] for q, q̇, q̈ (vectors, or (N, dof) "
          "arrays), with or without gravity, friction and armature.")
      .def(
          "mass_matrix",
          [](Robot& r, InArray q, bool armature) {
            const int n = r.model->dof();
            const auto un = static_cast<size_t>(n);
            const Rows rows = rowsOf(q, n, "mass_matrix: q");
            double* out = nullptr;
            OutArray a = rows.batch ? newArray({rows.count, un, un}, out) : newArray({un, un}, out);
            nb::gil_scoped_release release;
            Eigen::MatrixXd M(n, n);
            for (size_t k = 0; k < rows.count; ++k) {
              massMatrix(*r.model, r.ws, Vec(q.data() + k * un, n), M, armature);
              Eigen::Map<Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(out + k * un * un, n, n) =
                  M;
            }
            return a;
          },
          nb::arg("q"), nb::arg("armature") = true,
          "Joint-space mass matrix D(q) [kg·m²] (CRBA), plus diag(armature); (N, dof, dof) for "
          "many configurations.")
      .def(
          "gravity_torques",
          [](Robot& r, InArray q) {
            const int n = r.model->dof();
            requireShape(q, "gravity_torques: q", {n});
            Eigen::VectorXd g(n);
            gravityTorques(*r.model, r.ws, Vec(q.data(), n), g);
            return doubleArray(g);
          },
          nb::arg("q"), "Gravity torques G(q) [N·m|N].")
      .def(
          "tool_jacobian",
          [](Robot& r, InArray q) {
            const int n = r.model->dof();
            requireShape(q, "tool_jacobian: q", {n});
            forwardKinematics(*r.model, r.ws, Vec(q.data(), n));
            Matrix6Xd J(6, n);
            tipJacobian(*r.model, r.ws, J);
            double* out = nullptr;
            OutArray a = newArray({6, static_cast<size_t>(n)}, out);
            Eigen::Map<Eigen::Matrix<double, 6, -1, Eigen::RowMajor>>(out, 6, n) = J;
            return a;
          },
          nb::arg("q"),
          "Geometric Jacobian of the tool-frame origin, (6, dof): linear rows first, world axes.")
      .def(
          "potential_energy",
          [](Robot& r, InArray q) {
            requireShape(q, "potential_energy: q", {r.model->dof()});
            return potentialEnergy(*r.model, r.ws, Vec(q.data(), r.model->dof()));
          },
          nb::arg("q"), "Potential energy of the arm in gravity [J].")
      .def(
          "_time_tool_pose",
          [](Robot& r, InArray q, int repeats) {
            // The same loop as tool_pose, timed in C++ (the benchmark's reference).
            const Rows rows = rowsOf(q, r.model->dof(), "_time_tool_pose: q");
            std::vector<double> out(rows.count * 16);
            nb::gil_scoped_release release;
            const auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < repeats; ++k) r.toolPoses(q.data(), rows.count, out.data());
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                   std::max(1, repeats);
          },
          nb::arg("q"), nb::arg("repeats"),
          "Seconds per tool_pose call over `q`, measured inside C++ (for benchmarks).")
      .def("__repr__", [](const Robot& r) {
        return "<armplan.Robot '" + r.model->spec().name + "', " + std::to_string(r.model->dof()) +
               " DoF>";
      });
}

}  // namespace armplan::python
