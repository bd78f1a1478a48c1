// The output folder of a run: manifest, never overwriting, atomic writes.
#include "armplan/scenario/output_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "armplan/error.hpp"

namespace armplan {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestHeader = "armplan output folder v1";
constexpr std::uintmax_t kMaxManifestBytes = 1 << 20;

/// A plain file name armplan declares: letters, digits, '.', '_', '-', not starting with '.'.
bool plainName(const std::string& name) {
  if (name.empty() || name.size() > 255 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(p.string() + ": cannot open for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void writeAtomically(const fs::path& target, const std::string& content) {
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".partial-" +
                                               std::to_string(static_cast<long long>(::getpid())));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(tmp.string() + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(tmp.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(target.string() + ": cannot write (" + ec.message() + ")");
  }
}

/// Refuses a `dir` that cannot be an output folder: an existing non-folder, a symlink loop,
/// a path whose nearest existing ancestor is not a folder.
void checkFolderPath(const std::string& dir) {
  if (dir.empty()) throw Error("the output folder path is empty");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(dir + ": cannot be used as the output folder (" + ec.message() + ")");
  if (fs::exists(st) && !fs::is_directory(st))
    throw Error(dir + ": exists and is not a folder; choose another output folder");
  if (fs::exists(st)) return;
  const fs::path abs = fs::absolute(fs::path(dir), ec);
  if (ec) throw Error(dir + ": cannot be used as the output folder (" + ec.message() + ")");
  for (fs::path p = abs.parent_path(); !p.empty(); p = p.parent_path()) {
    const fs::file_status ps = fs::status(p, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw Error(dir + ": cannot be used as the output folder (" + p.string() + ": " +
                  ec.message() + ")");
    if (fs::exists(ps)) {
      if (!fs::is_directory(ps)) throw Error(dir + ": " + p.string() + " is not a folder");
      return;
    }
    if (p == p.parent_path()) return;
  }
}

}  // namespace

std::string outputFolderName(const std::string& name) {
  std::string out;
  for (const char c : name) {
    if (out.size() >= 64) break;
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                    (c == '.' && !out.empty());
    out += ok ? c : '_';
  }
  return out.empty() ? "scenario" : out;
}

std::string freshOutputFolder(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  const std::string base = "armplan-" + outputFolderName(name) + "-" + stamp;
  std::string dir = base;
  std::error_code ec;
  for (int k = 2; fs::exists(fs::symlink_status(dir, ec)); ++k)
    dir = base + "-" + std::to_string(k);
  return dir;
}

std::uint64_t OutputFolder::hash(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

OutputFolder::OutputFolder(std::string dir, std::vector<std::string> files, bool force)
    : dir_(std::move(dir)), files_(std::move(files)), force_(force) {
  for (const std::string& f : files_)
    if (!plainName(f)) throw Error("'" + f + "' is not a plain output file name");
  checkFolderPath(dir_);
  std::error_code ec;
  if (!fs::exists(fs::status(dir_, ec))) return;
  manifest_ = readManifest();
  for (const std::string& f : files_) {
    const fs::path p = fs::path(dir_) / f;
    if (!fs::exists(fs::symlink_status(p, ec))) continue;
    if (!force_) throw Error(p.string() + ": exists; not overwriting it (use --force)");
    if (!ownedUnchanged(f))
      throw Error(p.string() +
                  ": was not written by arm_plan, or was changed since; not replacing it, even "
                  "with --force");
  }
}

std::vector<OutputFolder::Entry> OutputFolder::readManifest() const {
  std::vector<Entry> entries;
  const fs::path p = fs::path(dir_) / kOutputManifest;
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (!fs::is_regular_file(st)) return entries;  // none, or not one armplan wrote
  const std::uintmax_t size = fs::file_size(p, ec);
  if (ec || size > kMaxManifestBytes) return entries;
  std::istringstream in(readAll(p));
  std::string line;
  if (!std::getline(in, line) || line != kManifestHeader) return entries;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    Entry e;
    std::string hash_hex;
    if (!(ls >> hash_hex >> e.size >> e.name) || !plainName(e.name) || hash_hex.size() != 16)
      return {};  // a damaged manifest owns nothing
    try {
      size_t used = 0;
      e.hash = std::stoull(hash_hex, &used, 16);
      if (used != hash_hex.size()) return {};
    } catch (const std::exception&) {
      return {};
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

void OutputFolder::writeManifest() const {
  std::ostringstream os;
  os << kManifestHeader << "\n";
  for (const Entry& e : manifest_) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(e.hash));
    os << hex << " " << e.size << " " << e.name << "\n";
  }
  writeAtomically(fs::path(dir_) / kOutputManifest, os.str());
}

bool OutputFolder::ownedUnchanged(const std::string& name) const {
  const auto it = std::find_if(manifest_.begin(), manifest_.end(),
                               [&](const Entry& e) { return e.name == name; });
  if (it == manifest_.end()) return false;
  const fs::path p = fs::path(dir_) / name;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(p, ec))) return false;  // armplan writes files
  const std::uintmax_t size = fs::file_size(p, ec);
  if (ec || size != it->size) return false;
  return hash(readAll(p)) == it->hash;
}

void OutputFolder::open() {
  if (opened_) throw Error("OutputFolder::open: already open");
  opened_ = true;
  std::error_code ec;
  if (!fs::exists(fs::status(dir_, ec))) return;  // created by the first write
  manifest_ = readManifest();
  if (!force_) return;
  std::vector<Entry> kept;
  for (const Entry& e : manifest_) {
    const fs::path p = fs::path(dir_) / e.name;
    if (ownedUnchanged(e.name)) {
      fs::remove(p, ec);
      if (ec) throw Error(p.string() + ": cannot remove (" + ec.message() + ")");
    } else if (fs::exists(fs::symlink_status(p, ec))) {
      kept.push_back(e);  // changed since: stays listed with its old hash, so never replaced
    }
  }
  manifest_ = std::move(kept);
  writeManifest();
}

std::string OutputFolder::write(const std::string& name, const std::string& content) {
  if (!opened_) throw Error("OutputFolder::write: open() first");
  if (std::find(files_.begin(), files_.end(), name) == files_.end())
    throw Error("OutputFolder::write: '" + name + "' was not declared");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw Error(dir_ + ": cannot create the output folder (" + ec.message() + ")");
  if (!fs::is_directory(fs::status(dir_, ec)))
    throw Error(dir_ + ": exists and is not a folder; choose another output folder");
  const fs::path p = fs::path(dir_) / name;
  if (fs::exists(fs::symlink_status(p, ec)) && !(force_ && ownedUnchanged(name)))
    throw Error(p.string() + ": appeared while the run was working; not overwriting it");
  writeAtomically(p, content);
  std::erase_if(manifest_, [&](const Entry& e) { return e.name == name; });
  manifest_.push_back(Entry{name, content.size(), hash(content)});
  writeManifest();
  return p.string();
}

}  // namespace armplan
