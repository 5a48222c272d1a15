// Private helpers of the scene and run loaders (not installed, not used above core/): read a YAML
// document key by key, collecting every problem as a Diagnostic with file, line, column and the
// dotted key path instead of stopping at the first one. The one-document and key checks they
// share with the sweep loader are in core/yaml_document.h.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace kpmp::detail {

/// 1-based line and column of a key or value; 0 = unknown.
struct Location {
  int line = 0;
  int column = 0;
};

Location toLocation(const YAML::Mark& mark);

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t editDistance(const std::string& a, const std::string& b);
/// The candidate closest to `word` if it is close enough to be a plausible typo, else "".
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

/// Builds "objects[2].mass" style paths.
std::string joinKey(const std::string& parent, const std::string& key);
std::string indexKey(const std::string& parent, std::size_t index);

/// True when `key` is `prefix` itself or lies below it ("objects[2]" covers "objects[2].mass"
/// but not "objects[21]").
bool keyCovers(const std::string& prefix, const std::string& key);

/// State shared by everything that reads one file: the diagnostics found so far, where every
/// key was seen (so later semantic checks can point at a line), and which keys failed to parse
/// (so the semantic checks do not report follow-on errors about defaulted values).
class Reader {
 public:
  /// `file` is how diagnostics name the file; `baseDir` is where relative paths start.
  Reader(std::string file, std::string baseDir);

  const std::string& file() const { return file_; }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::vector<Diagnostic> takeDiagnostics() { return std::move(diagnostics_); }
  bool hasErrors() const { return !diagnostics_.empty(); }

  void error(Location at, const std::string& key, const std::string& message);
  void error(const YAML::Node& at, const std::string& key, const std::string& message);
  /// Appends a diagnostic from elsewhere (e.g. a nested file) unchanged.
  void add(Diagnostic diagnostic);

  void remember(const std::string& key, Location at);
  /// Location of the key or, failing that, of its nearest recorded ancestor.
  Location locate(const std::string& key) const;
  /// True when a parse error was reported at `key`, anywhere below it, or above it.
  bool broken(const std::string& key) const;

  /// Absolute, lexically normalised path of `relativeOrAbsolute` taken from this file's folder.
  std::string resolvePath(const std::string& relativeOrAbsolute) const;

 private:
  std::string file_;
  std::string baseDir_;
  std::vector<Diagnostic> diagnostics_;
  std::vector<std::string> brokenKeys_;
  std::map<std::string, Location> locations_;
};

enum class Need { Required, Optional };

/// One YAML mapping checked against the keys it may contain. Construction reports a node that
/// is not a mapping, unknown keys (with the closest known key as a suggestion) and duplicated
/// keys. Every getter returns true only when the key is present and its value valid; a missing
/// required key, a wrong type or a non-finite number is reported and yields false.
class MapReader {
 public:
  MapReader(Reader& reader, const YAML::Node& node, std::string path,
            std::vector<std::string> knownKeys);

  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  std::string keyPath(const std::string& key) const { return joinKey(path_, key); }
  Location location() const { return location_; }
  Reader& reader() { return reader_; }

  bool has(const std::string& key) const { return find(key) != nullptr; }
  /// rad: the largest |roll|, |pitch|, |yaw| pose() accepts.
  static constexpr double kMaxAngle = 100.0;
  /// The value node of `key`, or nullptr.
  const YAML::Node* find(const std::string& key) const;
  /// Location of the key itself (its line), or of the mapping if absent.
  Location keyLocation(const std::string& key) const;
  /// Reports "missing required key" for a required absent key; returns the node or nullptr.
  const YAML::Node* get(const std::string& key, Need need);

  bool number(const std::string& key, double& out, Need need);
  bool integer(const std::string& key, long long& out, Need need);
  bool unsignedInteger(const std::string& key, std::uint64_t& out, Need need);
  bool string(const std::string& key, std::string& out, Need need);
  /// A sequence of exactly 3 finite numbers.
  bool vec3(const std::string& key, Vec3& out, Need need);
  /// A sequence of finite numbers of any length.
  bool numbers(const std::string& key, std::vector<double>& out, Need need);
  /// A sequence of integers of any length.
  bool integers(const std::string& key, std::vector<long long>& out, Need need);
  /// A string naming a file, resolved from the file's folder; reports a path that does not exist
  /// with how it was resolved. `out` is the absolute path.
  bool existingFile(const std::string& key, std::string& out, Need need);
  /// {xyz: [x, y, z], rpy: [r, p, y]} with rpy optional (rad).
  bool pose(const std::string& key, Pose& out, Need need);

 private:
  struct Entry {
    std::string key;
    YAML::Node keyNode;
    YAML::Node value;
  };
  Reader& reader_;
  std::string path_;
  Location location_;
  bool ok_ = false;
  std::vector<Entry> entries_;
};

/// Scalar conversions that explain what was wrong; `why` is set on failure.
bool scalarNumber(const YAML::Node& node, double& out, std::string& why);
bool scalarInteger(const YAML::Node& node, long long& out, std::string& why);
std::string describeNode(const YAML::Node& node);

/// Parses a whole file; a syntax error or unreadable file is reported and yields a null node.
YAML::Node loadDocument(Reader& reader, const std::string& path);

}  // namespace kpmp::detail
