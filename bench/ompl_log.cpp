#include "bench/ompl_log.h"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

namespace kpmp::bench {

namespace fs = std::filesystem;

const std::vector<std::string>& plannerStatusNames() {
  // ompl::base::PlannerStatus::asString() for UNKNOWN .. ABORT (OMPL 1.5 PlannerStatus.cpp).
  static const std::vector<std::string> names = {
      "Unknown status",         "Invalid start", "Invalid goal",
      "Unrecognized goal type", "Timeout",       "Approximate solution",
      "Exact solution",         "Crash",         "Abort"};
  return names;
}

namespace {

int statusIndex(const std::string& status) {
  if (status == "exact") return 6;
  if (status == "approximate") return 5;
  if (status == "timeout") return 4;
  if (status == "crash") return 7;
  if (status == "error") return 8;
  return 0;
}

// OMPL's planner names, as getName() reports them, with the control-planner prefix Planner Arena
// strips for display.
std::string omplPlannerName(const std::string& planner) {
  static const std::map<std::string, std::string> names = {{"krrt", "KRRT"},      {"rrt", "RRT"},
                                                           {"kpiece", "KPIECE1"}, {"sst", "SST"},
                                                           {"est", "EST"},        {"pdst", "PDST"}};
  auto it = names.find(planner);
  return "control_" + (it != names.end() ? it->second : planner);
}

// "exp/run/engine/planner/[varied/]seed=N" -> the varied segment, or "".
std::string variedSegment(const std::string& id) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto slash = id.find('/', start);
    parts.push_back(
        id.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return parts.size() == 6 ? parts[4] : "";
}

std::vector<std::string> splitVaried(const std::string& varied) {
  std::vector<std::string> names;
  std::stringstream ss(varied);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) names.push_back(item.substr(0, item.find('=')));
  return names;
}

}  // namespace

std::string omplExperimentName(const std::string& sweepName, const std::string& experiment,
                               const std::string& run, const std::string& engine,
                               const std::string& id) {
  const auto varied = variedSegment(id);
  std::string name = sweepName + "." + experiment + "." + run + "." + engine;
  if (!varied.empty()) name += "." + varied;
  return name;
}

