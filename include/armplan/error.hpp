#pragma once
/// \file
/// The one exception type armplan throws for misuse and bad input.
/// Thread safety: armplan::Error is an immutable value.

#include <stdexcept>
#include <string>

#include "armplan/config.hpp"

namespace armplan {

/// Thrown for invalid models, invalid arguments and bad input files. Expected outcomes (no path,
/// a failed edge) are reported through `[[nodiscard]]` result structs instead.
class ARMPLAN_API Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace armplan
