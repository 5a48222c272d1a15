#include "bench/sweep.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "bench/ompl_log.h"
#include "core/input_file.h"
#include "core/run_config.h"
#include "core/yaml_document.h"
#include "core/yaml_util.h"

namespace kpmp::bench {

namespace fs = std::filesystem;

const std::vector<std::string>& knownPlanners() {
  static const std::vector<std::string> planners = {"krrt", "rrt", "kpiece", "sst", "est", "pdst"};
  return planners;
}

std::string formatNumber(double value) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

double RunSpec::parameter(const std::string& name, double fallback) const {
  for (const auto& [n, v] : parameters)
    if (n == name) return v;
  return fallback;
}

namespace {

// Collects every problem of one file before throwing, like the scene loader.
class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  void error(const YAML::Node& node, const std::string& key, const std::string& message) {
    Diagnostic d;
    d.file = file_;
    if (node.IsDefined() && node.Mark().line >= 0) {
      d.line = node.Mark().line + 1;
      d.column = node.Mark().column + 1;
    }
    d.key = key;
    d.message = message;
    diags_.push_back(std::move(d));
  }
  void errorAt(int line, int column, const std::string& key, const std::string& message) {
    diags_.push_back(Diagnostic{file_, line, column, key, message});
  }
  bool failed() const { return !diags_.empty(); }
  std::vector<Diagnostic>& diagnostics() { return diags_; }

  // The entries of `map` whose keys are usable: a list or mapping used as a key and a repeated
  // key are reported (as in scene and run files) and left out.
  std::vector<YamlMapEntry> entries(const YAML::Node& map, const std::string& prefix) {
    std::vector<YamlMapEntry> out;
    for (auto& e : yamlMapEntries(map)) {
      if (!e.plain || e.duplicate) {
        errorAt(e.line, e.column, e.plain ? join(prefix, e.name) : prefix, e.problem());
        continue;
      }
      out.push_back(std::move(e));
    }
    return out;
  }

  // Flags keys outside `allowed`, repeated keys and keys that are not plain names.
  void checkKeys(const YAML::Node& map, const std::string& prefix,
                 const std::set<std::string>& allowed) {
    for (const auto& e : entries(map, prefix)) {
      if (!allowed.count(e.name)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        error(e.key, join(prefix, e.name), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  // The scene and run files' reading: a quoted "0.3" is a string, .nan and 1e999 are refused.
  bool number(const YAML::Node& node, const std::string& key, double& out) {
    std::string why;
    if (!detail::scalarNumber(node, out, why)) {
      error(node, key, why);
      return false;
    }
    return true;
  }

  bool integer(const YAML::Node& node, const std::string& key, long long minValue, long long& out,
               long long maxValue = 9000000000000000LL) {
    double v = 0;
    if (!number(node, key, v)) return false;
    if (v != std::floor(v) || v < static_cast<double>(minValue)) {
      error(node, key,
            "expected a whole number >= " + std::to_string(minValue) + ", got '" + node.Scalar() +
                "'");
      return false;
    }
    if (v > static_cast<double>(maxValue)) {
      error(node, key,
            "must be at most " + std::to_string(maxValue) + ", got '" + node.Scalar() + "'");
      return false;
    }
    out = static_cast<long long>(v);
    return true;
  }

  // A sweep or experiment name: it starts every run id (a CSV field, one line per run), every
  // OMPL experiment name (which OMPL's log reader ends at a blank) and every log file name.
  bool name(const YAML::Node& node, const std::string& key, std::string& out) {
    if (!string(node, key, out)) return false;
    for (const char c : out) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) {
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", u);
        const char* what = c == '\n'   ? ", a newline"
                           : c == '\r' ? ", a carriage return"
                           : c == '\t' ? ", a tab"
                                       : "";
        error(node, key,
              std::string("must not contain control characters (found ") + code + what +
                  "): a results.csv row holds one line");
        return false;
      }
    }
    if (out.find_first_of("/ \t") != std::string::npos) {
      error(node, key, "must not contain '/' or blanks: '" + out + "'");
      return false;
    }
    // It becomes part of log file names: "." and ".." made logs/.....scenario1.ode.log, hidden.
    if (!out.empty() && out.front() == '.') {
      error(node, key, "must not start with '.': '" + out + "' (it names the OMPL log files, which would be hidden)");
      return false;
    }
    return true;
  }

  bool string(const YAML::Node& node, const std::string& key, std::string& out) {
    if (!node.IsScalar() || node.Scalar().empty()) {
      error(node, key, "expected a non-empty string");
      return false;
    }
    out = node.Scalar();
    return true;
  }

  bool stringList(const YAML::Node& node, const std::string& key, std::vector<std::string>& out) {
    out.clear();
    if (node.IsScalar()) {
      std::string s;
      if (string(node, key, s)) out.push_back(s);
      return !out.empty();
    }
    if (!node.IsSequence() || node.size() == 0) {
      error(node, key, "expected a non-empty list of strings");
      return false;
    }
    bool ok = true;
    std::set<std::string> seen;
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::string s;
      const auto k = key + "[" + std::to_string(i) + "]";
      if (!string(node[i], k, s)) {
        ok = false;
        continue;
      }
      if (!seen.insert(s).second) {
        error(node[i], k, "duplicate entry '" + s + "'");
        ok = false;
        continue;
      }
      out.push_back(s);
    }
    return ok;
  }

 private:
  std::string file_;
  std::vector<Diagnostic> diags_;
};

// The keys an experiment may inherit from the top level.
struct Defaults {
  std::vector<std::string> runFiles;
  std::vector<std::string> engines;
  std::vector<std::string> planners;
  std::vector<std::uint64_t> seeds;
  double timeLimit = 0.0;
  std::vector<std::pair<std::string, double>> set;
  std::map<std::string, int> setLines;  ///< line of each `set` key
  ExecutionSpec execution;
  bool hasRuns = false, hasEngines = false, hasPlanners = false, hasSeeds = false;
};

class SweepReader {
 public:
  SweepReader(std::string file, fs::path baseDir, std::vector<std::string> knownEngines)
      : p_(std::move(file)), base_(std::move(baseDir)), engines_(std::move(knownEngines)) {}

