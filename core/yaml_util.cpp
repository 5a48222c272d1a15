#include "core/yaml_util.h"

#include "core/decimal.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/input_file.h"
#include "core/yaml_document.h"

namespace kpmp::detail {

namespace fs = std::filesystem;

Location toLocation(const YAML::Mark& mark) {
  if (mark.line < 0) return {};
  return {mark.line + 1, mark.column + 1};
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < bestDistance) {
      bestDistance = d;
      best = c;
    }
  }
  // A third of the word (at least 2 edits) keeps "frction" -> "friction" and rejects "colour".
  const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
  return bestDistance <= allowed ? best : std::string();
}

std::string joinKey(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string indexKey(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

bool keyCovers(const std::string& prefix, const std::string& key) {
  if (prefix.empty()) return true;
  if (key.size() < prefix.size() || key.compare(0, prefix.size(), prefix) != 0) return false;
  if (key.size() == prefix.size()) return true;
  const char next = key[prefix.size()];
  return next == '.' || next == '[';
}

Reader::Reader(std::string file, std::string baseDir)
    : file_(std::move(file)), baseDir_(std::move(baseDir)) {}

void Reader::error(Location at, const std::string& key, const std::string& message) {
  Diagnostic d;
  d.file = file_;
  d.line = at.line;
  d.column = at.column;
  d.key = key;
  d.message = message;
  diagnostics_.push_back(std::move(d));
  brokenKeys_.push_back(key);
}

void Reader::error(const YAML::Node& at, const std::string& key, const std::string& message) {
  error(toLocation(at.Mark()), key, message);
}

void Reader::add(Diagnostic diagnostic) {
  brokenKeys_.push_back(diagnostic.key);
  diagnostics_.push_back(std::move(diagnostic));
}

void Reader::remember(const std::string& key, Location at) {
  if (at.line > 0) locations_.emplace(key, at);
}

Location Reader::locate(const std::string& key) const {
  std::string k = key;
  while (!k.empty()) {
    auto it = locations_.find(k);
    if (it != locations_.end()) return it->second;
    const auto cut = k.find_last_of(".[");
    if (cut == std::string::npos) break;
    k.resize(cut);
  }
  return {};
}

bool Reader::broken(const std::string& key) const {
  // Broken at the key or below it, or above it: under an object entry that is not a mapping,
  // every field keeps its default, and checking those only added errors of values never written.
  return std::any_of(brokenKeys_.begin(), brokenKeys_.end(),
                     [&](const std::string& b) { return keyCovers(key, b) || keyCovers(b, key); });
}

std::string Reader::resolvePath(const std::string& relativeOrAbsolute) const {
  fs::path p(relativeOrAbsolute);
  if (p.is_relative()) p = fs::path(baseDir_) / p;
  return fs::absolute(p).lexically_normal().string();
}

// --- scalars -------------------------------------------------------------------------------

// Plain scalars carry the tag "?" and quoted ones "!"; an explicit tag (!!str, !foo) says what
// the value is, and of those only the core schema's !!int and !!float make it a number.
bool mayBeNumber(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  return tag == "?" || tag.empty() || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int";
}

std::string describeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      if (node.Tag() == "!") return "the string \"" + node.Scalar() + "\"";
      if (!mayBeNumber(node)) return "'" + node.Scalar() + "' tagged " + node.Tag();
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size());
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

bool scalarNumber(const YAML::Node& node, double& out, std::string& why) {
  // A quoted scalar is a string by YAML's rules even if it looks like a number.
  if (!node.IsScalar() || !mayBeNumber(node)) {
    why = "expected a number, got " + describeNode(node);
    return false;
  }
  const std::string& text = node.Scalar();
  static const char* const kNan[] = {".nan", ".NaN", ".NAN"};
  static const char* const kInf[] = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
  static const char* const kNegInf[] = {"-.inf", "-.Inf", "-.INF"};
  double value = 0.0;
  bool parsed = false;
  for (const char* s : kNan)
    if (text == s) value = std::numeric_limits<double>::quiet_NaN(), parsed = true;
  for (const char* s : kInf)
    if (text == s) value = std::numeric_limits<double>::infinity(), parsed = true;
  for (const char* s : kNegInf)
    if (text == s) value = -std::numeric_limits<double>::infinity(), parsed = true;
  if (!parsed) {
    if (text.empty()) {
      why = "expected a number, got an empty value";
      return false;
    }
    if (const auto decimal = parseDecimal(text)) {
      value = *decimal;
    } else {
      // Tell a number out of a double's range from text that is no decimal number at all.
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      const bool read = end == text.c_str() + text.size() && text.find_first_of("xXnNiI") == std::string::npos;
      if (read && errno == ERANGE && !std::isinf(v)) {
        why = "'" + text + "' is too small for a double (it would read as " + (v == 0.0 ? "0" : "a denormal") + ")";
        return false;
      }
      if (!read || !(errno == ERANGE && std::isinf(v))) {
        why = "expected a decimal number, got '" + text + "'";
        return false;
      }
      value = v;  // overflow: reported as not finite below
    }
  }
  if (!std::isfinite(value)) {
    why = "must be a finite number, got '" + text + "'";
    return false;
  }
  out = value;
  return true;
}

bool scalarInteger(const YAML::Node& node, long long& out, std::string& why) {
  if (!node.IsScalar() || !mayBeNumber(node)) {
    why = "expected an integer, got " + describeNode(node);
    return false;
  }
  const std::string& text = node.Scalar();
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size()) {
    why = "expected an integer, got '" + text + "'";
    return false;
  }
  if (errno == ERANGE) {
    why = "integer out of range: '" + text + "'";
    return false;
  }
  out = value;
  return true;
}

