// The one project exception type, with the context a user needs to fix their input.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace kpmp {

/// One problem found in an input file. line/column are 1-based; 0 means unknown.
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;      ///< dotted path of the offending key, e.g. "objects[2].mass"
  std::string message;  ///< what is wrong, including the bad value where there is one

  /// "file:line:column: key: message", the format compilers use so editors can jump to it.
  std::string format() const;
};

/// Process exit codes shared by every kpmp command.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitNotSolved = 3 };

/// Thrown for bad arguments and bad input files. Carries every problem found, not just the first.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  explicit Error(Diagnostic diagnostic);
  explicit Error(std::vector<Diagnostic> diagnostics);

  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace kpmp
