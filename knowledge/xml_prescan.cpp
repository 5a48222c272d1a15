#include "knowledge/xml_prescan.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <utility>

#include "core/error.h"

namespace kpmp {

namespace {

struct Declaration {
  std::string value;
  int line = 0;
};

using Key = std::pair<bool, std::string>;  // (parameter entity, name)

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
    static const std::regex ref(R"re(([&%])([A-Za-z_:][-A-Za-z0-9._:]*);)re");
    std::size_t total = 0;
    std::size_t literal = d.value.size();
    for (std::sregex_iterator m(d.value.begin(), d.value.end(), ref), end; m != end; ++m) {
      const Key k{(*m)[1] == "%", (*m)[2]};
      if (!declarations_.count(k)) continue;  // a predefined or external entity: its text stays
      literal -= static_cast<std::size_t>(m->length());
      total = saturated(total + size(k));
    }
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
  const auto open = text.find('[', doctype);
  const auto close = text.find("]>", doctype);
  if (open == std::string::npos || close == std::string::npos || open > close) return;
  static const std::regex decl(R"re(<!ENTITY\s+(%\s+)?([^\s"'>]+)\s+("([^"]*)"|'([^']*)'))re");
  std::map<Key, Declaration> declarations;
  const auto first = text.begin() + static_cast<std::ptrdiff_t>(open);
  const auto last = text.begin() + static_cast<std::ptrdiff_t>(close);
  int line = 1;
  auto counted = text.begin();
  for (std::sregex_iterator m(first, last, decl), end; m != end; ++m) {
    const auto at = text.begin() + (first - text.begin()) + m->position();
    line += static_cast<int>(std::count(counted, at, '\n'));
    counted = at;
    const Key k{(*m)[1].matched, (*m)[2]};
    // XML: the first declaration of an entity binds it.
    if (declarations.count(k)) continue;
    declarations[k] = Declaration{(*m)[4].matched ? (*m)[4].str() : (*m)[5].str(), line};
  }
  Expansion expansion(declarations, path, key);
  for (const auto& [k, d] : declarations) expansion.size(k);
}

void checkNumericLiterals(const std::string& path, const std::string& key) {
  std::string text;
  if (!readText(path, &text)) return;
  static const std::regex typed(R"re(<([^\s>/!?]+)[^>]*?\srdf:datatype\s*=\s*["'][^"']*[#;](double|float|decimal|integer|int|long|short|byte|nonNegativeInteger|positiveInteger|negativeInteger|nonPositiveInteger|unsignedInt|unsignedLong|unsignedShort|unsignedByte)["'][^>]*>([^<]*)<)re");
  int line = 1;
  auto counted = text.cbegin();
  for (std::sregex_iterator m(text.cbegin(), text.cend(), typed), end; m != end; ++m) {
    std::string lexical = (*m)[3];
    const auto b = lexical.find_first_not_of(" \t\r\n");
    const auto e = lexical.find_last_not_of(" \t\r\n");
    lexical = b == std::string::npos ? "" : lexical.substr(b, e - b + 1);
    if (lexical.find('&') != std::string::npos) continue;
    const bool integral = (*m)[2] != "double" && (*m)[2] != "float" && (*m)[2] != "decimal";
    // XML Schema spells numbers with digits, a sign, a point and an exponent: anything strtod
    // reads beyond that (nan, inf, hex) is not one.
    bool ok = !lexical.empty() &&
              lexical.find_first_not_of(integral ? "+-0123456789" : "+-0123456789.eE") == std::string::npos;
    if (ok) {
      errno = 0;
      char* stop = nullptr;
      const double v = std::strtod(lexical.c_str(), &stop);
      ok = stop == lexical.c_str() + lexical.size() && std::isfinite(v) && errno != ERANGE;
    }
    if (ok) continue;
    const auto at = text.cbegin() + m->position();
    line += static_cast<int>(std::count(counted, at, '\n'));
    counted = at;
    Diagnostic d;
    d.file = path;
    d.line = line;
    d.key = key;
    d.message = (*m)[1].str() + " is \"" + lexical.substr(0, 40) + "\", not a finite xsd:" + (*m)[2].str();
    throw Error(d);
  }
}

}  // namespace kpmp
