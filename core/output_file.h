// Output files: written atomically, and checked before long work so a bad path fails fast.
#pragma once

#include <string>
#include <vector>

namespace kpmp {

/// Throws Error (file = `path`, key = `what`, e.g. "--out") unless `path` can be written by
/// writeFileAtomically: its directory exists and is writable, and `path` does not exist or is a
/// regular file. The rename would replace a device or a symlink's target with a regular file,
/// and a directory cannot be replaced at all, so those are refused.
void requireWritableFile(const std::string& path, const std::string& what);

/// An input file of a command: what it is ("the run file") and its path ("" = none).
struct InputFile {
  std::string what;
  std::string path;
};

/// Throws Error (file = `path`, key = `what`) when `path` is the same file as one of `inputs`
/// (std::filesystem::equivalent: through symlinks, hard links and other spellings of the path), so
/// an output never replaces a file the command reads. A `path` that does not exist is no input.
void requireNotAnInput(const std::string& path, const std::string& what, const std::vector<InputFile>& inputs);

/// Writes `text` to `path` atomically: a temporary file in the same directory, fsync, rename.
/// A reader sees the old file or the new one, never a torn one. Checks requireWritableFile first.
void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what = "");

}  // namespace kpmp
