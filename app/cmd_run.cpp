// `navmc run CAMPAIGN.toml -o OUT.h5 [--threads N] [--runs N] [--resume | --force] [--quiet]`:
// a Monte Carlo campaign into an HDF5 file (montecarlo/SCHEMA.md). Started by an MPI launcher
// (`mpirun -n P navmc run ...`, NAVMC_MPI builds) it runs one campaign over the P ranks
// (montecarlo/include/navmc/montecarlo/mpi_campaign.hpp); rank 0 writes the file and reports.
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
#ifdef NAVMC_HAVE_MPI
#include "navmc/montecarlo/mpi_campaign.hpp"
#endif

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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

// The ranks of the MPI job this process was started in, from the launcher's environment (Open MPI,
// PMI/Slurm); 1 when it was not started by an MPI launcher, so a plain `navmc run` never
// initialises MPI.
int mpi_launch_size() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(var)) return std::max(1, std::atoi(v));
  return 1;
}

int exit_code(const mc::CampaignOutcome& out) {
  std::fputs(mc::format_summary(out).c_str(), stdout);
  std::fflush(stdout);
  if (!out.complete && g_stop.load()) return 128 + g_signal.load();
  if (!out.complete) return 1;
  return out.diverged() + out.failed() > 0 ? 3 : 0;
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
    bool progress = false;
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
  sub->add_option("--threads", opt->threads, "Worker threads (default: all cores); under mpirun, per rank")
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
  sub->add_flag("--progress", opt->progress,
                "Show the progress line (runs done, runs/s, ETA) even when stderr is not a terminal, e.g. "
                "under mpirun, whose ranks never see a terminal");
  sub->footer(
      "While it runs, the session holds OUT.h5.lock: another `navmc run` on the same OUT.h5 exits\n"
      "with code 2. OUT.h5 can be read meanwhile in SWMR mode (h5py: swmr=True). Ctrl-C/SIGTERM\n"
      "close it as 'interrupted'; --resume continues it with bitwise the same results.\n"
      "MPI: `mpirun -n P navmc run CAMPAIGN.toml -o OUT.h5 [--threads T]` runs the campaign over P\n"
      "ranks of T threads; rank 0 writes OUT.h5, bitwise the same file as one process writes, and\n"
      "prints the header, progress (--progress) and summary. Ctrl-C/SIGTERM to mpirun stop every\n"
      "rank; a dead rank aborts the job; either way --resume (with or without mpirun) completes it.\n"
      "--shard is refused with more than one rank.\n"
      "Exit codes: 0 complete and every run ok, 3 complete with diverged/failed runs, 2 bad input or\n"
      "file in use (nothing written), 1 runtime error, 130/143 stopped by SIGINT/SIGTERM.\n"
      "Record cost: `[record] every_n_imu_steps = 1` (IMU-rate records, for short runs) at 100 Hz\n"
      "takes about 100 kB per run-second uncompressed in store = \"full\" (330 kB with full_covariance);\n"
      "the header before the runs gives the campaign's estimate.");
  sub->callback([opt, runs, &action] {
    const bool runs_given = runs->count() > 0;
    action = [opt, runs_given] {
      const auto load = [opt, runs_given](bool warn) {
        mc::Campaign campaign = mc::parse_campaign_file(opt->campaign_file);
        if (runs_given) campaign.runs = static_cast<std::uint32_t>(opt->runs);
        if (warn)
          for (const mc::Cell& cell : campaign.cells)
            for (const std::string& w : scenario_warnings(cell.scenario))
              std::fprintf(stderr, "navmc run: warning: cell '%s': %s\n", cell.name.c_str(), w.c_str());
        return campaign;
      };
      mc::RunOptions ro;
      ro.output_path = opt->output;
      ro.threads = opt->threads;
      ro.resume = opt->resume;
      ro.force = opt->force;
      if (!opt->shard.empty()) ro.selection = mc::RunSelection::parse(opt->shard);
      ro.allow_mixed_builds = opt->allow_mixed_builds;
      ro.stop = &g_stop;
      ro.progress = (!opt->quiet && (opt->progress || isatty(STDERR_FILENO))) ? stderr : nullptr;
      ro.header = opt->quiet ? nullptr : stderr;  // with the size estimate, once the campaign is checked
      if (mpi_launch_size() > 1) {
#ifdef NAVMC_HAVE_MPI
        const mc::MpiSession mpi;
        if (mpi.size() > 1) {
          mc::MpiCampaignOptions mo;
          // Test hook (tests/montecarlo/mpi_cli_test.cpp): rank 1 dies after sending N runs.
          if (const char* v = std::getenv("NAVMC_TEST_MPI_RANK1_DIE_AFTER_RESULTS"); v && mpi.rank() == 1)
            mo.die_after_results = std::atoll(v);
          if (mpi.rank() != 0) ro.progress = ro.header = nullptr;  // progress and ETA once, on rank 0
          install_stop_handlers();
          const std::optional<mc::CampaignOutcome> out =
              mc::run_campaign_mpi(mpi, [&] { return load(mpi.rank() == 0); }, ro, mo);
          return out ? exit_code(*out) : 0;
        }
#else
        throw ConfigError(fmt::format("started as one of {} MPI ranks, but this navmc was built without MPI "
                                      "(NAVMC_MPI=OFF): every rank would run the whole campaign. Rebuild with "
                                      "libopenmpi-dev installed, or run the ranks as shards (--shard K/N, "
                                      "montecarlo/cluster/)",
                                      mpi_launch_size()));
#endif
      }
      const mc::Campaign campaign = load(true);
      install_stop_handlers();
      return exit_code(mc::run_campaign(campaign, ro));
    };
  });
}

}  // namespace navmc::app