  SweepSpec read(const YAML::Node& root) {
    SweepSpec spec;
    if (!root.IsMap()) {
      p_.error(root, "", "a sweep file is a map with at least 'name', 'runs' and 'experiments'");
      throw Error(p_.diagnostics());
    }
    p_.checkKeys(root, "",
                 {"name", "description", "runs", "engines", "planners", "seeds", "time_limit",
                  "set", "vary", "execution", "experiments"});
    if (root["experiments"] && root["vary"])
      p_.error(root["vary"], "vary",
               "put 'vary' inside an experiment (top-level 'vary' is only for a sweep without "
               "'experiments')");
    if (!root["name"])
      p_.error(root, "name", "missing key");
    else
      p_.name(root["name"], "name", spec.name);
    if (root["description"]) {
      if (!root["description"].IsScalar())
        p_.error(root["description"], "description", "expected a string");
      else
        spec.description = root["description"].Scalar();
    }

    Defaults defaults;
    readCommon(root, "", defaults, defaults);

    const auto exps = root["experiments"];
    if (!exps) {
      // A sweep without experiments is one experiment named after the sweep.
      ExperimentSpec e = finish(spec.name, root, "", defaults, root);
      spec.experiments.push_back(std::move(e));
    } else if (!exps.IsSequence() || exps.size() == 0) {
      p_.error(exps, "experiments", "expected a non-empty list of experiments");
    } else {
      std::set<std::string> names;
      for (std::size_t i = 0; i < exps.size(); ++i) {
        const auto node = exps[i];
        const auto key = "experiments[" + std::to_string(i) + "]";
        if (!node.IsMap()) {
          p_.error(node, key, "expected a map with at least 'name'");
          continue;
        }
        p_.checkKeys(node, key,
                     {"name", "description", "runs", "engines", "planners", "seeds", "time_limit",
                      "set", "vary", "execution"});
        std::string name;
        if (!node["name"])
          p_.error(node, key + ".name", "missing key");
        else if (p_.name(node["name"], key + ".name", name) && !names.insert(name).second)
          p_.error(node["name"], key + ".name", "duplicate experiment name '" + name + "'");
        Defaults mine = defaults;
        readCommon(node, key, mine, defaults);
        spec.experiments.push_back(finish(name, node, key, mine, root));
      }
    }
    if (p_.failed()) throw Error(p_.diagnostics());
    return spec;
  }

