#include "core/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace kpmp {
namespace fs = std::filesystem;

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& what, const std::string& message) {
  throw Error(Diagnostic{path, 0, 0, what, message});
}

void writeAll(int fd, const std::string& data, const std::string& path, const std::string& what) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, what, std::string("write failed: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

// The temporary file a write of `path` goes through: hidden, in the same directory (so the
// rename is atomic), named by the process.
fs::path temporaryPath(const std::string& path) {
  const fs::path target(path);
  return target.parent_path() / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
}
}  // namespace

void requireWritableFile(const std::string& path, const std::string& what) {
  if (path.empty()) fail(path, what, "no output path given");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail(path, what, "is a directory; give a file path");
    if (!S_ISREG(st.st_mode)) fail(path, what, "exists and is not a regular file (device, pipe or link); refusing to replace it");
  }
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    fail(path, what,
         fs::exists(dir, ec) ? "'" + dir.string() + "' is not a directory" : "directory '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    fail(path, what, "directory '" + dir.string() + "' is not writable: " + std::strerror(errno));
  // access() says yes to root on /proc and /sys, and does not see a name too long for the file
  // system: create (and remove) the temporary file writeFileAtomically will use, so a command
  // finds out before hours of planning, not after.
  const fs::path probe = temporaryPath(path);
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return;  // another writer of this process's temporary: the directory takes files
    fail(path, what, std::string("cannot create a file in '") + dir.string() + "': " + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void requireNotAnInput(const std::string& path, const std::string& what, const std::vector<InputFile>& inputs) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return;
  for (const InputFile& input : inputs) {
    if (input.path.empty()) continue;
    std::error_code sameEc;
    if (fs::equivalent(path, input.path, sameEc))
      fail(path, what,
           "is " + input.what + " (" + input.path + "), an input of this command; writing here would replace it");
  }
}

void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what) {
  requireWritableFile(path, what);
  const fs::path target(path);
  const fs::path tmp = temporaryPath(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    fail(path, what, std::string("cannot create its temporary file '") + tmp.string() + "': " + std::strerror(errno));
  try {
    writeAll(fd, text, path, what);
    if (::fsync(fd) != 0) fail(path, what, std::string("fsync failed: ") + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    fail(path, what, std::string("cannot rename into place: ") + std::strerror(e));
  }
}

}  // namespace kpmp
