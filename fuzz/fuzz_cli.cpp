// libFuzzer harness for the arm_plan command line: the input is split at NUL bytes into
// arguments. Any argument list must either parse into Args that satisfy the documented ranges
// or raise cli::UsageError; the output-folder name derived from any text must be one safe path
// component; the output-folder check of a parsed --out must either accept or raise
// armplan::Error, touching nothing. A crash, a sanitizer report, a broken invariant or any other
// exception is a bug. Build with scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "armplan/error.hpp"
#include "armplan/scenario/output_folder.hpp"
#include "cli_args.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void checkFolderName(const std::string& text) {
  const std::string n = armplan::outputFolderName(text);
  require(!n.empty() && n.size() <= 64 && n[0] != '.');
  for (const char c : n)
    require((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
            c == '.' || c == '_' || c == '-');
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16 * 1024) return 0;
  std::vector<std::string> args(1);
  for (std::size_t k = 0; k < size && args.size() <= 64; ++k) {
    if (data[k] == 0)
      args.emplace_back();
    else
      args.back() += static_cast<char>(data[k]);
  }
  for (const std::string& s : args) checkFolderName(s);
  armplan::cli::Args a;
  try {
    a = armplan::cli::parseArgs(args);
  } catch (const armplan::cli::UsageError&) {
    return 0;
  }
  require(a.command.empty() || a.command == "run" || a.command == "check" ||
          a.command == "compare" || a.command == "bench" || a.command == "acm");
  require(a.help || a.command.empty() || (a.file && !a.file->empty()) ||
          (a.command == "bench" && (a.scaling.value_or(0) > 0 || !a.google_benchmark.empty())));
  require(a.command == "bench" || a.files.size() <= 1);
  require(a.files.size() <= 256 && (a.files.empty() || (a.file && *a.file == a.files.front())));
  require(!a.repetitions || (*a.repetitions >= 1 && *a.repetitions <= 10000));
  require(!a.scaling || (*a.scaling >= 0 && *a.scaling <= 10000000));
  require(a.budget > 0.0 && a.budget <= 1e6);
  require(!a.threads || (*a.threads >= 0 && *a.threads <= 1024));
  require(!a.out || !a.out->empty());
  if (a.out) {
    try {
      const armplan::OutputFolder folder(*a.out, {"summary.json", "path.csv"}, a.force);
      (void)folder;
    } catch (const armplan::Error&) {
    }
  }
  return 0;
}