 private:
  // Reads runs/engines/planners/seeds/time_limit/set/execution of `node` into `out`, starting
  // from `inherited`.
  void readCommon(const YAML::Node& node, const std::string& prefix, Defaults& out,
                  const Defaults& inherited) {
    out = inherited;
    if (const auto n = node["runs"]) {
      std::vector<std::string> files;
      const auto key = Parser::join(prefix, "runs");
      if (p_.stringList(n, key, files)) {
        out.runFiles.clear();
        std::set<std::string> stems;
        for (std::size_t i = 0; i < files.size(); ++i) {
          const auto item = n.IsSequence() ? n[i] : n;
          const auto itemKey = n.IsSequence() ? key + "[" + std::to_string(i) + "]" : key;
          fs::path path = files[i];
          if (path.is_relative()) path = base_ / path;
          path = path.lexically_normal();
          std::error_code ec;
          if (const std::string problem = inputFileProblem(path.string()); !problem.empty())
            p_.error(item, itemKey,
                     problem == "does not exist" ? "run file not found: " + path.string()
                                                 : "run file " + path.string() + " " + problem);
          else
            path = fs::canonical(path, ec);
          // The stem names the run in ids and plots; two files with one stem would collide.
          if (!stems.insert(path.stem().string()).second)
            p_.error(item, itemKey,
                     "two run files named '" + path.stem().string() + "' (ids use the file stem)");
          out.runFiles.push_back(path.string());
        }
        out.hasRuns = true;
      }
    }
    if (const auto n = node["engines"]) {
      const auto key = Parser::join(prefix, "engines");
      if (p_.stringList(n, key, out.engines)) {
        for (std::size_t i = 0; i < out.engines.size(); ++i)
          if (out.engines[i].find_first_of("/ \t,") != std::string::npos)
            p_.error(n, key, "bad engine name '" + out.engines[i] + "'");
        checkEngines(n, key, out.engines);
        out.hasEngines = true;
      }
    }
    if (const auto n = node["planners"]) {
      const auto key = Parser::join(prefix, "planners");
      if (p_.stringList(n, key, out.planners)) {
        for (std::size_t i = 0; i < out.planners.size(); ++i) {
          const auto& known = knownPlanners();
          if (std::find(known.begin(), known.end(), out.planners[i]) == known.end()) {
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            p_.error(n.IsSequence() ? n[i] : n,
                     n.IsSequence() ? key + "[" + std::to_string(i) + "]" : key,
                     "unknown planner '" + out.planners[i] + "' (known: " + list + ")");
          }
        }
        out.hasPlanners = true;
      }
    }
    if (const auto n = node["seeds"]) readSeeds(n, Parser::join(prefix, "seeds"), out);
    if (const auto n = node["time_limit"]) {
      double t = 0;
      const auto key = Parser::join(prefix, "time_limit");
      if (p_.number(n, key, t)) {
        if (t <= 0)
          p_.error(n, key, "must be > 0 s, got " + n.Scalar());
        else if (t > kMaxTimeLimit)
          // As `kpmp plan --time`.
          p_.error(n, key,
                   "must be at most " + std::to_string(static_cast<long long>(kMaxTimeLimit)) +
                       " s, got " + n.Scalar());
        else
          out.timeLimit = t;
      }
    }
    if (const auto n = node["set"]) {
      const auto key = Parser::join(prefix, "set");
      if (!n.IsMap()) {
        p_.error(n, key, "expected a map of parameter: value");
      } else {
        for (const auto& kv : p_.entries(n, key)) {
          const auto& name = kv.name;
          double v = 0;
          if (!parameterValue(kv.key, kv.value, Parser::join(key, name), name, v)) continue;
          out.setLines[name] = kv.key.Mark().line + 1;
          auto it = std::find_if(out.set.begin(), out.set.end(),
                                 [&](const auto& e) { return e.first == name; });
          if (it != out.set.end())
            it->second = v;
          else
            out.set.emplace_back(name, v);
        }
      }
    }
    if (const auto n = node["execution"]) readExecution(n, Parser::join(prefix, "execution"), out);
  }

  void readSeeds(const YAML::Node& n, const std::string& key, Defaults& out) {
    out.seeds.clear();
    if (n.IsScalar()) {
      long long count = 0;
      if (p_.integer(n, key, 1, count)) {
        if (count > 100000) p_.error(n, key, "more than 100000 seeds");
        for (long long s = 1; s <= count && s <= 100000; ++s)
          out.seeds.push_back(static_cast<std::uint64_t>(s));
        out.hasSeeds = true;
      }
      return;
    }
    if (!n.IsSequence() || n.size() == 0) {
      p_.error(n, key, "expected a count (seeds 1..N) or a non-empty list of seeds");
      return;
    }
    std::set<std::uint64_t> seen;
    for (std::size_t i = 0; i < n.size(); ++i) {
      long long s = 0;
      const auto k = key + "[" + std::to_string(i) + "]";
      if (!p_.integer(n[i], k, 0, s)) continue;
      if (!seen.insert(static_cast<std::uint64_t>(s)).second) {
        p_.error(n[i], k, "duplicate seed " + std::to_string(s));
        continue;
      }
      out.seeds.push_back(static_cast<std::uint64_t>(s));
    }
    out.hasSeeds = true;
  }

