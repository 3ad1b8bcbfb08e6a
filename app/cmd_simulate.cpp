// `navmc simulate [SCENARIO]`: one seeded run and its error summary.
#include "cli_checks.hpp"
#include "commands.hpp"

#include "navmc/run/run_summary.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

#include <cstdio>
#include <limits>
#include <memory>
#include <string>

namespace navmc::app {

void add_simulate_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string scenario_file;
    long long seed = 0;
    unsigned run_index = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Run one seeded trajectory through the filter and print its error summary");
  sub->add_option("scenario", opt->scenario_file,
                  "Scenario TOML file (default: the built-in 6-minute flight with a 30 s outage)")
      ->check(CLI::ExistingFile);
  CLI::Option* seed = sub->add_option("--seed", opt->seed, "Campaign seed (overrides the scenario's `seed`)")
      ->check(integer_in(std::numeric_limits<long long>::max(), "campaign seed"));
  sub->add_option("--run", opt->run_index, "Run index: selects this run's random streams")
      ->check(integer_in(4294967295LL, "run index"));
  sub->callback([opt, seed, &action] {
    const bool seed_given = seed->count() > 0;
    action = [opt, seed_given] {
      Scenario sc = opt->scenario_file.empty() ? default_scenario()
                                               : parse_scenario_file(opt->scenario_file);
      if (seed_given) sc.seed = static_cast<std::uint64_t>(opt->seed);
      for (const std::string& w : sc.warnings) std::fprintf(stderr, "navmc simulate: warning: %s\n", w.c_str());
      const PreparedScenario prep = prepare_scenario(sc);
      const RunResult run = run_single(prep, opt->run_index);
      std::fputs(format_run_summary(prep, run).c_str(), stdout);
      return run.status == RunStatus::kOk ? 0 : 3;
    };
  });
}

}  // namespace navmc::app
