#include "core/yaml_document.h"

#include <map>

#include "core/yaml_util.h"

namespace kpmp {

YAML::Node parseSingleYamlDocument(const std::string& text, const std::string& file,
                                   std::vector<Diagnostic>& problems) {
  try {
    // A second document (after a `---` line) would be ignored silently: refuse it instead.
    std::vector<YAML::Node> docs = YAML::LoadAll(text);
    // A trailing `---` (or one followed only by comments) opens an empty document, not a second.
    while (docs.size() > 1 && (!docs.back().IsDefined() || docs.back().IsNull())) docs.pop_back();
    if (docs.size() > 1) {
      const auto at = detail::toLocation(docs[1].Mark());
      problems.push_back(
          Diagnostic{file, at.line, at.column, "",
                     "the file holds " + std::to_string(docs.size()) +
                         " YAML documents (separated by ---); kpmp reads exactly one"});
      return YAML::Node();
    }
    YAML::Node doc = docs.empty() ? YAML::Node() : docs.front();
    if (!doc.IsDefined() || doc.IsNull()) {
      problems.push_back(
          Diagnostic{file, 1, 1, "", "the file is empty; expected a mapping of keys to values"});
      return YAML::Node();
    }
    return doc;
  } catch (const YAML::Exception& e) {
    const auto at = detail::toLocation(e.mark);
    problems.push_back(Diagnostic{file, at.line, at.column, "", "YAML syntax error: " + e.msg});
    return YAML::Node();
  }
}

std::string YamlMapEntry::problem() const {
  if (!plain) return "keys must be plain names, got " + detail::describeNode(key);
  if (duplicate)
    return "duplicate key '" + name + "'" +
           (firstLine > 0 ? " (first given at line " + std::to_string(firstLine) + ")" : "");
  return {};
}

std::vector<YamlMapEntry> yamlMapEntries(const YAML::Node& map) {
  std::vector<YamlMapEntry> out;
  if (!map.IsMap()) return out;
  std::map<std::string, int> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    // Copies: the iterator's pair is a temporary, references into it would dangle.
    YamlMapEntry e;
    e.key = it->first;
    e.value = it->second;
    const auto at = detail::toLocation(e.key.Mark());
    e.line = at.line;
    e.column = at.column;
    e.plain = e.key.IsScalar();
    if (e.plain) {
      e.name = e.key.Scalar();
      auto [previous, fresh] = seen.emplace(e.name, e.line);
      if (!fresh) {
        e.duplicate = true;
        e.firstLine = previous->second;
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace kpmp