  void readExecution(const YAML::Node& n, const std::string& key, Defaults& out) {
    if (!n.IsMap()) {
      p_.error(n, key, "expected a map with 'trials', 'engines', 'sigma'");
      return;
    }
    p_.checkKeys(n, key, {"trials", "engines", "sigma"});
    if (const auto t = n["trials"]) {
      long long trials = 0;
      if (p_.integer(t, key + ".trials", 0, trials, kMaxExecutionTrials))
        out.execution.trials = static_cast<int>(trials);
    }
    if (const auto e = n["engines"])
      if (p_.stringList(e, key + ".engines", out.execution.engines))
        checkEngines(e, key + ".engines", out.execution.engines);
    if (const auto s = n["sigma"]) {
      double v = 0;
      if (p_.number(s, key + ".sigma", v)) {
        if (v < 0 || v > 1)
          p_.error(s, key + ".sigma",
                   "perturbation std. dev. must be in [0, 1] (m, rad), got " + s.Scalar());
        else
          out.execution.sigma = v;
      }
    }
  }

  bool parameterValue(const YAML::Node& keyNode, const YAML::Node& value, const std::string& key,
                      const std::string& name, double& out) {
    const auto* param = findSweepParameter(name);
    if (!param) {
      p_.error(keyNode, key, "unknown parameter (known: " + runParameterNames() + ")");
      return false;
    }
    if (!p_.number(value, key, out)) return false;
    if (const std::string problem = runParameterProblem(*param, out, value.Scalar()); !problem.empty()) {
      p_.error(value, key, problem);
      return false;
    }
    return true;
  }

  ExperimentSpec finish(const std::string& name, const YAML::Node& node, const std::string& prefix,
                        const Defaults& d, const YAML::Node& root) {
    ExperimentSpec e;
    e.name = name;
    e.line = node.Mark().line + 1;
    e.runFiles = d.runFiles;
    e.engines = d.engines;
    e.planners = d.planners;
    e.seeds = d.seeds;
    e.timeLimit = d.timeLimit;
    e.set = d.set;
    e.parameterLines = d.setLines;
    e.execution = d.execution;
    const auto where = prefix.empty() ? std::string("the sweep") : prefix;
    // A missing list is reported once, at the experiment, unless the top level already erred.
    if (!d.hasRuns && !root["runs"])
      p_.error(node, Parser::join(prefix, "runs"), "missing key (no run files for " + where + ")");
    if (!d.hasEngines && !root["engines"])
      p_.error(node, Parser::join(prefix, "engines"), "missing key (no engines for " + where + ")");
    if (!d.hasPlanners && !root["planners"])
      p_.error(node, Parser::join(prefix, "planners"),
               "missing key (no planners for " + where + ")");
    if (!d.hasSeeds && !root["seeds"])
      p_.error(node, Parser::join(prefix, "seeds"), "missing key (no seeds for " + where + ")");

    if (const auto v = node["vary"]) {
      const auto key = Parser::join(prefix, "vary");
      if (!v.IsMap() || v.size() == 0) {
        p_.error(v, key, "expected a map of parameter: [values]");
      } else {
        for (const auto& entry : p_.entries(v, key)) {
          const auto& pname = entry.name;
          const std::pair<YAML::Node, YAML::Node> kv(entry.key, entry.value);
          const auto pkey = Parser::join(key, pname);
          std::vector<double> values;
          if (!kv.second.IsSequence() || kv.second.size() == 0) {
            p_.error(kv.second, pkey, "expected a non-empty list of values");
            continue;
          }
          bool ok = true;
          for (std::size_t i = 0; i < kv.second.size(); ++i) {
            double x = 0;
            if (!parameterValue(kv.first, kv.second[i], pkey + "[" + std::to_string(i) + "]", pname,
                                x)) {
              ok = false;
              continue;
            }
            if (std::find(values.begin(), values.end(), x) != values.end()) {
              p_.error(kv.second[i], pkey + "[" + std::to_string(i) + "]",
                       "duplicate value " + kv.second[i].Scalar());
              ok = false;
              continue;
            }
            values.push_back(x);
          }
          if (std::any_of(e.set.begin(), e.set.end(),
                          [&](const auto& s) { return s.first == pname; })) {
            // Varying what is also set is ambiguous: the experiment's own set wins nowhere.
            if (node["set"] && node["set"][pname]) {
              p_.error(kv.first, pkey, "'" + pname + "' is both set and varied in this experiment");
              ok = false;
            } else {
              e.set.erase(std::remove_if(e.set.begin(), e.set.end(),
                                         [&](const auto& s) { return s.first == pname; }),
                          e.set.end());
            }
          }
          if (ok) {
            e.vary.emplace_back(pname, std::move(values));
            e.parameterLines[pname] = kv.first.Mark().line + 1;
          }
        }
      }
    }
    if (e.execution.trials > 0 && e.execution.engines.empty()) e.execution.engines = e.engines;
    return e;
  }

