// Input files: what makes a path unreadable as one, checked before reading it. A FIFO would block
// the read, a device like /dev/zero never ends it, so only regular files (or symlinks to them)
// are inputs.
#pragma once

#include <cstdint>
#include <string>

namespace kpmp {

/// Inputs larger than this are refused: no scene, run, sweep, URDF or plan file comes near it,
/// and reading one whole into memory must stay cheap.
constexpr std::uintmax_t kMaxInputFileBytes = 256u * 1024u * 1024u;

/// Why `path` cannot be read as an input file, as the end of a sentence about it ("does not
/// exist", "is a directory, not a file", "is not a regular file (a pipe or a device?)", "is
/// larger than 256 MB"); empty when it can be read.
std::string inputFileProblem(const std::string& path);

/// Why a name read from an input file (an object's, a link's, a joint's) cannot be used, or empty:
/// a name is printed, written into plan files and CSVs and made an IRI, so a NUL would cut it
/// short, a newline split a report line, an escape sequence recolour the terminal. Returns "holds
/// the control character U+001B (at byte 5); names are printable text" for C0, DEL and C1 codes.
std::string controlCharacterProblem(const std::string& name);

}  // namespace kpmp
