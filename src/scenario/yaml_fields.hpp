#pragma once
// Reading scenario fields from YAML: the parsing context (source, folder, file:line:col of a
// node), mappings that refuse unknown and duplicate keys, and typed field readers whose errors
// name the field. Shared by the scenario's section parsers.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "armplan/error.hpp"

namespace armplan::yaml {

/// Parsing context: the source name for messages.
struct Ctx {
  std::string src;
  std::string dir = ".";  // the scenario file's folder: files it names are relative to it

  /// `file` relative to the scenario's folder (absolute paths unchanged).
  [[nodiscard]] std::string path(const std::string& file) const {
    const std::filesystem::path p(file);
    return p.is_absolute() ? file : (std::filesystem::path(dir) / p).string();
  }

  [[nodiscard]] std::string loc(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return src;
    return src + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field,
                         const std::string& msg) const {
    throw Error(loc(n) + ": " + field + ": " + msg);
  }
};

inline std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

/// A mapping node with its field path; every key must be in `allowed`.
class MapNode {
 public:
  MapNode(const Ctx& ctx, const YAML::Node& node, std::string path,
          std::vector<std::string> allowed)
      : ctx_(ctx), node_(node), path_(std::move(path)) {
    if (!node_.IsMap()) ctx_.fail(node_, path_, "expected a mapping");
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (!it->first.IsScalar()) ctx_.fail(it->first, path_, "keys must be plain strings");
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second) ctx_.fail(it->first, field(key), "duplicate key");
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        ctx_.fail(it->first, field(key), "unknown key (expected one of: " + join(allowed) + ")");
    }
  }
  [[nodiscard]] bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  [[nodiscard]] YAML::Node get(const std::string& key) const { return node_[key]; }
  [[nodiscard]] YAML::Node required(const std::string& key) const {
    if (!has(key)) ctx_.fail(node_, field(key), "missing required field");
    return node_[key];
  }
  [[nodiscard]] std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  [[nodiscard]] const YAML::Node& node() const { return node_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
};

/// Parses "1.5", "-2e-3", "pi", "-pi/2", "3*pi/4", "0.5*pi"; nullopt if not a number.
std::optional<double> parseNumber(const std::string& text);
/// A finite number (the forms of parseNumber).
double number(const Ctx& c, const YAML::Node& n, const std::string& field);
double positiveNumber(const Ctx& c, const YAML::Node& n, const std::string& field);
double nonNegativeNumber(const Ctx& c, const YAML::Node& n, const std::string& field);
/// An integer in [lo, hi].
long long integer(const Ctx& c, const YAML::Node& n, const std::string& field, long long lo,
                  long long hi);
bool boolean(const Ctx& c, const YAML::Node& n, const std::string& field);
/// A UTF-8 string of at most 1000 bytes without control characters.
std::string string(const Ctx& c, const YAML::Node& n, const std::string& field);
/// A list of numbers, of `size` entries when given.
std::vector<double> numbers(const Ctx& c, const YAML::Node& n, const std::string& field,
                            std::optional<size_t> size = std::nullopt);
Eigen::Vector3d vec3(const Ctx& c, const YAML::Node& n, const std::string& field);
/// Fixed-axis roll-pitch-yaw [rad]: R = Rz(yaw)·Ry(pitch)·Rx(roll).
Eigen::Matrix3d rpy(const Eigen::Vector3d& a);
/// {xyz: [..], rpy: [..]} (both optional) of a mapping into an isometry.
Eigen::Isometry3d pose(const Ctx& c, const MapNode& m);
/// A mapping of just xyz and rpy into an isometry.
Eigen::Isometry3d poseNode(const Ctx& c, const YAML::Node& n, const std::string& field);

}  // namespace armplan::yaml
