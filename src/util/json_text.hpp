#pragma once
// Internal: JSON text of numbers and strings, shared by the run report and the benchmark report.
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <string>

namespace armplan::detail {

/// `v` as a JSON value with `precision` significant digits. JSON has no infinities, so every
/// JSON file armplan writes spells +∞ (no path, a blocked or failed edge, a forbidden zone) as
/// the string "inf", −∞ as "-inf", and NaN (a value not computed) as null.
inline std::string num(double v, int precision = 6) {
  if (std::isnan(v)) return "null";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

/// `s` as a JSON string literal (quotes, backslashes and control characters escaped).
inline std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

/// A vector of numbers (std::vector or Eigen) as a JSON array, each by num().
template <class V>
std::string jsonArray(const V& v, int precision = 9) {
  std::string s = "[";
  for (size_t i = 0; i < static_cast<size_t>(v.size()); ++i)
    s += (i ? ", " : "") + num(static_cast<double>(v[i]), precision);
  return s + "]";
}

/// Integers (ids) as a JSON array.
template <class V>
std::string jsonList(const V& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace armplan::detail
