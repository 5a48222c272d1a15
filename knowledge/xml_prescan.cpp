#include "knowledge/xml_prescan.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <string_view>
#include <utility>

#include "core/decimal.h"
#include "core/error.h"

namespace kpmp {

namespace {

struct Declaration {
  std::string value;
  int line = 0;
};

using Key = std::pair<bool, std::string>;  // (parameter entity, name)

// Hand-written scanners, not std::regex: libstdc++'s regex recurses once per character, and a
// 100 KB attribute overflowed the stack (SIGSEGV).

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool isNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || static_cast<unsigned char>(c) >= 0x80;
}
bool isNameChar(char c) { return isNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

/// Calls f(key, position, length) for every reference `&name;` or `%name;` in text[begin, end).
template <class F>
void forEachReference(const std::string& text, std::size_t begin, std::size_t end, F f) {
  for (std::size_t i = begin; i < end; ++i) {
    if (text[i] != '&' && text[i] != '%') continue;
    std::size_t j = i + 1;
    if (j >= end || !isNameStart(text[j])) continue;
    while (j < end && isNameChar(text[j])) ++j;
    if (j >= end || text[j] != ';') continue;
    f(Key{text[i] == '%', text.substr(i + 1, j - i - 1)}, i, j + 1 - i);
    i = j;
  }
}

class Expansion {
 public:
  Expansion(const std::map<Key, Declaration>& declarations, const std::string& path, const std::string& key)
      : declarations_(declarations), path_(path), key_(key) {}

  /// Characters `entity` expands to, saturating just above the limit.
  std::size_t size(const Key& entity) {
    if (auto it = sizes_.find(entity); it != sizes_.end()) {
      if (it->second == kOpen) fail(entity, "refers to itself");
      return it->second;
    }
    sizes_[entity] = kOpen;
    const Declaration& d = declarations_.at(entity);
    std::size_t total = 0;
    std::size_t literal = d.value.size();
    forEachReference(d.value, 0, d.value.size(), [&](const Key& k, std::size_t, std::size_t length) {
      if (!declarations_.count(k)) return;  // a predefined or external entity: its text stays
      literal -= length;
      total = saturated(total + size(k));
    });
    total = saturated(total + literal);
    if (total > kMaxEntityExpansion)
      fail(entity, "expands to more than " + std::to_string(kMaxEntityExpansion) +
                       " characters (an entity-expansion bomb?); kpmp refuses such files");
    sizes_[entity] = total;
    return total;
  }

 private:
  static constexpr std::size_t kOpen = static_cast<std::size_t>(-1);
  static std::size_t saturated(std::size_t n) { return n > kMaxEntityExpansion ? kMaxEntityExpansion + 1 : n; }

  [[noreturn]] void fail(const Key& entity, const std::string& what) const {
    Diagnostic d;
    d.file = path_;
    d.line = declarations_.at(entity).line;
    d.key = key_;
    d.message = std::string("the XML entity '") + (entity.first ? "%" : "") + entity.second + "' " + what;
    throw Error(d);
  }

  const std::map<Key, Declaration>& declarations_;
  const std::string& path_;
  const std::string& key_;
  std::map<Key, std::size_t> sizes_;
};

}  // namespace

namespace {
bool readText(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  text->assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return true;
}
}  // namespace

void checkEntityExpansion(const std::string& path, const std::string& key) {
  std::string text;
  if (!readText(path, &text)) return;
  const auto doctype = text.find("<!DOCTYPE");
  if (doctype == std::string::npos) return;
  // XML allows one document type declaration: the checks below read the first, and a second one's
  // entities reached the parser unchecked (its expansion was then blamed on the rules file).
  if (const auto second = text.find("<!DOCTYPE", doctype + 1); second != std::string::npos) {
    Diagnostic d;
    d.file = path;
    d.line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(second), '\n'));
    d.key = key;
    d.message = "a second <!DOCTYPE> declaration; an XML file has at most one, before its root element";
    throw Error(d);
  }
  const auto open = text.find('[', doctype);
  const auto close = text.find("]>", doctype);
  if (open == std::string::npos || close == std::string::npos || open > close) return;
  std::map<Key, Declaration> declarations;
  int line = 1;
  std::size_t counted = 0;
  for (std::size_t at = text.find("<!ENTITY", open); at != std::string::npos && at < close;
       at = text.find("<!ENTITY", at + 1)) {
    // <!ENTITY [% ] name "value"> or 'value'; external (SYSTEM / PUBLIC) ones are refused.
    std::size_t i = at + 8;
    if (i >= close || !isSpace(text[i])) continue;
    while (i < close && isSpace(text[i])) ++i;
    bool parameter = false;
    if (i < close && text[i] == '%' && i + 1 < close && isSpace(text[i + 1])) {
      parameter = true;
      ++i;
      while (i < close && isSpace(text[i])) ++i;
    }
    const std::size_t nameBegin = i;
    while (i < close && !isSpace(text[i]) && text[i] != '"' && text[i] != '\'' && text[i] != '>') ++i;
    if (i == nameBegin || i >= close || !isSpace(text[i])) continue;
    const std::string name = text.substr(nameBegin, i - nameBegin);
    while (i < close && isSpace(text[i])) ++i;
    // An external entity is a file (or device, or FIFO) the parser would read, and a parameter
    // one is read as part of the DTD: /dev/zero grew kpmp by 512 MB, a FIFO blocked it.
    if (text.compare(i, 6, "SYSTEM") == 0 || text.compare(i, 6, "PUBLIC") == 0) {
      Diagnostic d;
      d.file = path;
      d.line = line + static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                                                  text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
      d.key = key;
      d.message = std::string("the XML entity '") + (parameter ? "%" : "") + name + "' is external (" +
                  text.substr(i, 6) + "); kpmp reads only the file itself: write the entity's text in place";
      throw Error(d);
    }
    if (i >= close || (text[i] != '"' && text[i] != '\'')) continue;
    const std::size_t valueEnd = text.find(text[i], i + 1);
    if (valueEnd == std::string::npos || valueEnd > close) continue;
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                                        text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    counted = at;
    const Key k{parameter, name};
    // XML: the first declaration of an entity binds it.
    if (!declarations.count(k)) declarations[k] = Declaration{text.substr(i + 1, valueEnd - i - 1), line};
  }
  Expansion expansion(declarations, path, key);
  for (const auto& [k, d] : declarations) expansion.size(k);
  // Each entity may stay under the limit and its uses still add up: 3000 uses of a 1 MB
  // entity in a 107 KB file made 3 GB of text for the parser.
  std::size_t total = 0;
  line = 1;
  counted = 0;
  forEachReference(text, close + 2, text.size(), [&](const Key& k, std::size_t at, std::size_t) {
    if (k.first || !declarations.count(k) || total > kMaxDocumentExpansion) return;
    total += expansion.size(k);
    if (total <= kMaxDocumentExpansion) return;
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                                        text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    Diagnostic d;
    d.file = path;
    d.line = line;
    d.key = key;
    d.message = "the uses of XML entities up to here ('" + k.second + "' last) expand to more than " +
                std::to_string(kMaxDocumentExpansion) + " characters; kpmp refuses such files";
    throw Error(d);
  });
}