std::vector<OmplExperiment> buildExperiments(const std::string& sweepName,
                                             const std::vector<RunResult>& results,
                                             const std::string& host, const std::string& cpu,
                                             const std::string& startTime) {
  // experiment name -> planner -> results
  std::map<std::string, std::map<std::string, std::vector<const RunResult*>>> groups;
  for (const auto& r : results) {
    groups[omplExperimentName(sweepName, r.experiment, r.run, r.engine, r.id)][r.planner].push_back(
        &r);
  }

  std::vector<OmplExperiment> out;
  for (auto& [name, planners] : groups) {
    OmplExperiment e;
    e.name = name;
    e.host = host;
    e.cpuInfo = cpu;
    e.startTime = startTime;
    const RunResult& first = *planners.begin()->second.front();
    const auto varied = variedSegment(first.id);
    const auto variedNames = splitVaried(varied);
    e.parameters["experiment TEXT"] = first.experiment;
    e.parameters["run TEXT"] = first.run;
    e.parameters["scene TEXT"] = first.scene.empty() ? first.run : first.scene;
    e.parameters["engine TEXT"] = first.engine;
    for (const auto& p : sweepParameters()) {
      // Varied values and values shared by every planner of the experiment describe the problem.
      auto it = first.parameters.find(p.name);
      if (it == first.parameters.end()) continue;
      bool shared = true;
      for (auto& [planner, runs] : planners)
        for (const auto* r : runs) {
          auto jt = r->parameters.find(p.name);
          shared = shared && jt != r->parameters.end() && jt->second == it->second;
        }
      const bool isVaried =
          std::find(variedNames.begin(), variedNames.end(), p.name) != variedNames.end();
      if (isVaried || shared)
        e.parameters[std::string(p.name) + (p.integer ? " INTEGER" : " REAL")] =
            formatNumber(it->second);
    }
    std::ostringstream setup;
    setup << "kpmp sweep '" << sweepName << "', experiment '" << first.experiment << "'\n"
          << "run file: " << first.run << ", scene: " << first.scene
          << ", plan engine: " << first.engine << "\n";
    if (!varied.empty()) setup << "varied: " << varied << "\n";
    e.setupInfo = setup.str();

    for (auto& [planner, runs] : planners) {
      std::sort(runs.begin(), runs.end(), [](const RunResult* a, const RunResult* b) {
        return a->seed != b->seed ? a->seed < b->seed : a->id < b->id;
      });
      OmplExperiment::Planner p;
      p.name = omplPlannerName(planner);
      for (const auto& sp : sweepParameters()) {
        auto it = runs.front()->parameters.find(sp.name);
        if (it != runs.front()->parameters.end()) p.common[sp.name] = formatNumber(it->second);
      }
      for (const auto* r : runs) {
        std::map<std::string, std::string> run;
        run["time REAL"] = formatNumber(r->planningTime);
        run["solved BOOLEAN"] = r->solved ? "1" : "0";
        run["approximate solution BOOLEAN"] = r->status == "approximate" ? "1" : "0";
        run["status ENUM"] = std::to_string(statusIndex(r->status));
        run["solution difference REAL"] = formatNumber(r->goalDistance);
        run["graph states INTEGER"] = std::to_string(r->treeSize);
        run["iterations INTEGER"] = std::to_string(r->iterations);
        run["propagations INTEGER"] = std::to_string(r->propagations);
        run["engine steps INTEGER"] = std::to_string(r->engineSteps);
        run["engine step time REAL"] = formatNumber(r->engineStepTime);
        run["validity checks INTEGER"] = std::to_string(r->validityChecks);
        run["rejected by confidence INTEGER"] = std::to_string(r->rejectedByConfidence);
        run["rejected plans INTEGER"] = std::to_string(r->rejectedPlans);
        run["restore time REAL"] = formatNumber(r->restoreTime);
        run["validity time REAL"] = formatNumber(r->validityTime);
        run["cpu time REAL"] = formatNumber(r->cpuTime);
        run["solution segments INTEGER"] = std::to_string(r->planControls);
        run["plan duration REAL"] = formatNumber(r->planDuration);
        run["seed INTEGER"] = std::to_string(r->seed);
        run["wall time REAL"] = formatNumber(r->wallTime);
        const double rate = r->executionSuccessRate();
        // An empty value is NULL in the database: "not executed", unlike 0 = "always failed".
        run["execution success REAL"] = rate >= 0 ? formatNumber(rate) : "";
        int trials = 0;
        for (const auto& [engine, t] : r->execution) {
          trials += t.trials;
          run["execution success " + engine + " REAL"] =
              t.trials > 0 ? formatNumber(static_cast<double>(t.headlineSuccesses()) / t.trials) : "";
        }
        run["execution trials INTEGER"] = std::to_string(trials);
        e.maxTime = std::max(e.maxTime, r->timeLimit);
        e.totalDuration += r->wallTime;
        p.runs.push_back(std::move(run));
      }
      e.runCount = std::max<unsigned>(e.runCount, static_cast<unsigned>(p.runs.size()));
      e.planners.push_back(std::move(p));
    }
    e.seed = first.seed;
    out.push_back(std::move(e));
  }
  return out;
}

std::string formatOmplLog(const OmplExperiment& e) {
  std::ostringstream out;
  // The version line names kpmp: OMPL's reader stores "<first word> <last word>" as the version.
  out << "kpmp version 0.1.0\n";
  out << "Experiment " << (e.name.empty() ? "NO_NAME" : e.name) << "\n";
  out << e.parameters.size() << " experiment properties\n";
  for (const auto& [k, v] : e.parameters) out << k << " = " << v << "\n";
  out << "Running on " << (e.host.empty() ? "UNKNOWN" : e.host) << "\n";
  out << "Starting at " << e.startTime << "\n";
  out << "<<<|\n" << e.setupInfo << "|>>>\n";
  out << "<<<|\n" << e.cpuInfo << "|>>>\n";
  out << e.seed << " is the random seed\n";
  out << formatNumber(e.maxTime) << " seconds per run\n";
  out << formatNumber(e.maxMem) << " MB per run\n";
  out << e.runCount << " runs per planner\n";
  out << formatNumber(e.totalDuration) << " seconds spent to collect the data\n";
  out << "1 enum type\n";
  out << "status";
  for (const auto& s : plannerStatusNames()) out << '|' << s;
  out << "\n";
  out << e.planners.size() << " planners\n";
  for (const auto& p : e.planners) {
    out << p.name << "\n";
    out << p.common.size() << " common properties\n";
    for (const auto& [k, v] : p.common) out << k << " = " << v << "\n";
    std::map<std::string, bool> seen;
    for (const auto& run : p.runs)
      for (const auto& kv : run) seen[kv.first] = true;
    out << seen.size() << " properties for each run\n";
    for (const auto& kv : seen) out << kv.first << "\n";
    out << p.runs.size() << " runs\n";
    for (const auto& run : p.runs) {
      for (const auto& kv : seen) {
        auto it = run.find(kv.first);
        if (it != run.end()) out << it->second;
        out << "; ";
      }
      out << "\n";
    }
    out << ".\n";
  }
  return out.str();
}

