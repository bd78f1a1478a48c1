// The command line of arm_plan: subcommands, options and their errors.
#include "cli_args.hpp"

#include <string_view>

#include "armplan/error.hpp"

namespace armplan::cli {

namespace {

long long parseInt(const std::string& flag, const std::string& v, long long lo, long long hi) {
  try {
    size_t used = 0;
    const long long x = std::stoll(v, &used);
    if (used == v.size() && x >= lo && x <= hi) return x;
  } catch (const std::exception&) {
  }
  throw UsageError(flag + " expects an integer in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], got '" + v + "'");
}

double parseFactor(const std::string& flag, const std::string& v, double hi) {
  try {
    size_t used = 0;
    const double x = std::stod(v, &used);
    if (used == v.size() && x > 0.0 && x <= hi) return x;
  } catch (const std::exception&) {
  }
  throw UsageError(flag + " expects a factor in (0, " + std::to_string(hi).substr(0, 7) +
                   "], got '" + v + "'");
}

/// An argument shown in an error message: printable ASCII kept, the rest escaped, clipped.
std::string shown(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 80)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  if (s.size() > 80) out += "...";
  return out;
}

}  // namespace

Args parseArgs(const std::vector<std::string>& v) {
  for (const std::string& s : v)
    if (s.size() > kMaxArgumentBytes)
      throw UsageError("an argument is longer than " + std::to_string(kMaxArgumentBytes) +
                       " bytes ('" + shown(s) + "')");
  Args a;
  size_t i = 0;
  if (i < v.size() &&
      (v[i] == "run" || v[i] == "check" || v[i] == "compare" || v[i] == "bench" || v[i] == "acm"))
    a.command = v[i++];
  auto value = [&](const std::string& flag) -> const std::string& {
    if (i + 1 >= v.size()) throw UsageError(flag + " needs a value");
    return v[++i];
  };
  auto path = [&](const std::string& flag) {
    const std::string& p = value(flag);
    if (p.empty() || p.find('\0') != std::string::npos)
      throw UsageError(flag + " expects a path, got '" + shown(p) + "'");
    return p;
  };
  for (; i < v.size(); ++i) {
    const std::string& s = v[i];
    if (s == "-h" || s == "--help") {
      a.help = true;
    } else if (s == "--out") {
      a.out = path(s);
    } else if (s == "--roadmap") {
      a.roadmap = path(s);
    } else if (s == "--planner") {
      const std::string& name = value(s);
      try {
        a.planner = plannerFromName(name);
      } catch (const Error&) {
        throw UsageError("--planner expects mpdstar, dstar or astar, got '" + shown(name) + "'");
      }
    } else if (s == "--threads") {
      a.threads = static_cast<int>(parseInt(s, value(s), 0, 1024));
    } else if (s == "--seed") {
      a.seed = static_cast<std::uint64_t>(parseInt(s, value(s), 0, 1ll << 62));
    } else if (s == "--budget") {
      a.budget = parseFactor(s, value(s), 1e6);
    } else if (s == "--force") {
      a.force = true;
    } else if (s == "--roadmap-json") {
      a.roadmap_json = true;
    } else if (s == "--quiet") {
      a.quiet = true;
    } else if (s == "--repetitions") {
      a.repetitions = static_cast<int>(parseInt(s, value(s), 1, 10000));
    } else if (s == "--scaling") {
      a.scaling = static_cast<int>(parseInt(s, value(s), 0, 10000000));
    } else if (s == "--quick") {
      a.quick = true;
    } else if (s == "--never") {
      a.never = true;
    } else if (s == "--google-benchmark") {
      a.google_benchmark.push_back(path(s));
    } else if (s == "--append") {
      a.appendices.push_back(path(s));
    } else if (s == "--image-dir") {
      const std::string& d = value(s);
      if (d.find('\0') != std::string::npos || d.find_first_of("()<>\"\n") != std::string::npos)
        throw UsageError("--image-dir expects a relative path prefix, got '" + shown(d) + "'");
      a.image_dir = d;
    } else if (!s.empty() && s[0] == '-') {
      throw UsageError("unknown option '" + shown(s) + "'");
    } else if (a.command.empty()) {
      throw UsageError("unknown command '" + shown(s) + "'");
    } else if (!a.file || a.command == "bench") {
      if (s.empty() || s.find('\0') != std::string::npos)
        throw UsageError("expected a scenario FILE, got '" + shown(s) + "'");
      if (a.files.size() >= 256) throw UsageError("bench takes at most 256 scenario files");
      if (!a.file) a.file = s;
      a.files.push_back(s);
    } else {
      throw UsageError("unexpected argument '" + shown(s) + "'");
    }
  }
  const bool bench = a.command == "bench";
  const bool bench_only_inputs =
      bench && (a.scaling.value_or(0) > 0 || !a.google_benchmark.empty());
  if (!a.help && !a.command.empty() && !a.file && !bench_only_inputs)
    throw UsageError(a.command + " needs a scenario FILE");
  if (!bench && (a.repetitions || a.scaling || a.quick || !a.google_benchmark.empty() ||
                 !a.appendices.empty() || a.image_dir))
    throw UsageError(
        "--repetitions, --scaling, --quick, --google-benchmark, --append and --image-dir are "
        "options of bench");
  if (bench && (a.roadmap_json || a.quiet))
    throw UsageError("bench takes no --roadmap-json or --quiet");
  if (bench && a.roadmap && a.files.size() > 1)
    throw UsageError("--roadmap names one roadmap file: give bench one scenario with it");
  if (a.command == "check" && (a.out || a.planner || a.force || a.roadmap_json))
    throw UsageError("check takes FILE, --roadmap, --seed, --threads, --budget and --quiet only");
  if (a.command == "acm" && (a.out || a.planner || a.force || a.roadmap_json || a.roadmap))
    throw UsageError("acm takes FILE, --seed and --never only");
  if (a.never && a.command != "acm") throw UsageError("--never is an option of acm");
  if (a.command == "compare" && (a.planner || a.roadmap_json || a.quiet))
    throw UsageError(
        "compare runs every planner; it takes no --planner, --roadmap-json or --quiet");
  return a;
}

}  // namespace armplan::cli
