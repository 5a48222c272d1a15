#include "bench/runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "bench/ompl_log.h"
#include "knowledge/reasoner.h"
#include "planner/plan_run.h"

extern char** environ;

namespace kpmp::bench {

namespace fs = std::filesystem;

void applyRunSpec(const RunSpec& spec, RunConfig& run) {
  run.engine = spec.engine;
  run.planner.type = spec.planner;
  run.planner.seed = spec.seed;
  if (spec.timeLimit > 0) run.planner.maxTime = spec.timeLimit;
  for (const auto& [name, value] : spec.parameters) {
    const RunParameter* p = findRunParameter(name);
    if (!p) throw Error("sweep parameter '" + name + "' has no run-file field");
    setRunParameter(run, *p, value);
  }
}

std::vector<Diagnostic> sweepRunProblems(const SweepSpec& sweep, const std::vector<std::string>& engines,
                                         const EngineRegistry* startEngines) {
  const std::vector<RunSpec> runs = sweep.expand();
  std::map<std::string, RunConfig> loaded;
  std::set<std::string> broken;
  std::vector<Diagnostic> problems;
  std::size_t badRuns = 0;
  std::map<std::string, std::optional<ManipulationKnowledge>> knowledge;  // per run file; empty: reasoning failed
  std::set<std::pair<std::string, std::string>> started;                   // (run file, engine) checked
  for (const RunSpec& spec : runs) {
    if (broken.count(spec.runFile)) continue;
    auto it = loaded.find(spec.runFile);
    if (it == loaded.end()) {
      try {
        it = loaded.emplace(spec.runFile, loadRun(spec.runFile, engines)).first;
      } catch (const Error& e) {
        broken.insert(spec.runFile);
        problems.insert(problems.end(), e.diagnostics().begin(), e.diagnostics().end());
        continue;
      }
    }
    RunConfig config = it->second;
    applyRunSpec(spec, config);
    const auto found = validateRunParameters(config);
    if (found.empty()) {
      if (!startEngines || !startEngines->has(config.engine) || !started.insert({spec.runFile, config.engine}).second)
        continue;
      auto km = knowledge.find(spec.runFile);
      if (km == knowledge.end()) {
        std::optional<ManipulationKnowledge> reasoned;
        try {
          ReasonerOptions reasoning;
          reasoning.exitOnOverrun = true;  // a check never hangs on bad rules
          reasoned = reason(config, reasoning);
        } catch (const Error& e) {
          problems.insert(problems.end(), e.diagnostics().begin(), e.diagnostics().end());
        }
        km = knowledge.emplace(spec.runFile, std::move(reasoned)).first;
      }
      if (!km->second) continue;
      try {
        checkStartState(config, *km->second, *startEngines);
      } catch (const Error& e) {
        for (Diagnostic d : e.diagnostics()) {
          d.message = "in " + config.engine + " (run " + spec.id + "): " + d.message;
          problems.push_back(std::move(d));
        }
      }
      continue;
    }
    // One line per problem and run is too many for a big sweep: the first run shows each.
    if (badRuns++ < 3)
      for (Diagnostic d : found) {
        d.file = sweep.sourcePath;
        // At the set or vary key that gave the run's value (physics.time_step: time_step), else
        // at the experiment.
        const std::string parameter = d.key.substr(d.key.rfind('.') + 1);
        for (const ExperimentSpec& x : sweep.experiments) {
          if (x.name != spec.experiment) continue;
          const auto at = x.parameterLines.find(parameter);
          d.line = at != x.parameterLines.end() && at->second > 0 ? at->second : x.line;
        }
        d.message = "run " + spec.id + ": " + d.message;
        problems.push_back(std::move(d));
      }
  }
  if (badRuns > 3) {
    Diagnostic d;
    d.file = sweep.sourcePath;
    d.message = std::to_string(badRuns) + " of " + std::to_string(runs.size()) +
                " runs have invalid parameters (the first 3 are shown)";
    problems.push_back(std::move(d));
  }
  return problems;
}

std::map<std::string, double> effectiveParameters(const RunConfig& run) {
  std::map<std::string, double> out;
  for (const auto& p : runParameters()) out[p.name] = runParameterValue(run, p);
  return out;
}

namespace {

std::string describe(const Error& e) {
  std::string text;
  for (const auto& d : e.diagnostics()) text += (text.empty() ? "" : "; ") + d.format();
  return text;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

namespace {
/// RunResult::inputsHash of a loaded run: FNV-1a 64 over the hashes of its files.
std::string inputsHash(const RunConfig& run) {
  std::vector<std::string> files{run.sourcePath};
  if (run.scene) {
    files.push_back(run.scene->sourcePath);
    files.push_back(run.scene->robot.urdfPath);
  }
  for (const auto& [key, file] : run.knowledge.files()) files.push_back(*file);
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& f : files) {
    const std::string part = f.empty() ? "-" : fileHash(f);
    for (const char c : part + ";") {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}
}  // namespace

RunContext::RunContext(EngineRegistry engines) : engines_(std::move(engines)) {}

const RunContext::Loaded& RunContext::load(const std::string& runFile) {
  auto it = cache_.find(runFile);
  if (it != cache_.end()) return *it->second;
  auto loaded = std::make_unique<Loaded>();
  try {
    loaded->config = loadRun(runFile);
    loaded->inputsHash = inputsHash(loaded->config);
    ReasonerOptions reasoning;
    reasoning.exitOnOverrun = exitOnReasoningOverrun;
    loaded->km = reason(loaded->config, reasoning);
  } catch (const Error& e) {
    loaded->error = describe(e);
  } catch (const std::exception& e) {
    loaded->error = e.what();
  }
  return *cache_.emplace(runFile, std::move(loaded)).first->second;
}

namespace {
/// A result row that names its run; the outcome fields are filled by the caller.
RunResult resultFor(const RunSpec& spec) {
  RunResult r;
  r.id = spec.id;
  r.index = spec.index;
  r.experiment = spec.experiment;
  r.run = spec.runName;
  r.engine = spec.engine;
  r.planner = spec.planner;
  r.seed = spec.seed;
  r.timeLimit = spec.timeLimit;
  return r;
}
}  // namespace

RunResult RunContext::run(const RunSpec& spec) {
  const auto start = std::chrono::steady_clock::now();
  RunResult r = resultFor(spec);
  const Loaded& loaded = load(spec.runFile);
  if (!loaded.error.empty()) {
    r.status = "error";
    r.error = loaded.error;
    r.wallTime = secondsSince(start);
    return r;
  }
  RunConfig config = loaded.config;
  r.scene = config.scene ? config.scene->name : "";
  r.inputsHash = loaded.inputsHash;
  try {
    applyRunSpec(spec, config);
    r.timeLimit = config.planner.maxTime;
    r.parameters = effectiveParameters(config);
    if (auto problems = validateRunParameters(config); !problems.empty()) throw Error(problems);

    PlanOptions options;
    options.engines = engines_;
    const Plan plan = planRun(config, loaded.km, options);
    const auto& s = plan.stats;
    r.solved = s.solved;
    r.status = s.solved ? "exact" : (s.approximate ? "approximate" : "timeout");
    r.planningTime = s.planningTime;
    r.iterations = s.iterations;
    r.treeSize = s.treeSize;
    r.propagations = s.propagations;
    r.engineSteps = s.steps;
    r.validityChecks = s.validityChecks;
    r.rejectedByConfidence = s.rejectedByConfidence;
    r.rejectedPlans = s.rejectedPlans;
    r.engineStepTime = s.engineStepSeconds;
    r.restoreTime = s.restoreSeconds;
    r.validityTime = s.validitySeconds;
    r.cpuTime = s.cpuSeconds;
    r.goalDistance = s.bestGoalDistance;
    r.planControls = plan.edges.size();
    long long steps = 0;
    for (const auto& e : plan.edges) steps += e.steps;
    r.planDuration = static_cast<double>(steps) * config.physics.timeStep;

    // Only an exact plan is executed: an unsolved run has no plan to replay, and counts as an
    // execution failure in the success rates (plots.py), as in the paper's protocol.
    if (s.solved && spec.execution.trials > 0) {
      const auto engines = spec.execution.engines.empty() ? std::vector<std::string>{spec.engine}
                                                          : spec.execution.engines;
      for (const auto& engine : engines) {
        ExecutionOptions ex;
        ex.engines = engines_;
        ex.engine = engine;
        ex.trials = spec.execution.trials;
        if (spec.execution.sigma >= 0) ex.sigma = spec.execution.sigma;
        ex.seed = spec.seed + kBenchExecutionSeedOffset;
        ex.threads = std::max(1, config.planner.threads);
        const auto report = executePlan(plan, config, loaded.km, ex);
        r.execution[engine] =
            ExecutionTally{report.trials, report.rules.successes, report.rules.failures, report.task.successes,
                           report.task.failures};
      }
    }
  } catch (const Error& e) {
    r.status = "error";
    r.solved = false;
    r.error = describe(e);
  } catch (const std::exception& e) {
    r.status = "error";
    r.solved = false;
    r.error = std::string("internal error: ") + e.what();
  }
  r.wallTime = secondsSince(start);
  return r;
}

void requireOutputDirectory(const std::string& outDir, bool mustExist, bool usesWorkers) {
  std::error_code ec;
  const fs::path dir(outDir);
  auto fail = [](const fs::path& path, const std::string& why) {
    return Error(Diagnostic{path.string(), 0, 0, "--out", why});
  };
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw fail(dir, "exists and is not a directory");
  } else if (mustExist) {
    throw fail(dir, "--report-only needs an existing results directory");
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw fail(dir, "cannot create the directory: " + ec.message());
  }
  if (::access(dir.c_str(), W_OK) != 0)
    throw fail(dir, std::string("is not writable: ") + std::strerror(errno));
  // The reports write logs/*.log; worker processes leave their rows and output in work/.
  std::vector<fs::path> subdirs = {dir / "logs"};
  if (usesWorkers && !mustExist) subdirs.push_back(dir / "work");
  for (const auto& sub : subdirs) {
    const bool present = fs::exists(fs::symlink_status(sub, ec));
    if (present && !fs::is_directory(sub, ec))
      throw fail(sub,
                 std::string(fs::exists(sub, ec) ? "is not a directory" : "is a dangling link") +
                     ", but the sweep writes its '" + sub.filename().string() +
                     "' directory here: remove it or choose another --out");
  }
  const fs::path db = dir / "benchmark.db";
  if (fs::is_directory(db, ec))
    throw fail(db,
               "is a directory, but the reports write the Planner Arena database to this "
               "file; remove it or choose another --out");
}

std::string csvPathFor(const std::string& outDir, const Shard& shard) {
  if (shard.isWhole()) return (fs::path(outDir) / "results.csv").string();
  return (fs::path(outDir) / ("results.shard-" + std::to_string(shard.index) + "-of-" +
                              std::to_string(shard.count) + ".csv"))
      .string();
}

namespace {

std::string selfExe(const std::string& fallback) {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fallback : p.string();
}

struct Child {
  pid_t pid = -1;
  RunSpec spec;
  std::string rowFile;
  std::string outputFile;
  std::chrono::steady_clock::time_point start;
};

pid_t spawnWorker(const std::vector<std::string>& argv, const std::string& outputFile) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The worker's chatter (planner progress, warnings) goes to a per-run file, kept for failures.
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, outputFile.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw Error(std::string("cannot start a worker process (") + args[0] +
                "): " + std::strerror(rc));
  return pid;
}

/// The last "error: ..." line of a worker's output (its last 64 KB), or "": a worker that ends
/// itself (a reasoning overrun exits 2) says why there, and the CSV row should say it too.
std::string lastErrorLine(const std::string& outputFile) {
  std::ifstream in(outputFile, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 65536);
  in.seekg(from);
  std::string line, found;
  while (std::getline(in, line))
    if (line.rfind("error: ", 0) == 0) found = line;
  if (found.size() > 500) found = found.substr(0, 500) + "...";
  return found;
}

RunResult crashResult(const RunSpec& spec, const std::string& why, double wall) {
  RunResult r = resultFor(spec);
  // The overrides are known without loading the run file; the rest of the parameters are not.
  for (const auto& [name, value] : spec.parameters) r.parameters[name] = value;
  r.status = "crash";
  r.error = why;
  r.wallTime = wall;
  return r;
}

void logLine(std::ostream* log, std::size_t done, std::size_t total, const RunResult& r) {
  if (!log) return;
  std::ostringstream line;
  line << "[" << done << "/" << total << "] " << r.id << ": " << r.status;
  if (r.status == "exact" || r.status == "approximate" || r.status == "timeout") {
    line.setf(std::ios::fixed);
    line.precision(2);
    line << " in " << r.planningTime << " s";
    for (const auto& [engine, t] : r.execution) {
      line << ", exec " << engine << " ";
      if (t.taskSuccesses >= 0) line << t.taskSuccesses << "/" << t.trials << " task, ";
      line << t.successes << "/" << t.trials << " rules";
      // The commonest failure reason says at a glance why a plan does not transfer.
      const auto& failures = t.taskSuccesses >= 0 ? t.taskFailures : t.failures;
      const auto top = std::max_element(failures.begin(), failures.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
      if (top != failures.end() && top->second > 0) line << " (" << top->first << " " << top->second << ")";
    }
  } else if (!r.error.empty()) {
    line << " (" << r.error << ")";
  }
  *log << line.str() << std::endl;
}

}  // namespace

namespace {
bool differs(double a, double b) { return std::abs(a - b) > 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

/// How row `r` differs from the run `s` of the sweep in what the sweep itself sets (engine,
/// planner, seed, time limit, overridden parameters, execution trials), or "" when it does not.
std::string recordedOtherwise(const RunResult& r, const RunSpec& s) {
  // The tables, logs and database group rows by these: an edited one would file the run under
  // an experiment or run file it was not made in.
  if (r.experiment != s.experiment) return "experiment " + r.experiment + " (the sweep: " + s.experiment + ")";
  if (r.run != s.runName) return "run " + r.run + " (the sweep: " + s.runName + ")";
  if (r.engine != s.engine) return "engine " + r.engine + " (the sweep: " + s.engine + ")";
  if (r.planner != s.planner) return "planner " + r.planner + " (the sweep: " + s.planner + ")";
  if (r.seed != s.seed) return "seed " + std::to_string(r.seed) + " (the sweep: " + std::to_string(s.seed) + ")";
  if (s.timeLimit > 0 && differs(r.timeLimit, s.timeLimit))
    return "time_limit " + std::to_string(r.timeLimit) + " (the sweep: " + std::to_string(s.timeLimit) + ")";
  for (const auto& [name, value] : s.parameters) {
    const auto p = r.parameters.find(name);
    if (p != r.parameters.end() && differs(p->second, value))
      return name + " " + std::to_string(p->second) + " (the sweep: " + std::to_string(value) + ")";
  }
  // A solved run was executed with the sweep's trial count in each execution engine.
  if (r.status == "exact" || r.status == "approximate")
    for (const auto& [engine, tally] : r.execution)
      if (tally.trials > 0 && s.execution.trials > 0 && tally.trials != s.execution.trials)
        return "execution.trials " + std::to_string(tally.trials) + " in " + engine + " (the sweep: " +
               std::to_string(s.execution.trials) + ")";
  // ... and in every engine the sweep executes in: a row kept from a sweep that executed in fewer
  // engines, or not at all, would never be executed in the others.
  if (r.status == "exact" && s.execution.trials > 0) {
    const auto engines = s.execution.engines.empty() ? std::vector<std::string>{s.engine} : s.execution.engines;
    for (const auto& engine : engines) {
      const auto t = r.execution.find(engine);
      if (t == r.execution.end() || t->second.trials == 0)
        return "no execution in " + engine + " (the sweep: execution.trials " + std::to_string(s.execution.trials) +
               " in it)";
    }
  }
  return "";
}
}  // namespace

namespace {
// A resumed sweep must be the one that wrote the rows: a row whose id the sweep still has but
// whose recorded engine, planner, seed, time limit or overridden parameters differ would be
// skipped as done and mixed into the tables as if it were this sweep's run.
void requireSameRuns(const CsvContents& contents, const std::vector<RunSpec>& specs,
                     const std::string& csvPath, std::ostream* log) {
  const std::vector<RunResult>& rows = contents.rows;
  std::map<std::string, const RunSpec*> byId;
  for (const auto& s : specs) byId[s.id] = &s;
  // A row records every parameter its run used, the run file's included: compare them all, so a
  // value edited in the run file, or an override dropped from the sweep, is seen too.
  std::map<std::string, std::optional<RunConfig>> runFiles;
  auto resolved = [&](const RunSpec& s) -> std::optional<RunConfig> {
    auto it = runFiles.find(s.runFile);
    if (it == runFiles.end()) {
      std::optional<RunConfig> run;
      try {
        run = loadRun(s.runFile);
      } catch (const Error&) {
        // Its runs will record the load error; the overrides are still compared below.
      }
      it = runFiles.emplace(s.runFile, std::move(run)).first;
    }
    if (!it->second) return std::nullopt;
    RunConfig run = *it->second;
    applyRunSpec(s, run);
    return run;
  };
  std::set<std::string> seen;
  std::size_t unknown = 0, duplicates = 0;
  std::vector<Diagnostic> problems;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const RunResult& r = rows[i];
    const int line = contents.origins[i].line;
    if (!seen.insert(r.id).second) ++duplicates;
    const auto it = byId.find(r.id);
    if (it == byId.end()) {
      ++unknown;
      continue;
    }
    const RunSpec& s = *it->second;
    std::string why = recordedOtherwise(r, s);
    {
      const std::optional<RunConfig> run = why.empty() ? resolved(s) : std::nullopt;
      if (run && !r.inputsHash.empty()) {
        const std::string now = inputsHash(*run);
        if (now != r.inputsHash)
          why = "other input files (inputs_hash " + r.inputsHash + ", now " + now + ": the run file " + s.runFile +
                ", its scene, URDF or knowledge files were edited)";
      }
      if (run && why.empty() && !r.scene.empty() && run->scene && r.scene != run->scene->name)
        why = "scene " + r.scene + " (the run file " + s.runFile + " names scene " + run->scene->name + ")";
      if (run && why.empty()) {
        if (r.status != "crash" && r.timeLimit > 0 && differs(r.timeLimit, run->planner.maxTime))
          why = "time_limit " + std::to_string(r.timeLimit) + " (now " + std::to_string(run->planner.maxTime) + ")";
        for (const auto& [name, value] : effectiveParameters(*run)) {
          if (!why.empty()) break;
          const auto p = r.parameters.find(name);
          if (p != r.parameters.end() && differs(p->second, value))
            why = name + " " + std::to_string(p->second) + " (now " + std::to_string(value) +
                  ", from the sweep or its run file " + s.runFile + ")";
        }
      }
    }
    if (!why.empty() && problems.size() < 5)
      problems.push_back(Diagnostic{csvPath, line, 0, "--resume",
                                    "run " + r.id + " was recorded with " + why +
                                        "; the sweep or its run file changed since: use a new --out"});
  }
  if (!problems.empty()) throw Error(std::move(problems));
  if (log && (unknown || duplicates))
    *log << "resume: " << csvPath << " has " << unknown << " rows of runs this sweep does not have and "
         << duplicates << " repeated rows; they stay in the CSV" << std::endl;
}
}  // namespace

namespace {
// A CSV written before a parameter's column reads its rows back with the value from before
// (SweepParameter::before): a run of this sweep at another value could not be told apart there.
void requireRecordable(const std::vector<std::string>& header, const std::vector<RunSpec>& specs,
                       const std::string& csvPath) {
  std::map<std::string, std::optional<RunConfig>> runFiles;
  for (const auto& p : sweepParameters()) {
    if (!p.later() || std::find(header.begin(), header.end(), p.name) != header.end()) continue;
    for (const RunSpec& s : specs) {
      auto it = runFiles.find(s.runFile);
      if (it == runFiles.end()) {
        std::optional<RunConfig> run;
        try {
          run = loadRun(s.runFile);
        } catch (const std::exception&) {
          // The run records its load error, with no parameters.
        }
        it = runFiles.emplace(s.runFile, std::move(run)).first;
      }
      if (!it->second) continue;
      RunConfig run = *it->second;
      applyRunSpec(s, run);
      const double value = effectiveParameters(run).at(p.name);
      if (value != p.before)
        throw Error(Diagnostic{csvPath, 1, 0, "--resume",
                               "written before the " + std::string(p.name) + " column (its runs used " +
                                   formatNumber(p.before) + "), and run " + s.id + " uses " + formatNumber(value) +
                                   ": use a new --out"});
    }
  }
}
}  // namespace

SweepOutcome runSweep(const SweepSpec& sweep, const SweepOptions& options, RunContext& context) {
  SweepOutcome outcome;
  // The selection is checked first: a run --only names wrongly must not leave an empty CSV.
  auto selected = options.shard.select(sweep.expand());
  if (!options.only.empty()) {
    std::set<std::string> all;
    for (const auto& r : sweep.expand()) all.insert(r.id);
    for (const auto& id : options.only)
      if (!all.count(id))
        throw Error(
            Diagnostic{sweep.sourcePath, 0, 0, "--only", "the sweep has no run '" + id + "'"});
    selected.erase(std::remove_if(selected.begin(), selected.end(),
                                  [&](const RunSpec& r) { return !options.only.count(r.id); }),
                   selected.end());
    if (selected.size() != options.only.size())
      throw Error(Diagnostic{sweep.sourcePath, 0, 0, "--only",
                             "a run given to --only belongs to another shard than --shard " +
                                 std::to_string(options.shard.index) + "/" + std::to_string(options.shard.count) +
                                 "; run it without --shard or with its own"});
  }
  requireOutputDirectory(options.outDir, false, options.jobs > 1 || options.isolate);
  outcome.csvPath = csvPathFor(options.outDir, options.shard);
  const auto header = csvHeader(sweep.executionEngines());

  std::set<std::string> done;
  std::error_code ec;
  if (fs::exists(outcome.csvPath, ec) && fs::file_size(outcome.csvPath, ec) > 0) {
    if (!options.resume)
      throw Error(Diagnostic{
          outcome.csvPath, 0, 0, "--resume",
          "results already exist; pass --resume to continue this sweep or choose another --out"});
    const CsvContents contents = readResultsCsv({outcome.csvPath});
    done = finishedIds(contents.rows);
    requireSameRuns(contents, sweep.expand(), outcome.csvPath, options.log);
  }
  CsvAppender csv(outcome.csvPath, header);

  requireRecordable(csv.header(), selected, outcome.csvPath);
  outcome.selected = selected.size();
  std::deque<RunSpec> pending;
  for (const auto& r : selected) {
    if (done.count(r.id))
      ++outcome.skipped;
    else
      pending.push_back(r);
  }
  const std::size_t total = pending.size();
  if (options.log && outcome.skipped > 0)
    *options.log << "resuming: " << outcome.skipped << " of " << selected.size()
                 << " runs already done" << std::endl;

  auto record = [&](const RunResult& r) {
    csv.append(r);
    ++outcome.ran;
    if (r.status == "error" || r.status == "crash") ++outcome.failed;
    logLine(options.log, outcome.ran, total, r);
  };

  if (options.jobs <= 1 && !options.isolate) {
    for (const auto& spec : pending) record(context.run(spec));
    return outcome;
  }

  if (options.workerArgv.empty()) throw Error("runSweep: worker processes need the worker command line");
  const fs::path work = fs::path(options.outDir) / "work";
  fs::create_directories(work, ec);
  if (ec)
    throw Error(Diagnostic{work.string(), 0, 0, "--out",
                           "cannot create the workers' directory: " + ec.message()});
  std::vector<std::string> base = options.workerArgv;
  // "/proc/self/exe" names this binary; resolve it here, before the exec replaces "self".
  if (base[0] == "/proc/self/exe") base[0] = selfExe(base[0]);
  std::vector<Child> running;
  while (!pending.empty() || !running.empty()) {
    while (!pending.empty() && static_cast<int>(running.size()) < options.jobs) {
      Child c;
      c.spec = pending.front();
      pending.pop_front();
      const auto stem = "run-" + std::to_string(c.spec.index);
      c.rowFile = (work / (stem + ".row.csv")).string();
      c.outputFile = (work / (stem + ".out")).string();
      fs::remove(c.rowFile, ec);
      auto argv = base;
      argv.insert(argv.end(), {"--worker", c.spec.id, "--worker-out", c.rowFile});
      c.start = std::chrono::steady_clock::now();
      c.pid = spawnWorker(argv, c.outputFile);
      running.push_back(std::move(c));
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("waitpid failed: ") + std::strerror(errno));
    }
    auto it =
        std::find_if(running.begin(), running.end(), [&](const Child& c) { return c.pid == pid; });
    if (it == running.end()) continue;  // not one of ours
    Child c = std::move(*it);
    running.erase(it);
    const double wall = secondsSince(c.start);
    RunResult result;
    bool ok = false;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(c.rowFile, ec)) {
      try {
        auto rows = readResultsCsv({c.rowFile}).rows;
        if (rows.size() == 1 && rows[0].id == c.spec.id) {
          result = std::move(rows[0]);
          ok = true;
        }
      } catch (const Error&) {
      }
    }
    if (!ok) {
      std::string why = WIFSIGNALED(status)
                            ? "worker killed by signal " + std::to_string(WTERMSIG(status))
                            : "worker exited with status " + std::to_string(WEXITSTATUS(status));
      const std::string said = lastErrorLine(c.outputFile);
      if (!said.empty()) why += " (" + said + ")";
      result = crashResult(c.spec, why + "; its output is in " + c.outputFile, wall);
    } else {
      fs::remove(c.outputFile, ec);
    }
    fs::remove(c.rowFile, ec);
    record(result);
  }
  fs::remove(work, ec);  // only succeeds when empty (no failed run left its output)
  return outcome;
}

void runWorker(const SweepSpec& sweep, const std::string& id, const std::string& outFile,
               RunContext& context) {
  for (const auto& spec : sweep.expand()) {
    if (spec.id != id) continue;
    const auto result = context.run(spec);
    const auto header = csvHeader(sweep.executionEngines());
    std::string text;
    for (std::size_t i = 0; i < header.size(); ++i) text += (i ? "," : "") + header[i];
    text += "\n" + formatCsvRow(result, header) + "\n";
    writeFileAtomically(outFile, text);
    return;
  }
  throw Error(Diagnostic{sweep.sourcePath, 0, 0, "--worker", "the sweep has no run '" + id + "'"});
}

namespace {

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Quotes an argument for /bin/sh.
std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

}  // namespace

namespace {

std::string where(const CsvRowOrigin& o) { return o.path + ":" + std::to_string(o.line); }

/// The rows the reports are built from, by index into `contents`: one per run of the sweep. Rows
/// the reports would otherwise mix in are left out, each kind with a warning: rows of runs the
/// sweep does not have (an experiment since removed), rows recorded with another engine, planner,
/// seed or override than the sweep's run of that id, and repeats of an id (the first row read
/// is reported; a repeat with other results is named, since either could be the one meant).
std::vector<std::size_t> reportedRows(const SweepSpec& sweep, const CsvContents& contents, std::ostream* log) {
  std::map<std::string, RunSpec> byId;
  for (auto& s : sweep.expand()) byId.emplace(s.id, s);
  std::map<std::string, std::size_t> first;
  std::vector<std::size_t> kept;
  std::vector<std::string> unknown, otherwise, conflicting;
  std::size_t repeats = 0;
  for (std::size_t i = 0; i < contents.rows.size(); ++i) {
    const RunResult& r = contents.rows[i];
    const CsvRowOrigin& o = contents.origins[i];
    const auto spec = byId.find(r.id);
    if (spec == byId.end()) {
      unknown.push_back(where(o) + " (" + r.id + ")");
      continue;
    }
    if (const std::string why = recordedOtherwise(r, spec->second); !why.empty()) {
      otherwise.push_back(where(o) + ": run " + r.id + " was recorded with " + why);
      continue;
    }
    const auto [it, isFirst] = first.emplace(r.id, i);
    if (isFirst) {
      kept.push_back(i);
      continue;
    }
    ++repeats;
    const CsvRowOrigin& earlier = contents.origins[it->second];
    if (earlier.text != o.text)
      conflicting.push_back(where(o) + " repeats run " + r.id + " of " + where(earlier) + " with other results");
  }
  if (log) {
    auto list = [&](const std::vector<std::string>& items) {
      for (std::size_t k = 0; k < items.size() && k < 5; ++k) *log << "  " << items[k] << "\n";
      if (items.size() > 5) *log << "  ... and " << items.size() - 5 << " more\n";
    };
    if (!unknown.empty()) {
      *log << "warning: " << unknown.size() << " row(s) of runs sweep '" << sweep.name
           << "' does not have are not reported:\n";
      list(unknown);
    }
    if (!otherwise.empty()) {
      *log << "warning: " << otherwise.size()
           << " row(s) recorded otherwise than the sweep's run of that id are not reported:\n";
      list(otherwise);
    }
    if (!conflicting.empty()) {
      *log << "warning: " << conflicting.size() << " of " << repeats
           << " repeated row(s) differ from the first row of their run, which is the one reported:\n";
      list(conflicting);
    }
    *log << std::flush;
  }
  return kept;
}

}  // namespace

ReportOptions defaultReportOptions() {
  ReportOptions o;
#ifdef KPMP_BENCH_PYTHON
  o.python = KPMP_BENCH_PYTHON;
#endif
#ifdef KPMP_BENCH_PLOTS
  o.plotsScript = KPMP_BENCH_PLOTS;
#endif
  if (const char* p = std::getenv("KPMP_PYTHON")) o.python = p;
  if (const char* p = std::getenv("KPMP_PLOTS_SCRIPT")) o.plotsScript = p;
  std::error_code ec;
  if (!o.plotsScript.empty() && !fs::exists(o.plotsScript, ec)) o.plotsScript.clear();
  return o;
}

ReportOutcome writeReports(const SweepSpec& sweep, const std::string& outDir,
                           const ReportOptions& options) {
  ReportOutcome outcome;
  requireOutputDirectory(outDir, true, false);
  std::vector<std::string> csvs;
  for (const auto& entry : fs::directory_iterator(outDir)) {
    const auto name = entry.path().filename().string();
    // Not only regular files: a FIFO named results.csv is refused when read, not passed over.
    if (name.rfind("results", 0) != 0 || entry.path().extension() != ".csv") continue;
    if (entry.is_directory())
      throw Error(Diagnostic{entry.path().string(), 0, 0, "--out",
                             "is a directory, but the reports read the results CSVs (results*.csv) here: remove it "
                             "or choose another --out"});
    csvs.push_back(entry.path().string());
  }
  std::sort(csvs.begin(), csvs.end());
  if (csvs.empty()) throw Error(Diagnostic{outDir, 0, 0, "--out", "no results*.csv to report on"});
  auto contents = readResultsCsv(csvs);
  if (contents.tornTail && options.log)
    *options.log << "warning: " << csvs.back()
                 << " ends in a line without its newline (a run cut mid-write, or not a kpmp CSV); that line is not "
                    "reported\n";
  const std::vector<std::size_t> kept = reportedRows(sweep, contents, options.log);
  std::vector<RunResult> rows;
  for (const std::size_t i : kept) rows.push_back(contents.rows[i]);
  std::sort(rows.begin(), rows.end(), [](const RunResult& a, const RunResult& b) {
    return a.index != b.index ? a.index < b.index : a.id < b.id;
  });
  outcome.rows = rows.size();
  if (judgeByRulesIfMixed(rows) && options.log)
    *options.log << "warning: some runs were executed before the task judge was recorded; every execution is "
                    "reported as judged by every planning rule\n";

  const fs::path logDir = fs::path(outDir) / "logs";
  {
    std::error_code ec;
    fs::create_directories(logDir, ec);
    if (ec)
      throw Error(Diagnostic{logDir.string(), 0, 0, "--out",
                             "cannot create the log directory: " + ec.message()});
  }
  std::set<std::string> written;
  for (const auto& e : buildExperiments(sweep.name, rows, hostName(), cpuInfo(), isoNow())) {
    const auto path = (logDir / logFileName(e)).string();
    writeFileAtomically(path, formatOmplLog(e));
    written.insert(path);
    outcome.logs.push_back(path);
  }
  // Logs of configurations no longer in the results would pollute the database.
  for (const auto& entry : fs::directory_iterator(logDir))
    if (entry.path().extension() == ".log" && !written.count(entry.path().string()))
      fs::remove(entry.path());
  outcome.database = (fs::path(outDir) / "benchmark.db").string();
  if (!outcome.logs.empty()) convertLogsToDatabase(outcome.logs, outcome.database);

  if (!options.plotsScript.empty()) {
    std::string cmd = shellQuote(options.python) + " " + shellQuote(options.plotsScript) +
                      " --out " + shellQuote(outDir) + " --name " + shellQuote(sweep.name);
    if (!sweep.description.empty()) cmd += " --note " + shellQuote(sweep.description);
    // plots.py reads the CSVs itself; it is told which rows the logs and database report (the
    // file stays beside the logs: which row of which CSV each report holds).
    std::string rowsText;
    for (const std::size_t i : kept)
      rowsText += contents.origins[i].path + "\t" + std::to_string(contents.origins[i].line) + "\n";
    const std::string rowsFile = (logDir / "reported_rows.tsv").string();
    writeFileAtomically(rowsFile, rowsText, "--out");
    cmd += " --rows " + shellQuote(rowsFile);
    for (const auto& c : csvs) cmd += " " + shellQuote(c);
    if (options.log) *options.log << "plots: " << cmd << std::endl;
    const int rc = std::system(cmd.c_str());
    outcome.plotted = rc == 0;
    if (!outcome.plotted && options.log)
      *options.log << "warning: plots.py failed (status " << rc
                   << "); the CSV, logs and database are complete" << std::endl;
  }
  return outcome;
}

}  // namespace kpmp::bench
