#include "core/yaml_document.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>

#include "core/yaml_util.h"

namespace kpmp {
namespace {

/// Where `text` first holds a character YAML 1.2 (sec. 5.1) does not allow in a stream: invalid
/// UTF-8, a C0 control other than tab, LF and CR, DEL, a C1 control other than NEL, U+FFFE or
/// U+FFFF. yaml-cpp keeps such bytes inside scalars, so a NUL would cut an object's name short in
/// every C string and an invalid byte would reach the plan file's JSON. Empty when there is none.
std::optional<Diagnostic> unprintableCharacter(const std::string& text, const std::string& file) {
  int line = 1;
  int column = 1;
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  auto fail = [&](const std::string& what) {
    return Diagnostic{file, line, column, "", what + " is not allowed in a YAML file"};
  };
  auto hex = [](unsigned value) {
    char buffer[16];
    std::snprintf(buffer, sizeof buffer, "U+%04X", value);
    return std::string(buffer);
  };
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = bytes[i];
    unsigned code = c;
    std::size_t length = 1;
    if (c >= 0x80) {
      // Lead byte: its length, and the smallest code point that length may encode (no overlongs).
      unsigned minimum = 0;
      if ((c & 0xE0) == 0xC0) { length = 2; code = c & 0x1F; minimum = 0x80; }
      else if ((c & 0xF0) == 0xE0) { length = 3; code = c & 0x0F; minimum = 0x800; }
      else if ((c & 0xF8) == 0xF0) { length = 4; code = c & 0x07; minimum = 0x10000; }
      else {
        char byte[8];
        std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned>(c));
        return fail(std::string("the byte ") + byte + " (not UTF-8)");
      }
      if (i + length > n) return fail("a UTF-8 sequence cut short by the end of the file");
      for (std::size_t k = 1; k < length; ++k) {
        if ((bytes[i + k] & 0xC0) != 0x80) return fail("an invalid UTF-8 sequence");
        code = (code << 6) | (bytes[i + k] & 0x3F);
      }
      if (code < minimum || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
        return fail("an invalid UTF-8 sequence");
    }
    const bool printable = code == '\t' || code == '\n' || code == '\r' || (code >= 0x20 && code < 0x7F) ||
                           code == 0x85 || (code >= 0xA0 && code != 0xFFFE && code != 0xFFFF);
    if (!printable) return fail("the control character " + hex(code));
    if (code == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
  return std::nullopt;
}

/// YAML allows a key without a `?` indicator only up to 1024 characters; yaml-cpp then reports
/// "illegal map value" or an unclosed flow map, which does not point at the key. Names the
/// cause when line `line` of `text` holds such a key.
std::string overlongKeyHint(const std::string& text, int line) {
  std::size_t begin = 0;
  for (int l = 1; l < line && begin != std::string::npos; ++l) {
    begin = text.find('\n', begin);
    if (begin != std::string::npos) ++begin;
  }
  if (begin == std::string::npos) return {};
  const std::size_t end = std::min(text.find('\n', begin), text.size());
  std::size_t keyStart = begin;
  for (std::size_t i = begin; i < end; ++i) {
    const char c = text[i];
    if (c == '{' || c == ',' || c == '[' || (c == '-' && i + 1 < end && text[i + 1] == ' ')) {
      keyStart = i + 1;
    } else if (c == ':' && (i + 1 == end || text[i + 1] == ' ' || text[i + 1] == '\t' || text[i + 1] == '\r')) {
      std::size_t a = keyStart, b = i;
      while (a < b && (text[a] == ' ' || text[a] == '\t')) ++a;
      if (b - a > 1024)
        return " (a key of " + std::to_string(b - a) + " characters; YAML allows at most 1024 in a plain key)";
      keyStart = i + 1;
    }
  }
  return {};
}

// yaml-cpp reports a tab in indentation as "illegal map value" or "end of map not found": name
// the tab, at the first line up to the error's that indents with one.
std::string tabIndentHint(const std::string& text, int errorLine) {
  int line = 1;
  for (std::size_t start = 0; start < text.size() && line <= errorLine + 1; ++line) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::size_t i = start;
    while (i < end && (text[i] == ' ' || text[i] == '\t')) ++i;
    const bool content = i < end && text[i] != '#' && text[i] != '\r';
    if (content && text.find('\t', start) < i)
      return " (line " + std::to_string(line) + " indents with a tab; YAML indents with spaces only)";
    start = end + 1;
  }
  return {};
}

}  // namespace

YAML::Node parseSingleYamlDocument(const std::string& text, const std::string& file,
                                   std::vector<Diagnostic>& problems) {
  if (auto bad = unprintableCharacter(text, file)) {
    problems.push_back(std::move(*bad));
    return YAML::Node();
  }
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
    problems.push_back(Diagnostic{file, at.line, at.column, "", "YAML syntax error: " + e.msg + overlongKeyHint(text, at.line) + tabIndentHint(text, at.line)});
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
