// OMPL benchmark logs (the text format of ompl::tools::Benchmark::saveResultsToStream, OMPL 1.5)
// from sweep results, and their conversion into a SQLite database in Planner Arena's schema (the
// one ompl_benchmark_statistics.py builds: experiments, plannerConfigs, runs, progress, enums).
//
// Mapping: one log = one OMPL "experiment" = one (experiment, run file, plan engine, varied
// values) of the sweep; its planners are the sweep's planners; each planner's runs are the seeds.
// Sweep values become experiment parameters (columns of `experiments` in the database); execution
// success becomes per-run properties ("execution success REAL" over all execution engines and
// "execution success <engine> REAL" per engine).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "bench/results.h"

namespace kpmp::bench {

/// One experiment as ompl::tools::Benchmark::CompleteExperiment holds it, reduced to what kpmp
/// fills. Properties are "name TYPE" -> value text, TYPE one of BOOLEAN INTEGER REAL ENUM TEXT.
struct OmplExperiment {
  std::string name;  ///< no blanks (OMPL's reader keeps only the last word)
  std::map<std::string, std::string> parameters;  ///< "name TYPE" -> value
  std::string host;
  std::string startTime;  ///< ISO 8601
  std::string setupInfo;
  std::string cpuInfo;
  unsigned long seed = 0;
  double maxTime = 0.0;
  double maxMem = 0.0;
  unsigned runCount = 0;
  double totalDuration = 0.0;
  struct Planner {
    std::string name;
    std::map<std::string, std::string> common;
    std::vector<std::map<std::string, std::string>> runs;
  };
  std::vector<Planner> planners;
};

/// The OMPL planner status names, index = ompl::base::PlannerStatus::StatusType (the "status"
/// enum of every log).
const std::vector<std::string>& plannerStatusNames();

/// The OMPL experiment a run belongs to: "<sweep>.<experiment>.<run>.<engine>[.<varied>]", where
/// <varied> is the id's "name=value,..." segment. Every planner of that configuration shares it.
std::string omplExperimentName(const std::string& sweepName, const std::string& experiment,
                               const std::string& run, const std::string& engine,
                               const std::string& id);

/// Groups results into experiments (sorted by name; runs within a planner by seed, so the output
/// does not depend on the order runs finished). `sweepName` prefixes every experiment name.
/// `startTime` (ISO 8601) is written as every log's start time.
std::vector<OmplExperiment> buildExperiments(const std::string& sweepName,
                                             const std::vector<RunResult>& results,
                                             const std::string& host, const std::string& cpuInfo,
                                             const std::string& startTime);

/// The log text, byte-compatible with what OMPL 1.5's Benchmark writes.
std::string formatOmplLog(const OmplExperiment& experiment);

/// File name (no directory) for an experiment's log: its name with unsafe characters replaced.
std::string logFileName(const OmplExperiment& experiment);

/// Parses OMPL log files and stores them in a new SQLite database at `dbPath` (replacing it
/// atomically). Throws Error naming file:line for a malformed log.
void convertLogsToDatabase(const std::vector<std::string>& logPaths, const std::string& dbPath);

/// This machine's host name and a short CPU description (model name, core count).
std::string hostName();
std::string cpuInfo();

}  // namespace kpmp::bench