std::string logFileName(const OmplExperiment& e) {
  std::string name = e.name;
  for (auto& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ||
          c == '='))
      c = '_';
  return name + ".log";
}

std::string hostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "UNKNOWN";
  std::string h = buf;
  for (auto& c : h)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  return h.empty() ? "UNKNOWN" : h;
}

std::string cpuInfo() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  std::ostringstream out;
  out << (model.empty() ? "unknown CPU" : model) << "\n"
      << std::thread::hardware_concurrency() << " hardware threads\n";
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Log -> SQLite, following ompl_benchmark_statistics.py's readBenchmarkLog.

namespace {

struct Db {
  sqlite3* db = nullptr;
  std::string path;
  ~Db() {
    if (db) sqlite3_close(db);
  }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : "unknown error";
      sqlite3_free(err);
      throw Error(Diagnostic{path, 0, 0, "", "SQLite: " + msg + " in: " + sql});
    }
  }
};

class Stmt {
 public:
  Stmt(Db& db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db.db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK)
      throw Error(Diagnostic{db.path, 0, 0, "",
                             std::string("SQLite: ") + sqlite3_errmsg(db.db) + " in: " + sql});
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& text(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& null(int i) {
    sqlite3_bind_null(s_, i);
    return *this;
  }
  Stmt& real(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Stmt& integer(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  // Returns true while a row is available.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(Diagnostic{db_.path, 0, 0, "", std::string("SQLite: ") + sqlite3_errmsg(db_.db)});
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  long long column(int i) { return sqlite3_column_int64(s_, i); }
  std::string columnText(int i) {
    auto* t = sqlite3_column_text(s_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Db& db_;
  sqlite3_stmt* s_ = nullptr;
};

std::string quoteIdent(const std::string& name) {
  std::string out = "\"";
  for (char c : name) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream in(line);
  std::string x;
  while (in >> x) w.push_back(x);
  return w;
}

// Reads a log line by line with the file/line context every error needs.
class LogReader {
 public:
  explicit LogReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw Error(Diagnostic{path, 0, 0, "", "cannot open OMPL log"});
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_;
    return true;
  }
  std::string require(const std::string& what) {
    std::string line;
    if (!next(line)) fail("unexpected end of file, expected " + what);
    return line;
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(Diagnostic{path_, line_, 0, "", message});
  }
  // A line "<number> words..." whose trailing words equal `suffix`; returns the number token.
  std::string counted(const std::vector<std::string>& suffix, const std::string& what) {
    const auto line = require(what);
    auto w = words(line);
    if (w.size() < suffix.size() + 1 ||
        !std::equal(suffix.begin(), suffix.end(), w.end() - static_cast<long>(suffix.size())))
      fail("expected '<n> " + what + "', got '" + line + "'");
    return w.front();
  }
  long long countedInt(const std::vector<std::string>& suffix, const std::string& what) {
    const auto t = counted(suffix, what);
    try {
      std::size_t used = 0;
      const long long v = std::stoll(t, &used);
      if (used != t.size() || v < 0) throw std::invalid_argument(t);
      return v;
    } catch (const std::exception&) {
      fail("expected a count before '" + what + "', got '" + t + "'");
    }
  }
  std::string multiline() {
    const auto open = require("<<<|");
    if (open.rfind("<<<|", 0) != 0) fail("expected '<<<|', got '" + open + "'");
    std::string value, line;
    while (true) {
      line = require("|>>>");
      if (line.rfind("|>>>", 0) == 0) break;
      value += line + "\n";
    }
    return value;
  }
  std::streampos tell() { return in_.tellg(); }
  void seek(std::streampos p, int line) {
    in_.clear();
    in_.seekg(p);
    line_ = line;
  }
  int line() const { return line_; }

 private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
};

bool invalidValue(const std::string& v) {
  return v.empty() || v == "nan" || v == "-nan" || v == "inf" || v == "-inf";
}

std::vector<std::string> splitBy(const std::string& s, const std::string& sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto pos = s.find(sep, start);
    if (pos == std::string::npos) {
      parts.push_back(s.substr(start));
      break;
    }
    parts.push_back(s.substr(start, pos - start));
    start = pos + sep.size();
  }
  return parts;
}

std::vector<std::string> tableColumns(Db& db, const std::string& table) {
  Stmt s(db, "PRAGMA table_info(" + table + ")");
  std::vector<std::string> cols;
  while (s.step()) cols.push_back(s.columnText(1));
  return cols;
}

void readOneLog(Db& db, const std::string& path) {
  LogReader log(path);
  std::string line = log.require("header");
  auto w = words(line);
  std::string version;
  std::string expLine = line;
  if (w.size() >= 2 && w[1] == "version") {
    version = w.front() + " " + w.back();
    expLine = log.require("Experiment line");
  } else {
    version = "OMPL 0.0.0";  // what the Python reader stores so Planner Arena accepts the file
  }
  w = words(expLine);
  if (w.empty() || w[0] != "Experiment")
    log.fail("expected 'Experiment <name>', got '" + expLine + "'");
  const std::string expName = w.back();

  // Optional experiment properties.
  std::vector<std::pair<std::string, std::pair<std::string, std::string>>>
      props;  // name -> (value, type)
  {
    const auto pos = log.tell();
    const int ln = log.line();
    std::string l;
    if (log.next(l)) {
      auto pw = words(l);
      if (pw.size() == 3 && pw[1] == "experiment" && pw[2] == "properties") {
        const long long n = std::stoll(pw[0]);
        for (long long i = 0; i < n; ++i) {
          const auto entry = log.require("experiment property");
          const auto eq = entry.find(" = ");
          if (eq == std::string::npos)
            log.fail("expected 'name TYPE = value', got '" + entry + "'");
          auto nameAndType = words(entry.substr(0, eq));
          if (nameAndType.size() < 2)
            log.fail("experiment property without a type: '" + entry + "'");
          std::string name;
          for (std::size_t k = 0; k + 1 < nameAndType.size(); ++k) name += nameAndType[k];
          std::replace(name.begin(), name.end(), '-', '_');
          std::string value = entry.substr(eq + 3);
          while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back())))
            value.pop_back();
          props.push_back({name, {value, nameAndType.back()}});
        }
      } else {
        log.seek(pos, ln);
      }
    }
  }
  {
    const auto cols = tableColumns(db, "experiments");
    for (const auto& [name, vt] : props)
      if (std::find(cols.begin(), cols.end(), name) == cols.end())
        db.exec("ALTER TABLE experiments ADD " + quoteIdent(name) + " " + vt.second);
  }

