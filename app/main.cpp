// navmc command-line program. Library code never exits; only this file turns errors into exit
// codes (see commands.hpp).
#include "commands.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/version.hpp"

#include <fmt/format.h>

#include <exception>

int main(int argc, char** argv) {
  // HDF5's own error-stack printing off for the whole program: every failure reaches the user as
  // one message from navmc (with HDF5's innermost reason), not as pages of library diagnostics.
  const navmc::mc::h5::QuietErrors quiet_hdf5;
  CLI::App app{"navmc — Monte Carlo performance analysis of tightly coupled GPS/INS navigation"};
  app.set_version_flag("--version", fmt::format("navmc {} ({})", navmc::kVersion, navmc::kGitRevision));
  app.require_subcommand(1);
  navmc::app::CommandAction action;
  navmc::app::add_simulate_command(app, action);
  navmc::app::add_run_command(app, action);
  navmc::app::add_merge_command(app, action);
  navmc::app::add_analyze_command(app, action);
  navmc::app::add_check_command(app, action);
  navmc::app::add_characterize_command(app, action);
  navmc::app::add_export_rinex_command(app, action);
  navmc::app::add_lincov_command(app, action);
  navmc::app::add_budget_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; every real command-line error is bad
    // input and exits 2, like a bad configuration file.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    fmt::print(stderr, "navmc: command line: {}\nRun 'navmc --help' or 'navmc SUBCOMMAND --help' for usage.\n",
               e.what());
    return 2;
  }
  try {
    return action ? action() : 0;
  } catch (const navmc::ConfigError& e) {
    fmt::print(stderr, "navmc: configuration error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "navmc: error: {}\n", e.what());
    return 1;
  }
}
