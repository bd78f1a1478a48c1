#pragma once
// The arm_plan command line: its arguments parsed into a plain struct. Kept apart from main()
// so the parser can be fuzzed: it throws UsageError for every bad command line, never exits.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "armplan/scenario/scenario.hpp"

namespace armplan::cli {

/// A command line that is not valid (exit 2 with the message and a pointer to --help).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Args {
  std::string command;  ///< "", "run", "check", "compare" or "bench"
  std::optional<std::string> file, out, roadmap;
  std::vector<std::string> files;  ///< bench: every scenario FILE (file is the first)
  // bench only.
  std::optional<int> repetitions;  ///< --repetitions: timing samples per planner
  std::optional<int> scaling;      ///< --scaling: largest generated graph [nodes], 0 = none
  bool quick = false;              ///< --quick
  std::vector<std::string> google_benchmark;  ///< --google-benchmark FILE.json (repeatable)
  std::vector<std::string> appendices;        ///< --append FILE.md (repeatable)
  std::optional<std::string> image_dir;       ///< --image-dir: plots' path prefix in report.md
  std::optional<PlannerKind> planner;
  std::optional<int> threads;
  std::optional<std::uint64_t> seed;
  bool force = false, roadmap_json = false, quiet = false, help = false;
  bool never = false;   ///< acm --never: also the pairs that never touch
  double budget = 1.0;  ///< --budget: scales every work limit, in (0, 1e6]
};

/// Longest accepted argument [bytes]: paths and values are short; anything longer is refused.
inline constexpr std::size_t kMaxArgumentBytes = 4096;

/// Parses argv[1..] (without the program name). A command that needs a FILE and has none is
/// an error unless --help is given.
[[nodiscard]] Args parseArgs(const std::vector<std::string>& args);

}  // namespace armplan::cli