  line = log.require("'Running on <host>'");
  w = words(line);
  if (w.empty() || w[0] != "Running") log.fail("expected 'Running on <host>', got '" + line + "'");
  const std::string host = w.back();
  line = log.require("'Starting at <date>'");
  if (line.rfind("Starting", 0) != 0) log.fail("expected 'Starting at <date>', got '" + line + "'");
  w = words(line);
  std::string date;
  for (std::size_t i = 2; i < w.size(); ++i) date += (i > 2 ? " " : "") + w[i];
  const std::string setup = log.multiline();
  std::string cpu;
  bool haveCpu = false;
  {
    const auto pos = log.tell();
    const int ln = log.line();
    std::string l;
    if (log.next(l) && l.rfind("<<<|", 0) == 0) {
      log.seek(pos, ln);
      cpu = log.multiline();
      haveCpu = true;
    } else {
      log.seek(pos, ln);
    }
  }
  const std::string seed = log.counted({"is", "the", "random", "seed"}, "is the random seed");
  const std::string timeLimit = log.counted({"seconds", "per", "run"}, "seconds per run");
  const std::string memLimit = log.counted({"MB", "per", "run"}, "MB per run");
  long long runCount = -1;
  {
    const auto pos = log.tell();
    const int ln = log.line();
    std::string l;
    log.next(l);
    auto rw = words(l);
    if (rw.size() == 4 && rw[1] == "runs" && rw[2] == "per" && rw[3] == "planner")
      runCount = std::stoll(rw[0]);
    else
      log.seek(pos, ln);
  }
  const std::string totalTime = log.counted({"seconds", "spent", "to", "collect", "the", "data"},
                                            "seconds spent to collect the data");
  long long numEnums = 0;
  {
    const auto pos = log.tell();
    const int ln = log.line();
    std::string l;
    log.next(l);
    auto ew = words(l);
    if (ew.size() == 3 && ew[1] == "enum")
      numEnums = std::stoll(ew[0]);
    else
      log.seek(pos, ln);
  }
  for (long long i = 0; i < numEnums; ++i) {
    const auto parts = splitBy(log.require("enum line"), "|");
    Stmt exists(db, "SELECT 1 FROM enums WHERE name = ?");
    exists.text(1, parts[0]);
    if (exists.step()) continue;
    Stmt ins(db, "INSERT INTO enums VALUES (?,?,?)");
    for (std::size_t j = 1; j < parts.size(); ++j) {
      ins.text(1, parts[0]).integer(2, static_cast<long long>(j - 1)).text(3, parts[j]);
      ins.step();
      ins.reset();
    }
  }