  // Flags engine names this build does not have.
  void checkEngines(const YAML::Node& n, const std::string& key,
                    const std::vector<std::string>& names) {
    if (engines_.empty()) return;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (std::find(engines_.begin(), engines_.end(), names[i]) != engines_.end()) continue;
      std::string list;
      for (const auto& k : engines_) list += (list.empty() ? "" : ", ") + k;
      p_.error(n.IsSequence() ? n[i] : n,
               n.IsSequence() ? key + "[" + std::to_string(i) + "]" : key,
               "unknown engine '" + names[i] + "' (this build has: " + list + ")");
    }
  }

  Parser p_;
  fs::path base_;
  std::vector<std::string> engines_;
};

}  // namespace

SweepSpec parseSweep(const std::string& yaml, const std::string& sourceName,
                     const std::vector<std::string>& knownEngines) {
  std::vector<Diagnostic> problems;
  const YAML::Node root = parseSingleYamlDocument(yaml, sourceName, problems);
  if (!problems.empty()) throw Error(std::move(problems));
  fs::path base = fs::path(sourceName).parent_path();
  if (base.empty()) base = fs::current_path();
  SweepReader reader(sourceName, fs::absolute(base), knownEngines);
  auto spec = reader.read(root);
  spec.sourcePath = sourceName;
  if (const double count = spec.runCount(); count > kMaxSweepRuns) {
    const ExperimentSpec* largest = &spec.experiments.front();
    double most = 0;
    for (const auto& e : spec.experiments) {
      SweepSpec one;
      one.experiments = {e};
      if (const double n = one.runCount(); n > most) {
        most = n;
        largest = &e;
      }
    }
    char text[200];
    std::snprintf(text, sizeof text, "the sweep expands to %.4g runs (experiment '%s' to %.4g); kpmp bench runs at most %.0f",
                  count, largest->name.c_str(), most, kMaxSweepRuns);
    throw Error(Diagnostic{sourceName, largest->line, 0, "experiments", text});
  }
  const auto runs = spec.expand();  // duplicate ids are a file error, found at load time
  // Log file names replace unsafe characters by '_': two configurations whose names differ only
  // there ("a,b" and "a_b") would write one log, the second silently replacing the first.
  std::map<std::string, std::pair<std::string, const RunSpec*>> logs;
  for (const auto& r : runs) {
    OmplExperiment e;
    e.name = omplExperimentName(spec.name, r.experiment, r.runName, r.engine, r.id);
    const auto [it, fresh] = logs.emplace(logFileName(e), std::make_pair(e.name, &r));
    if (!fresh && it->second.first != e.name) {
      int line = 0;
      for (const auto& x : spec.experiments)
        if (x.name == r.experiment) line = x.line;
      throw Error(Diagnostic{sourceName, line, 0, "experiments",
                             "runs " + it->second.second->id + " and " + r.id +
                                 " would share the OMPL log " + it->first +
                                 " (names differ only in characters log file names replace "
                                 "by '_'); rename one experiment"});
    }
  }
  return spec;
}

SweepSpec loadSweep(const std::string& path, const std::vector<std::string>& knownEngines) {
  if (const std::string problem = inputFileProblem(path); !problem.empty())
    throw Error(Diagnostic{path, 0, 0, "", problem == "does not exist" ? "sweep file not found" : problem});
  std::ifstream in(path);
  if (!in) throw Error(Diagnostic{path, 0, 0, "", "cannot open sweep file"});
  std::stringstream text;
  text << in.rdbuf();
  std::error_code ec;
  const auto absolute = fs::absolute(path, ec).lexically_normal().string();
  return parseSweep(text.str(), absolute, knownEngines);
}

