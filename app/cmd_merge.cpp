// `navmc merge -o OUT.h5 SHARD.h5... [--force] [--allow-mixed-builds] [--quiet]`: one campaign
// file from the shard files of `navmc run --shard K/N` (montecarlo/include/navmc/montecarlo/merge.hpp).
//
// Exit codes: 0 merged; 2 the inputs are not one campaign of one build covering every run exactly
// once, or bad command line (nothing written); 1 runtime error.
#include "commands.hpp"

#include "navmc/montecarlo/merge.hpp"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace navmc::app {

void add_merge_command(CLI::App& app, CommandAction& action) {
  auto opt = std::make_shared<mc::MergeOptions>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand(
      "merge", "Merge shard files (navmc run --shard K/N) into one campaign file, identical to a single-process run");
  sub->add_option("inputs", opt->inputs, "Shard files (every run of the campaign exactly once)")->required();
  sub->add_option("-o,--output", opt->output_path, "Output HDF5 file")->required();
  sub->add_flag("--force", opt->force, "Overwrite an existing output file");
  sub->add_flag("--allow-mixed-builds", opt->allow_mixed_builds,
                "Merge files written by different navmc builds (the output lists them in mixed_builds)");
  sub->add_flag("-q,--quiet", *quiet, "No progress line");
  sub->footer(
      "The shards must come from the same campaign text, input files and navmc build, and hold every\n"
      "(cell, run) exactly once; a refused merge names the differing attribute or the missing and\n"
      "duplicated runs and writes nothing.\n"
      "Exit codes: 0 merged, 2 inputs refused or bad command line, 1 runtime error.");
  sub->callback([opt, quiet, &action] {
    action = [opt, quiet] {
      opt->progress = (!*quiet && isatty(STDERR_FILENO)) ? stderr : nullptr;
      const mc::MergeOutcome out = mc::merge_campaign_files(*opt);
      std::printf("merged %llu runs of %zu cells from %zu files -> %s%s\n", static_cast<unsigned long long>(out.runs),
                  out.cells, opt->inputs.size(), opt->output_path.c_str(),
                  out.mixed_builds.empty() ? "" : " (MIXED BUILDS: see the root attribute mixed_builds)");
      return 0;
    };
  });
}

}  // namespace navmc::app
