// The typed YAML field readers of scenario files (yaml_fields.hpp).
#include "yaml_fields.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "../util/utf8.hpp"

namespace armplan::yaml {
namespace {

constexpr double kPi = 3.141592653589793;

}  // namespace

/// Parses "1.5", "-2e-3", "pi", "-pi/2", "3*pi/4", "0.5*pi"; nullopt if not a number.
std::optional<double> parseNumber(const std::string& text) {
  std::string s;
  for (char c : text)
    if (c != ' ') s += c;
  if (s.empty()) return std::nullopt;
  auto plain = [](const std::string& t) -> std::optional<double> {
    if (t.empty()) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || errno == ERANGE) return std::nullopt;
    // Reject strtod's "inf"/"nan" spellings; YAML's .inf/.nan fail the check above.
    for (char c : t)
      if (std::isalpha(static_cast<unsigned char>(c)) && c != 'e' && c != 'E') return std::nullopt;
    return v;
  };
  const size_t p = s.find("pi");
  if (p == std::string::npos) return plain(s);
  double sign = 1.0;
  std::string before = s.substr(0, p), after = s.substr(p + 2);
  if (before == "-") {
    sign = -1.0;
    before.clear();
  } else if (before == "+") {
    before.clear();
  }
  double factor = 1.0;
  if (!before.empty()) {
    if (before.back() != '*') return std::nullopt;
    const auto f = plain(before.substr(0, before.size() - 1));
    if (!f) return std::nullopt;
    factor = *f;
  }
  double divisor = 1.0;
  if (!after.empty()) {
    if (after.front() != '/') return std::nullopt;
    const auto d = plain(after.substr(1));
    if (!d || *d == 0.0) return std::nullopt;
    divisor = *d;
  }
  return sign * factor * kPi / divisor;
}

double number(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a number");
  const auto v = parseNumber(n.Scalar());
  if (!v) c.fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
  if (!std::isfinite(*v)) c.fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
  return *v;
}

double positiveNumber(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const double v = number(c, n, field);
  if (v <= 0.0) c.fail(n, field, "must be > 0, got " + n.Scalar());
  return v;
}

double nonNegativeNumber(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const double v = number(c, n, field);
  if (v < 0.0) c.fail(n, field, "must be >= 0, got " + n.Scalar());
  return v;
}

long long integer(const Ctx& c, const YAML::Node& n, const std::string& field, long long lo,
                  long long hi) {
  if (!n.IsScalar()) c.fail(n, field, "expected an integer");
  const std::string& s = n.Scalar();
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    c.fail(n, field, "expected an integer, got '" + s + "'");
  if (v < lo || v > hi)
    c.fail(n, field,
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
  return v;
}

bool boolean(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected true or false");
  const std::string& s = n.Scalar();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  c.fail(n, field, "expected true or false, got '" + s + "'");
}

std::string string(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a string");
  const std::string& v = n.Scalar();
  if (!validUtf8(v)) c.fail(n, field, "is not valid UTF-8");
  for (const char ch : v)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F)
      c.fail(n, field, "contains a control character");
  if (v.size() > 1000) c.fail(n, field, "is longer than 1000 bytes");
  return v;
}

std::vector<double> numbers(const Ctx& c, const YAML::Node& n, const std::string& field,
                            std::optional<size_t> size) {
  if (!n.IsSequence()) c.fail(n, field, "expected a list of numbers");
  if (size && n.size() != *size)
    c.fail(n, field,
           "expected " + std::to_string(*size) + " numbers, got " + std::to_string(n.size()));
  std::vector<double> v;
  for (size_t i = 0; i < n.size(); ++i)
    v.push_back(number(c, n[i], field + "[" + std::to_string(i) + "]"));
  return v;
}

Eigen::Vector3d vec3(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const auto v = numbers(c, n, field, 3);
  return {v[0], v[1], v[2]};
}

/// Fixed-axis roll-pitch-yaw [rad]: R = Rz(yaw)·Ry(pitch)·Rx(roll).
Eigen::Matrix3d rpy(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// {xyz: [..], rpy: [..]} (both optional) into an isometry.
Eigen::Isometry3d pose(const Ctx& c, const MapNode& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (m.has("xyz")) T.translation() = vec3(c, m.get("xyz"), m.field("xyz"));
  if (m.has("rpy")) T.linear() = rpy(vec3(c, m.get("rpy"), m.field("rpy")));
  return T;
}

Eigen::Isometry3d poseNode(const Ctx& c, const YAML::Node& n, const std::string& field) {
  return pose(c, MapNode(c, n, field, {"xyz", "rpy"}));
}

}  // namespace armplan::yaml