// --- mappings ------------------------------------------------------------------------------

MapReader::MapReader(Reader& reader, const YAML::Node& node, std::string path,
                     std::vector<std::string> knownKeys)
    : reader_(reader), path_(std::move(path)), location_(toLocation(node.Mark())) {
  const std::string where = path_.empty() ? "the file" : "'" + path_ + "'";
  // An empty value has no useful mark of its own (yaml-cpp puts it at the next token); the
  // line of its key, recorded by the parent mapping, is where the user looks.
  if (node.IsNull() && reader_.locate(path_).line > 0) location_ = reader_.locate(path_);
  if (!node.IsMap()) {
    reader_.error(location_, path_,
                  where + " must be a mapping of keys to values, got " + describeNode(node));
    return;
  }
  ok_ = true;
  for (const YamlMapEntry& e : yamlMapEntries(node)) {
    const Location at{e.line, e.column};
    if (!e.plain) {
      reader_.error(at, path_, e.problem());
      continue;
    }
    const std::string full = joinKey(path_, e.name);
    if (std::find(knownKeys.begin(), knownKeys.end(), e.name) == knownKeys.end()) {
      std::string message = "unknown key '" + e.name + "'";
      const std::string suggestion = closestMatch(e.name, knownKeys);
      if (e.name == "<<")  // yaml-cpp reads a merge key as a plain key
        message += ": YAML merge keys are not supported; write the keys out (anchors and aliases of whole values work)";
      else if (!suggestion.empty())
        message += "; did you mean '" + suggestion + "'?";
      else {
        std::string list;
        for (const auto& known : knownKeys) list += (list.empty() ? "" : ", ") + known;
        message += "; known keys here: " + list;
      }
      reader_.error(at, full, message);
      continue;
    }
    if (e.duplicate) {
      reader_.error(at, full, e.problem());
      continue;
    }
    reader_.remember(full, at);
    entries_.push_back({e.name, e.key, e.value});
  }
}

const YAML::Node* MapReader::find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e.value;
  return nullptr;
}

Location MapReader::keyLocation(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return toLocation(e.keyNode.Mark());
  return location_;
}

const YAML::Node* MapReader::get(const std::string& key, Need need) {
  if (!ok_) return nullptr;
  const YAML::Node* node = find(key);
  if (!node && need == Need::Required)
    reader_.error(location_, keyPath(key),
                  "missing required key '" + key + "'" +
                      (path_.empty() ? std::string() : " in '" + path_ + "'"));
  return node;
}

bool MapReader::number(const std::string& key, double& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  std::string why;
  if (!scalarNumber(*node, out, why)) {
    reader_.error(keyLocation(key), keyPath(key), why);
    return false;
  }
  return true;
}

bool MapReader::integer(const std::string& key, long long& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  std::string why;
  if (!scalarInteger(*node, out, why)) {
    reader_.error(keyLocation(key), keyPath(key), why);
    return false;
  }
  return true;
}

bool MapReader::unsignedInteger(const std::string& key, std::uint64_t& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  const std::string text = node->IsScalar() ? node->Scalar() : std::string();
  errno = 0;
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (!node->IsScalar() || !mayBeNumber(*node) || text.empty() || text[0] == '-' || text[0] == '+' ||
      end != text.c_str() + text.size() || errno == ERANGE) {
    reader_.error(keyLocation(key), keyPath(key),
                  "expected a non-negative integer below 2^64, got " + describeNode(*node));
    return false;
  }
  out = value;
  return true;
}

bool MapReader::string(const std::string& key, std::string& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  if (!node->IsScalar()) {
    reader_.error(keyLocation(key), keyPath(key), "expected a string, got " + describeNode(*node));
    return false;
  }
  out = node->Scalar();
  return true;
}

