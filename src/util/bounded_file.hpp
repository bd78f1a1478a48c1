#pragma once
// Internal: reading a whole input file (URDF, SRDF) with a size cap, refused with an error that
// names the file.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "armplan/error.hpp"

namespace armplan::detail {

/// The contents of the regular file `path`. Throws armplan::Error naming the path and `kind`
/// (e.g. "URDF") if it is not a regular file, is larger than `max_bytes` or cannot be read.
inline std::string readBoundedFile(const std::string& path, const std::string& kind,
                                   unsigned long long max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path + ": cannot open the " + kind + " file (not a regular file)");
  if (std::filesystem::file_size(path, ec) > max_bytes)
    throw Error(path + ": " + kind + " file larger than " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the " + kind + " file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace armplan::detail
