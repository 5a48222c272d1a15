// kpmp: knowledge-oriented physics-based motion planning, command line.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "apps/kpmp/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"kpmp: knowledge-oriented, physics-based kinodynamic motion planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "kpmp 0.1.0");

  std::vector<std::pair<CLI::App*, kpmp::cli::CommandRunner>> commands;
  auto add = [&](kpmp::cli::CommandRunner (*adder)(CLI::App&)) {
    const auto before = app.get_subcommands({}).size();
    auto runner = adder(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) commands.emplace_back(subs.back(), std::move(runner));
  };
  add(&kpmp::cli::addCheckCommand);
#ifdef KPMP_CLI_SIMULATE
  add(&kpmp::cli::addSimulateCommand);
#endif
#ifdef KPMP_CLI_KNOWLEDGE
  add(&kpmp::cli::addKnowledgeCommand);
#endif
#ifdef KPMP_CLI_PLAN
  add(&kpmp::cli::addPlanCommand);
  add(&kpmp::cli::addExecuteCommand);
#endif
#ifdef KPMP_CLI_BENCH
  add(&kpmp::cli::addBenchCommand);
#endif

  // CLI11 says only "A subcommand is required" for a misspelt one.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto& [sub, run] : commands) {
      known = known || sub->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "error: <command line>: unknown command '" << argv[1] << "'; kpmp's commands are " << names
                << " (kpmp --help)\n";
      return kpmp::kExitBadInput;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // --help and --version are successes; every other parse problem is bad input.
    return code == 0 ? kpmp::kExitOk : kpmp::kExitBadInput;
  }

  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const kpmp::Error& e) {
    for (const auto& d : e.diagnostics()) std::cerr << "error: " << d.format() << '\n';
    return kpmp::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return kpmp::kExitFailure;
  }
  return kpmp::kExitFailure;
}
