#pragma once
// The Python module's shared helpers: NumPy arrays in and out, poses as 4 × 4 matrices, and
// one bind function per concept (robot.cpp, world.cpp, planner.cpp, scenario.cpp).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <initializer_list>
#include <string>

#include "armplan/error.hpp"

namespace armplan::python {

namespace nb = nanobind;

/// A C-ordered float64 array on the CPU.
using Float64Array = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

/// What every function takes for numbers: any array-like (a NumPy array of float64 in C order
/// is used as is; anything else goes through numpy.ascontiguousarray(x, dtype=float64)).
struct InArray {
  Float64Array array;
  nb::object converted;  ///< keeps a converted array alive
  [[nodiscard]] size_t ndim() const { return array.ndim(); }
  [[nodiscard]] size_t shape(size_t i) const { return array.shape(i); }
  [[nodiscard]] size_t size() const { return array.size(); }
  [[nodiscard]] const double* data() const { return array.data(); }
};
/// Element (i, j) of a C-ordered 2-D array.
template <class A>
auto at(const A& a, size_t i, size_t j) {
  return a.data()[i * a.shape(1) + j];
}

/// A new float64 NumPy array.
using OutArray = nb::ndarray<nb::numpy, double>;

/// A fresh, uninitialised float64 array of `shape`, owned by Python; `data` points at it.
inline OutArray newArray(std::initializer_list<size_t> shape, double*& data) {
  size_t count = 1;
  for (size_t s : shape) count *= s;
  data = new double[count > 0 ? count : 1];
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArray(data, shape, owner);
}

/// A fresh int64 array holding `values`.
template <class V>
nb::ndarray<nb::numpy, std::int64_t> intArray(const V& values) {
  auto* data = new std::int64_t[values.size() > 0 ? values.size() : 1];
  for (size_t i = 0; i < values.size(); ++i) data[i] = static_cast<std::int64_t>(values[i]);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<std::int64_t*>(p); });
  return nb::ndarray<nb::numpy, std::int64_t>(data, {values.size()}, owner);
}

/// A fresh float64 vector holding `values`.
template <class V>
OutArray doubleArray(const V& values) {
  double* data = nullptr;
  OutArray a = newArray({static_cast<size_t>(values.size())}, data);
  for (size_t i = 0; i < static_cast<size_t>(values.size()); ++i)
    data[i] = static_cast<double>(values[i]);
  return a;
}

/// Throws armplan::Error (a Python armplan.Error) naming `what` unless `a` has `ndim`
/// dimensions and, where given, those sizes (-1: any).
inline void requireShape(const InArray& a, const char* what, std::initializer_list<long> shape) {
  bool ok = a.ndim() == shape.size();
  size_t k = 0;
  for (long s : shape) {
    if (ok && s >= 0 && a.shape(k) != static_cast<size_t>(s)) ok = false;
    ++k;
  }
  if (ok) return;
  std::string want = "(", got = "(";
  k = 0;
  for (long s : shape) want += (k++ ? ", " : "") + (s < 0 ? std::string("n") : std::to_string(s));
  for (size_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
  throw Error(std::string(what) + ": expected an array of shape " + want + "), got " + got + ")");
}

/// A pose as a 4 × 4 homogeneous matrix written at `out` (row-major).
inline void writePose(const Eigen::Isometry3d& pose, double* out) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[4 * r + c] = pose.matrix()(r, c);
}

inline OutArray poseArray(const Eigen::Isometry3d& pose) {
  double* data = nullptr;
  OutArray a = newArray({4, 4}, data);
  writePose(pose, data);
  return a;
}

/// A 4 × 4 homogeneous matrix (rotation orthonormal to 1e-6) as a pose; None: identity.
Eigen::Isometry3d poseFrom(const nb::object& matrix, const char* what);

void bindRobot(nb::module_& m);
void bindWorld(nb::module_& m);
void bindPlanner(nb::module_& m);
void bindScenario(nb::module_& m);

}  // namespace armplan::python

namespace nanobind::detail {

template <>
struct type_caster<armplan::python::InArray> {
  NB_TYPE_CASTER(armplan::python::InArray, const_name("numpy.typing.ArrayLike"))

  bool from_python(handle src, uint8_t flags, cleanup_list* cleanup) noexcept {
    make_caster<armplan::python::Float64Array> direct;
    if (direct.from_python(src, flags, cleanup)) {
      value.array = direct.value;
      return true;
    }
    if (!(flags & static_cast<uint8_t>(cast_flags::convert))) return false;
    object converted;
    try {
      converted =
          module_::import_("numpy").attr("ascontiguousarray")(src, arg("dtype") = "float64");
    } catch (...) {
      PyErr_Clear();
      return false;
    }
    if (!direct.from_python(converted, flags, cleanup)) return false;
    value.array = direct.value;
    value.converted = std::move(converted);
    return true;
  }

  static handle from_cpp(const armplan::python::InArray& v, rv_policy policy,
                         cleanup_list* cleanup) noexcept {
    return make_caster<armplan::python::Float64Array>::from_cpp(v.array, policy, cleanup);
  }
};

}  // namespace nanobind::detail
