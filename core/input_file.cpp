#include "core/input_file.h"

#include <filesystem>
#include <string>

namespace kpmp {

std::string inputFileProblem(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks
  if (ec == std::errc::too_many_symbolic_link_levels) return "is a loop of symbolic links";
  if (ec || !fs::exists(st)) {
    std::error_code lec;
    if (fs::is_symlink(fs::symlink_status(path, lec))) return "is a symbolic link to a file that does not exist";
    return "does not exist";
  }
  if (fs::is_directory(st)) return "is a directory, not a file";
  if (!fs::is_regular_file(st)) return "is not a regular file (a pipe or a device?)";
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxInputFileBytes) return "is larger than 256 MB";
  return "";
}

}  // namespace kpmp
