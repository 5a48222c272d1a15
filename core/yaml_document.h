// The YAML checks every kpmp file format shares (scene and run files, benchmark sweeps): exactly
// one document per file, and mappings whose keys are plain names given once. Public so loaders
// outside core/ (bench/sweep.cpp) refuse the same inputs with the same messages.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace kpmp {

/// Parses `text` (the contents of `file`), which must hold exactly one non-empty YAML document;
/// empty documents after the first (a trailing `---`, or one followed by comments only) are
/// ignored. A syntax error, a second document or an empty text is appended to `problems` (file,
/// line, column) and yields a null node.
YAML::Node parseSingleYamlDocument(const std::string& text, const std::string& file,
                                   std::vector<Diagnostic>& problems);

/// One entry of a YAML mapping as the loaders check it.
struct YamlMapEntry {
  YAML::Node key;
  YAML::Node value;
  int line = 0;            ///< 1-based line of the key; 0 = unknown
  int column = 0;          ///< 1-based column of the key; 0 = unknown
  bool plain = false;      ///< the key is a scalar; false for a list or mapping used as a key
  std::string name;        ///< the key's text when `plain`
  bool duplicate = false;  ///< a plain key that repeats an earlier one of this mapping
  int firstLine = 0;       ///< of a duplicate: the line of the first one (0 = unknown)
  /// Why the key cannot be used ("keys must be plain names, ...", "duplicate key ..."), or "".
  std::string problem() const;
};

/// The entries of `map` (a mapping node) in file order, each with what is wrong with its key.
std::vector<YamlMapEntry> yamlMapEntries(const YAML::Node& map);

}  // namespace kpmp