bool MapReader::numbers(const std::string& key, std::vector<double>& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  if (!node->IsSequence()) {
    reader_.error(keyLocation(key), keyPath(key),
                  "expected a list of numbers, got " + describeNode(*node));
    return false;
  }
  bool good = true;
  out.clear();
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node item = (*node)[i];
    double value = 0.0;
    std::string why;
    reader_.remember(indexKey(keyPath(key), i), toLocation(item.Mark()));
    if (!scalarNumber(item, value, why)) {
      reader_.error(item, indexKey(keyPath(key), i), why);
      good = false;
    }
    out.push_back(value);
  }
  return good;
}

bool MapReader::integers(const std::string& key, std::vector<long long>& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  if (!node->IsSequence()) {
    reader_.error(keyLocation(key), keyPath(key),
                  "expected a list of integers, got " + describeNode(*node));
    return false;
  }
  bool good = true;
  out.clear();
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node item = (*node)[i];
    long long value = 0;
    std::string why;
    reader_.remember(indexKey(keyPath(key), i), toLocation(item.Mark()));
    if (!scalarInteger(item, value, why)) {
      reader_.error(item, indexKey(keyPath(key), i), why);
      good = false;
    }
    out.push_back(value);
  }
  return good;
}

bool MapReader::vec3(const std::string& key, Vec3& out, Need need) {
  std::vector<double> values;
  if (!numbers(key, values, need)) return false;
  if (values.size() != 3) {
    reader_.error(keyLocation(key), keyPath(key),
                  "expected 3 numbers [x, y, z], got " + std::to_string(values.size()));
    return false;
  }
  out = Vec3(values[0], values[1], values[2]);
  return true;
}

bool MapReader::existingFile(const std::string& key, std::string& out, Need need) {
  std::string given;
  if (!string(key, given, need)) return false;
  if (given.empty()) {
    reader_.error(keyLocation(key), keyPath(key), "empty path");
    return false;
  }
  const std::string resolved = reader_.resolvePath(given);
  const std::string problem = inputFileProblem(resolved);
  if (!problem.empty()) {
    std::string message = "'" + given + "'";
    if (given != resolved) message += " resolved to '" + resolved + "'";
    message += " " + problem;
    if (problem == "does not exist" && fs::path(given).is_relative())
      message += " (relative paths start at this file's folder)";
    reader_.error(keyLocation(key), keyPath(key), message);
    return false;
  }
  out = resolved;
  return true;
}

bool MapReader::pose(const std::string& key, Pose& out, Need need) {
  const YAML::Node* node = get(key, need);
  if (!node) return false;
  MapReader pose(reader_, *node, keyPath(key), {"xyz", "rpy"});
  if (!pose.ok()) return false;
  Vec3 xyz = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
  const bool gotXyz = pose.vec3("xyz", xyz, Need::Required);
  bool rpyGood = !pose.has("rpy") || pose.vec3("rpy", rpy, Need::Optional);
  // Angles of a few turns are a convention; 1e300 rad has no digit of the angle left in it.
  if (rpyGood && !(rpy.cwiseAbs().maxCoeff() <= kMaxAngle)) {
    reader_.error(pose.keyLocation("rpy"), pose.keyPath("rpy"),
                  "angles must be finite and at most " + std::to_string(static_cast<int>(kMaxAngle)) +
                      " rad in magnitude (a few turns; beyond, the angle is lost to rounding)");
    rpyGood = false;
  }
  if (!gotXyz || !rpyGood) return false;
  out = Pose::fromXyzRpy(xyz, rpy);
  return true;
}

YAML::Node loadDocument(Reader& reader, const std::string& path) {
  std::error_code dirEc;
  if (fs::is_directory(path, dirEc)) {
    reader.error(Location{}, "", "'" + path + "' is a directory, not a YAML file");
    return YAML::Node();
  }
  if (const std::string problem = inputFileProblem(path); !problem.empty() && problem != "does not exist") {
    reader.error(Location{}, "", "'" + path + "' " + problem);
    return YAML::Node();
  }
  std::ifstream in(path);
  if (!in) {
    std::error_code ec;
    const std::string why = fs::exists(path, ec) ? "cannot be read" : "does not exist";
    const std::string absolute = fs::absolute(path, ec).lexically_normal().string();
    reader.error(
        Location{}, "",
        "file '" + path + "'" + (absolute != path ? " (" + absolute + ")" : "") + " " + why);
    return YAML::Node();
  }
  std::stringstream text;
  text << in.rdbuf();
  std::vector<Diagnostic> problems;
  YAML::Node doc = parseSingleYamlDocument(text.str(), reader.file(), problems);
  for (auto& d : problems) reader.add(std::move(d));
  return doc;
}

}  // namespace kpmp::detail
