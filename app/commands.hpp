#pragma once
// Subcommands of the navmc program. Each add_*_command registers its subcommand on `app`; when
// that subcommand is selected on the command line, its callback stores in `action` the work to
// run after parsing (so errors are reported by main, with exit codes, never by library code).
//
// Exit codes: 0 success, 1 runtime error, 2 configuration / input error, 3 job finished but a
// run diverged or a check failed (each command documents its own meaning of 3); `check` adds
// 4 (nothing to test / no verdict) and 5 (incomplete file), see its --help.

#include <CLI/CLI.hpp>

#include <functional>

namespace navmc::app {

using CommandAction = std::function<int()>;

void add_simulate_command(CLI::App& app, CommandAction& action);      // cmd_simulate.cpp
void add_run_command(CLI::App& app, CommandAction& action);           // cmd_run.cpp
void add_merge_command(CLI::App& app, CommandAction& action);         // cmd_merge.cpp
void add_characterize_command(CLI::App& app, CommandAction& action);  // cmd_characterize.cpp
void add_export_rinex_command(CLI::App& app, CommandAction& action);  // cmd_export_rinex.cpp
void add_analyze_command(CLI::App& app, CommandAction& action);       // cmd_analyze.cpp
void add_check_command(CLI::App& app, CommandAction& action);         // cmd_analyze.cpp
void add_lincov_command(CLI::App& app, CommandAction& action);        // cmd_lincov.cpp
void add_budget_command(CLI::App& app, CommandAction& action);        // cmd_budget.cpp

}  // namespace navmc::app
