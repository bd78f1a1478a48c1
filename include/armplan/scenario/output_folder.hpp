#pragma once
/// \file
/// The folder a run writes its outputs into, and the rule for replacing files in it.
///
/// armplan records every file it writes in a manifest, `.armplan-outputs`, in the folder (name,
/// size and a 64-bit FNV-1a hash). An existing output is replaced only with `force`, and only
/// if the manifest lists it with its current size and hash: a file that armplan did not write,
/// or that was changed since, is never overwritten. Files are written to a temporary name and
/// renamed, so a reader never sees half a file.
/// Thread safety: one OutputFolder per folder; it is not safe to share one between threads.

#include <cstdint>
#include <string>
#include <vector>

#include "armplan/config.hpp"

namespace armplan {

/// The scenario name as one safe path component: letters, digits, '.', '_' and '-' kept (no
/// leading '.'), everything else '_', at most 64 bytes; "scenario" if nothing is left.
[[nodiscard]] ARMPLAN_API std::string outputFolderName(const std::string& name);

/// A folder path `armplan-<name>-<yyyymmdd-hhmmss>[-k]` relative to the working directory that
/// does not exist yet.
[[nodiscard]] ARMPLAN_API std::string freshOutputFolder(const std::string& name);

/// Manifest file name inside an output folder.
inline constexpr const char* kOutputManifest = ".armplan-outputs";

/// An output folder and the files a run will write into it.
class ARMPLAN_API OutputFolder {
 public:
  /// Checks, without touching anything, that `dir` can be the output folder (an existing
  /// folder, or a path whose nearest existing ancestor is a folder; not a file, not a symlink
  /// loop) and that each of `files` (plain file names) may be written: it does not exist, or
  /// `force` is set and the manifest lists it unchanged. Throws Error naming the path otherwise.
  OutputFolder(std::string dir, std::vector<std::string> files, bool force);

  /// With `force`, removes the outputs of an earlier run that the manifest lists (unchanged),
  /// so the folder never mixes two runs and a run that fails leaves no earlier summary behind.
  /// Called once, before the run's work. The folder itself is created by the first write.
  void open();

  /// Writes one of the declared files (temporary name, then rename), creating the folder if
  /// needed, and records it in the manifest. Returns its path. Throws Error if `name` was not
  /// declared or the write fails.
  std::string write(const std::string& name, const std::string& content);

  [[nodiscard]] const std::string& dir() const { return dir_; }
  [[nodiscard]] const std::vector<std::string>& files() const { return files_; }

  /// FNV-1a 64-bit hash of `bytes` (the manifest's content check).
  [[nodiscard]] static std::uint64_t hash(const std::string& bytes);

 private:
  struct Entry {
    std::string name;
    std::uint64_t size = 0, hash = 0;
  };
  [[nodiscard]] std::vector<Entry> readManifest() const;
  void writeManifest() const;
  [[nodiscard]] bool ownedUnchanged(const std::string& name) const;

  std::string dir_;
  std::vector<std::string> files_;
  bool force_ = false, opened_ = false;
  std::vector<Entry> manifest_;
};

}  // namespace armplan