  std::string cols =
      "name,totaltime,timelimit,memorylimit,runcount,version,hostname,cpuinfo,date,seed,setup";
  std::string marks = "?,?,?,?,?,?,?,?,?,?,?";
  for (const auto& pr : props) {
    cols += "," + quoteIdent(pr.first);
    marks += ",?";
  }
  Stmt insExp(db, "INSERT INTO experiments (" + cols + ") VALUES (" + marks + ")");
  insExp.text(1, expName)
      .text(2, totalTime)
      .text(3, timeLimit)
      .text(4, memLimit)
      .integer(5, runCount)
      .text(6, version)
      .text(7, host);
  if (haveCpu)
    insExp.text(8, cpu);
  else
    insExp.null(8);
  insExp.text(9, date).text(10, seed).text(11, setup);
  for (std::size_t i = 0; i < props.size(); ++i)
    insExp.text(static_cast<int>(12 + i), props[i].second.first);
  insExp.step();
  const long long experimentId = sqlite3_last_insert_rowid(db.db);

  const long long numPlanners = log.countedInt({"planners"}, "planners");
  for (long long pi = 0; pi < numPlanners; ++pi) {
    const std::string plannerName = log.require("planner name");
    const long long numCommon = log.countedInt({"common", "properties"}, "common properties");
    std::string settings;
    // The Python reader keeps each line's newline before the ';': reproduce it so databases
    // built by either tool agree on plannerConfigs.settings.
    for (long long j = 0; j < numCommon; ++j) settings += log.require("common property") + "\n;";
    long long plannerId = 0;
    {
      Stmt find(db, "SELECT id FROM plannerConfigs WHERE (name = ? AND settings = ?)");
      find.text(1, plannerName).text(2, settings);
      if (find.step()) {
        plannerId = find.column(0);
      } else {
        Stmt ins(db, "INSERT INTO plannerConfigs VALUES (?,?,?)");
        ins.null(1).text(2, plannerName).text(3, settings);
        ins.step();
        plannerId = sqlite3_last_insert_rowid(db.db);
      }
    }
    const auto existing = tableColumns(db, "runs");
    const long long numProps =
        log.countedInt({"properties", "for", "each", "run"}, "properties for each run");
    std::vector<std::string> propNames = {"experimentid", "plannerid"};
    for (long long j = 0; j < numProps; ++j) {
      auto field = words(log.require("run property name"));
      if (field.size() < 2) log.fail("run property without a type");
      std::string name;
      for (std::size_t k = 0; k + 1 < field.size(); ++k) name += (k ? "_" : "") + field[k];
      if (std::find(existing.begin(), existing.end(), name) == existing.end() &&
          std::find(propNames.begin(), propNames.end(), name) == propNames.end())
        db.exec("ALTER TABLE runs ADD " + quoteIdent(name) + " " + field.back());
      propNames.push_back(name);
    }
    std::string insCols, insMarks;
    for (std::size_t j = 0; j < propNames.size(); ++j) {
      insCols += (j ? "," : "") + quoteIdent(propNames[j]);
      insMarks += j ? ",?" : "?";
    }
    Stmt insRun(db, "INSERT INTO runs (" + insCols + ") VALUES (" + insMarks + ")");
    const long long numRuns = log.countedInt({"runs"}, "runs");
    std::vector<long long> runIds;
    for (long long j = 0; j < numRuns; ++j) {
      auto values = splitBy(log.require("run values"), "; ");
      values.pop_back();  // every value is followed by "; "
      if (values.size() != static_cast<std::size_t>(numProps))
        log.fail("expected " + std::to_string(numProps) + " values, found " +
                 std::to_string(values.size()));
      insRun.integer(1, experimentId).integer(2, plannerId);
      for (std::size_t k = 0; k < values.size(); ++k) {
        if (invalidValue(values[k]))
          insRun.null(static_cast<int>(3 + k));
        else
          insRun.text(static_cast<int>(3 + k), values[k]);
      }
      insRun.step();
      insRun.reset();
      runIds.push_back(sqlite3_last_insert_rowid(db.db));
    }
    std::string next = log.require("'.' or progress properties");
    while (!next.empty() && std::isspace(static_cast<unsigned char>(next.back()))) next.pop_back();
    if (next == ".") continue;
    // Progress data: "<n> progress properties for each run", names, "<m> runs", one line per run.
    auto nw = words(next);
    if (nw.empty()) log.fail("expected '.' or progress properties");
    const long long numProg = std::stoll(nw[0]);
    const auto progCols = tableColumns(db, "progress");
    std::vector<std::string> progNames = {"runid"};
    for (long long j = 0; j < numProg; ++j) {
      auto field = words(log.require("progress property name"));
      std::string name;
      for (std::size_t k = 0; k + 1 < field.size(); ++k) name += (k ? "_" : "") + field[k];
      if (std::find(progCols.begin(), progCols.end(), name) == progCols.end())
        db.exec("ALTER TABLE progress ADD " + quoteIdent(name) + " " + field.back());
      progNames.push_back(name);
    }
    std::string pc, pm;
    for (std::size_t j = 0; j < progNames.size(); ++j) {
      pc += (j ? "," : "") + quoteIdent(progNames[j]);
      pm += j ? ",?" : "?";
    }
    Stmt insProg(db, "INSERT OR IGNORE INTO progress (" + pc + ") VALUES (" + pm + ")");
    const long long progRuns = log.countedInt({"runs"}, "runs");
    for (long long j = 0; j < progRuns; ++j) {
      auto series = splitBy(log.require("progress values"), ";");
      series.pop_back();
      for (const auto& sample : series) {
        auto vals = splitBy(sample, ",");
        vals.pop_back();
        insProg.integer(
            1, j < static_cast<long long>(runIds.size()) ? runIds[static_cast<std::size_t>(j)] : 0);
        for (std::size_t k = 0; k < vals.size() && k + 2 <= progNames.size(); ++k) {
          if (invalidValue(vals[k]))
            insProg.null(static_cast<int>(2 + k));
          else
            insProg.text(static_cast<int>(2 + k), vals[k]);
        }
        insProg.step();
        insProg.reset();
      }
    }
    log.require("'.'");
  }
}

}  // namespace

