// `navmc simulate [SCENARIO]`: one seeded run and its error summary.
#include "commands.hpp"

#include "navmc/run/run_summary.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

#include <cstdio>
#include <memory>
#include <string>

namespace navmc::app {

void add_simulate_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string scenario_file;
    long long seed = -1;
    unsigned run_index = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Run one seeded trajectory through the filter and print its error summary");
  sub->add_option("scenario", opt->scenario_file,
                  "Scenario TOML file (default: the built-in 6-minute flight with a 30 s outage)")
      ->check(CLI::ExistingFile);
  sub->add_option("--seed", opt->seed, "Campaign seed (overrides the scenario's `seed`)");
  sub->add_option("--run", opt->run_index, "Run index: selects this run's random streams");
  sub->callback([opt, &action] {
    action = [opt] {
      Scenario sc = opt->scenario_file.empty() ? default_scenario()
                                               : parse_scenario_file(opt->scenario_file);
      if (opt->seed >= 0) sc.seed = static_cast<std::uint64_t>(opt->seed);
      const PreparedScenario prep = prepare_scenario(sc);
      const RunResult run = run_single(prep, opt->run_index);
      std::fputs(format_run_summary(prep, run).c_str(), stdout);
      return run.status == RunStatus::kOk ? 0 : 3;
    };
  });
}

}  // namespace navmc::app