void checkNumericLiterals(const std::string& path, const std::string& key) {
  std::string text;
  if (!readText(path, &text)) return;
  static const char* const kTypes[] = {"double", "float", "decimal", "integer", "int", "long", "short", "byte",
                                       "nonNegativeInteger", "positiveInteger", "negativeInteger",
                                       "nonPositiveInteger", "unsignedInt", "unsignedLong", "unsignedShort",
                                       "unsignedByte"};
  int line = 1;
  std::size_t counted = 0;
  for (std::size_t lt = text.find('<'); lt != std::string::npos; lt = text.find('<', lt + 1)) {
    if (lt + 1 >= text.size() || text[lt + 1] == '/' || text[lt + 1] == '!' || text[lt + 1] == '?') continue;
    const std::size_t gt = text.find('>', lt);
    if (gt == std::string::npos) return;
    std::size_t nameEnd = lt + 1;
    while (nameEnd < gt && !isSpace(text[nameEnd]) && text[nameEnd] != '/') ++nameEnd;
    // rdf:datatype="...#type" (or ';type' after an entity), after white space.
    // Only inside this tag: a search to the end of the file per tag was quadratic.
    const std::string_view tag(text.data() + nameEnd, gt - nameEnd);
    std::size_t attr = tag.find("rdf:datatype");
    while (attr != std::string_view::npos && (attr == 0 || !isSpace(tag[attr - 1])))
      attr = tag.find("rdf:datatype", attr + 1);
    if (attr == std::string_view::npos) continue;
    attr += nameEnd;
    std::size_t i = attr + 12;
    while (i < gt && isSpace(text[i])) ++i;
    if (i >= gt || text[i] != '=') continue;
    ++i;
    while (i < gt && isSpace(text[i])) ++i;
    if (i >= gt || (text[i] != '"' && text[i] != '\'')) continue;
    const std::size_t valueEnd = text.find(text[i], i + 1);
    if (valueEnd == std::string::npos || valueEnd > gt) continue;
    const std::string datatype = text.substr(i + 1, valueEnd - i - 1);
    const std::size_t mark = datatype.find_last_of("#;");
    if (mark == std::string::npos) continue;
    const std::string type = datatype.substr(mark + 1);
    if (std::find_if(std::begin(kTypes), std::end(kTypes), [&](const char* t) { return type == t; }) == std::end(kTypes))
      continue;
    const bool empty = text[gt - 1] == '/';
    const std::size_t next = empty ? gt + 1 : text.find('<', gt + 1);
    if (next == std::string::npos) return;
    std::string lexical = empty ? std::string() : text.substr(gt + 1, next - gt - 1);
    const auto b = lexical.find_first_not_of(" \t\r\n");
    const auto e = lexical.find_last_not_of(" \t\r\n");
    lexical = b == std::string::npos ? "" : lexical.substr(b, e - b + 1);
    if (lexical.find('&') != std::string::npos) continue;
    const bool integral = type != "double" && type != "float" && type != "decimal";
    // XML Schema spells numbers with digits, a sign, a point and an exponent (parseDecimal);
    // integer types without the point and the exponent.
    const bool ok = parseDecimal(lexical).has_value() &&
                    (!integral || lexical.find_first_of(".eE") == std::string::npos);
    if (ok) continue;
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                                        text.begin() + static_cast<std::ptrdiff_t>(lt), '\n'));
    counted = lt;
    Diagnostic d;
    d.file = path;
    d.line = line;
    d.key = key;
    d.message = text.substr(lt + 1, std::min<std::size_t>(nameEnd - lt - 1, 200)) + " is \"" + lexical.substr(0, 40) +
                "\", not a finite xsd:" + type;
    throw Error(d);
  }
}

}  // namespace kpmp