void convertLogsToDatabase(const std::vector<std::string>& logPaths, const std::string& dbPath) {
  const fs::path target(dbPath);
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove(tmp, ec);
  {
    Db db;
    db.path = tmp.string();
    if (sqlite3_open(db.path.c_str(), &db.db) != SQLITE_OK)
      throw Error(Diagnostic{dbPath, 0, 0, "",
                             std::string("cannot create database: ") + sqlite3_errmsg(db.db)});
    try {
      db.exec("PRAGMA foreign_keys = ON");
      db.exec("BEGIN");
      db.exec(
          "CREATE TABLE IF NOT EXISTS experiments"
          " (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),"
          " totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,"
          " version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,"
          " date DATETIME, seed INTEGER, setup TEXT);"
          "CREATE TABLE IF NOT EXISTS plannerConfigs"
          " (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);"
          "CREATE TABLE IF NOT EXISTS enums"
          " (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));"
          "CREATE TABLE IF NOT EXISTS runs"
          " (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,"
          " FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,"
          " FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);"
          "CREATE TABLE IF NOT EXISTS progress"
          " (runid INTEGER, time REAL, PRIMARY KEY (runid, time),"
          " FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)");
      for (const auto& p : logPaths) readOneLog(db, p);
      db.exec("COMMIT");
    } catch (...) {
      sqlite3_close(db.db);
      db.db = nullptr;
      fs::remove(tmp, ec);
      throw;
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    // The message first: removing the temporary file resets `ec`.
    std::string why = ec.message();
    if (fs::is_directory(target, ec)) why = "it is a directory";
    fs::remove(tmp, ec);
    throw Error(Diagnostic{dbPath, 0, 0, "", "cannot move the database into place: " + why});
  }
}

}  // namespace kpmp::bench
