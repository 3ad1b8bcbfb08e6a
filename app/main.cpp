// navmc command-line program: one subcommand per job. Library code never exits; only this file
// turns errors into exit codes.
#include "navmc/config/toml_table.hpp"
#include "navmc/run/run_summary.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"
#include "navmc/version.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <string>

namespace {

int cmd_simulate(const std::string& scenario_file, long long seed, unsigned run_index) {
  navmc::Scenario sc = scenario_file.empty() ? navmc::default_scenario()
                                             : navmc::parse_scenario_file(scenario_file);
  if (seed >= 0) sc.seed = static_cast<std::uint64_t>(seed);
  const navmc::PreparedScenario prep = navmc::prepare_scenario(sc);
  const navmc::RunResult run = navmc::run_single(prep, run_index);
  std::fputs(navmc::format_run_summary(prep, run).c_str(), stdout);
  return run.status == navmc::RunStatus::kOk ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"navmc — Monte Carlo performance analysis of tightly coupled GPS/INS navigation"};
  app.set_version_flag("--version", fmt::format("navmc {} ({})", navmc::kVersion, navmc::kGitRevision));
  app.require_subcommand(1);

  std::string scenario_file;
  long long seed = -1;
  unsigned run_index = 0;
  CLI::App* sim = app.add_subcommand(
      "simulate", "Run one seeded trajectory through the filter and print an error summary");
  sim->add_option("scenario", scenario_file,
                  "Scenario TOML file (default: the built-in 10-minute flight with a 30 s outage)")
      ->check(CLI::ExistingFile);
  sim->add_option("--seed", seed, "Campaign seed (overrides the scenario's `seed`)");
  sim->add_option("--run", run_index, "Run index: selects the random streams of this run");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*sim) return cmd_simulate(scenario_file, seed, run_index);
  } catch (const navmc::ConfigError& e) {
    fmt::print(stderr, "navmc: configuration error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "navmc: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