double SweepSpec::runCount() const {
  double total = 0;
  for (const auto& e : experiments) {
    double n = static_cast<double>(e.seeds.size()) * static_cast<double>(e.runFiles.size()) *
               static_cast<double>(e.engines.size()) * static_cast<double>(e.planners.size());
    for (const auto& v : e.vary) n *= static_cast<double>(v.second.size());
    total += n;
  }
  return total;
}

std::vector<RunSpec> SweepSpec::expand() const {
  std::vector<RunSpec> runs;
  std::size_t maxSeeds = 0;
  for (const auto& e : experiments) maxSeeds = std::max(maxSeeds, e.seeds.size());
  std::map<std::string, int> idLine;
  for (std::size_t k = 0; k < maxSeeds; ++k) {
    for (const auto& e : experiments) {
      if (k >= e.seeds.size()) continue;
      // Cartesian product of the varied values, first-listed parameter outermost.
      std::vector<std::size_t> pos(e.vary.size(), 0);
      std::size_t combos = 1;
      for (const auto& v : e.vary) combos *= v.second.size();
      for (const auto& runFile : e.runFiles)
        for (const auto& engine : e.engines)
          for (const auto& planner : e.planners)
            for (std::size_t c = 0; c < combos; ++c) {
              std::size_t rest = c;
              for (std::size_t i = e.vary.size(); i-- > 0;) {
                pos[i] = rest % e.vary[i].second.size();
                rest /= e.vary[i].second.size();
              }
              RunSpec r;
              r.experiment = e.name;
              r.runFile = runFile;
              r.runName = fs::path(runFile).stem().string();
              r.engine = engine;
              r.planner = planner;
              r.seed = e.seeds[k];
              r.timeLimit = e.timeLimit;
              r.execution = e.execution;
              std::map<std::string, double> values(e.set.begin(), e.set.end());
              std::string variedText;
              for (std::size_t i = 0; i < e.vary.size(); ++i) {
                const auto& name = e.vary[i].first;
                const double value = e.vary[i].second[pos[i]];
                values[name] = value;
                r.varied.push_back(name);
                variedText += (variedText.empty() ? "" : ",") + name + "=" + formatNumber(value);
              }
              for (const auto& sp : sweepParameters()) {
                auto it = values.find(sp.name);
                if (it != values.end()) r.parameters.emplace_back(sp.name, it->second);
              }
              r.id = e.name + "/" + r.runName + "/" + engine + "/" + planner + "/" +
                     (variedText.empty() ? "" : variedText + "/") +
                     "seed=" + std::to_string(r.seed);
              r.index = runs.size();
              if (!idLine.emplace(r.id, e.line).second)
                throw Error(Diagnostic{sourcePath, e.line, 0, "experiments",
                                       "two runs have the id '" + r.id + "'"});
              runs.push_back(std::move(r));
            }
    }
  }
  return runs;
}

std::vector<std::string> SweepSpec::executionEngines() const {
  std::set<std::string> engines;
  for (const auto& e : experiments)
    if (e.execution.trials > 0)
      for (const auto& x : e.execution.engines.empty() ? e.engines : e.execution.engines)
        engines.insert(x);
  return {engines.begin(), engines.end()};
}

Shard Shard::parse(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&](const std::string& why) {
    return Error(Diagnostic{
        "<command line>", 0, 0, "--shard",
        "expected i/N with 0 <= i < N, got '" + text + "'" + (why.empty() ? "" : ": " + why)});
  };
  if (slash == std::string::npos) throw bad("");
  auto num = [&](const std::string& s, std::size_t& out) {
    if (s.empty()) return false;
    auto res = std::from_chars(s.data(), s.data() + s.size(), out);
    return res.ec == std::errc() && res.ptr == s.data() + s.size();
  };
  Shard shard;
  if (!num(text.substr(0, slash), shard.index) || !num(text.substr(slash + 1), shard.count))
    throw bad("");
  if (shard.count == 0) throw bad("N must be >= 1");
  if (shard.index >= shard.count) throw bad("i must be < N (shards count from 0)");
  return shard;
}

std::vector<RunSpec> Shard::select(const std::vector<RunSpec>& runs) const {
  std::vector<RunSpec> out;
  for (const auto& r : runs)
    if (r.index % count == index) out.push_back(r);
  return out;
}

}  // namespace kpmp::bench
