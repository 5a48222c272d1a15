// Each kpmp subcommand lives in its own cmd_<name>.cpp and registers itself with main().
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace kpmp::cli {

/// Runs the parsed subcommand and returns the process exit code (core/error.h ExitCode).
/// May throw kpmp::Error for bad input; main() prints it and exits 2.
using CommandRunner = std::function<int()>;

CommandRunner addCheckCommand(CLI::App& app);
CommandRunner addSimulateCommand(CLI::App& app);
CommandRunner addKnowledgeCommand(CLI::App& app);
CommandRunner addPlanCommand(CLI::App& app);
CommandRunner addExecuteCommand(CLI::App& app);
CommandRunner addBenchCommand(CLI::App& app);

}  // namespace kpmp::cli
