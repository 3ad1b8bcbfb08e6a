// `navmc run CAMPAIGN.toml -o OUT.h5 [--threads N] [--runs N] [--resume | --force] [--quiet]`:
// a Monte Carlo campaign into an HDF5 file (montecarlo/SCHEMA.md).
//
// Exit codes: 0 every run complete and ok; 3 complete but some runs diverged or failed;
// 2 bad campaign / command line (nothing written); 1 runtime error; 128 + signal number
// (130 SIGINT, 143 SIGTERM) when stopped by a signal — the file is closed valid and
// `--resume` continues it.
#include "cli_checks.hpp"
#include "commands.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

namespace navmc::app {
namespace {

// Signal handlers may only touch lock-free atomics: the campaign polls this flag.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

extern "C" void on_stop_signal(int sig) {
  if (g_stop.load()) {  // second signal: give up at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

void add_run_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string campaign_file;
    std::string output;
    int threads = 0;
    long long runs = 0;
    bool resume = false;
    bool force = false;
    bool quiet = false;
    std::string shard;
    bool allow_mixed_builds = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a Monte Carlo campaign (base scenario x factor grid x N seeded runs) into HDF5");
  sub->add_option("campaign", opt->campaign_file, "Campaign TOML file (see montecarlo/campaigns/)")
      ->required();
  sub->add_option("-o,--output", opt->output, "Output HDF5 file (schema: montecarlo/SCHEMA.md)")
      ->required();
  sub->add_option("--threads", opt->threads, "Worker threads (default: all cores)")
      ->check(positive_integer(4096, "worker threads"));
  CLI::Option* runs = sub->add_option("--runs", opt->runs, "Runs per cell (overrides the campaign's `runs`)")
      ->check(positive_integer(mc::kMaxRunsPerCell, "runs per cell"));
  CLI::Option* resume =
      sub->add_flag("--resume", opt->resume, "Continue an interrupted campaign in OUT.h5");
  sub->add_flag("--force", opt->force, "Overwrite an existing OUT.h5")->excludes(resume);
  sub->add_option("--shard", opt->shard,
                  "Run only shard K of N (K/N): blocks of runs dealt out in turn; merge the N files with "
                  "`navmc merge`");
  sub->add_flag("--allow-mixed-builds", opt->allow_mixed_builds,
                "With --resume: continue a file written by another navmc build (recorded in the file)");
  sub->add_flag("-q,--quiet", opt->quiet,
                "No header (size estimate), progress line (ETA) or wall-time estimate line after 10 s; the "
                "final summary is still printed");
  sub->footer(
      "While it runs, the session holds OUT.h5.lock: another `navmc run` on the same OUT.h5 exits\n"
      "with code 2. OUT.h5 can be read meanwhile in SWMR mode (h5py: swmr=True). Ctrl-C/SIGTERM\n"
      "close it as 'interrupted'; --resume continues it with bitwise the same results.\n"
      "Exit codes: 0 complete and every run ok, 3 complete with diverged/failed runs, 2 bad input or\n"
      "file in use (nothing written), 1 runtime error, 130/143 stopped by SIGINT/SIGTERM.\n"
      "Record cost: `[record] every_n_imu_steps = 1` (IMU-rate records, for short runs) at 100 Hz\n"
      "takes about 100 kB per run-second uncompressed in store = \"full\" (330 kB with full_covariance);\n"
      "the header before the runs gives the campaign's estimate.");
  sub->callback([opt, runs, &action] {
    const bool runs_given = runs->count() > 0;
    action = [opt, runs_given] {
      mc::Campaign campaign = mc::parse_campaign_file(opt->campaign_file);
      if (runs_given) campaign.runs = static_cast<std::uint32_t>(opt->runs);
      for (const mc::Cell& cell : campaign.cells)
        for (const std::string& w : scenario_warnings(cell.scenario))
          std::fprintf(stderr, "navmc run: warning: cell '%s': %s\n", cell.name.c_str(), w.c_str());
      mc::RunOptions ro;
      ro.output_path = opt->output;
      ro.threads = opt->threads;
      ro.resume = opt->resume;
      ro.force = opt->force;
      if (!opt->shard.empty()) ro.selection = mc::RunSelection::parse(opt->shard);
      ro.allow_mixed_builds = opt->allow_mixed_builds;
      ro.stop = &g_stop;
      ro.progress = (!opt->quiet && isatty(STDERR_FILENO)) ? stderr : nullptr;
      ro.header = opt->quiet ? nullptr : stderr;  // with the size estimate, once the campaign is checked
      install_stop_handlers();
      const mc::CampaignOutcome out = mc::run_campaign(campaign, ro);
      std::fputs(mc::format_summary(out).c_str(), stdout);
      std::fflush(stdout);
      if (!out.complete && g_stop.load()) return 128 + g_signal.load();
      if (!out.complete) return 1;
      return out.diverged() + out.failed() > 0 ? 3 : 0;
    };
  });
}

}  // namespace navmc::app
