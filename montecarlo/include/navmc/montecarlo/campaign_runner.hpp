#pragma once
/// @file
/// Runs a campaign: every (cell, run) through run_single() on a oneTBB task arena, one HDF5
/// writer, statistics accumulated in run order.
///
/// Pipeline (tbb::parallel_pipeline, at most 2 x threads runs alive at once, so memory does not
/// grow with the number of runs):
///   1. serial_in_order: next (cell, run) not yet complete, cell-major; each cell's
///      PreparedScenario is built once and shared (shared_ptr) by its runs, freed after the last;
///   2. parallel: run_single(prepared, run) — the run index is the only per-run input;
///   3. serial_in_order: Welford accumulators, HDF5 commit, progress line.
/// Because stage 3 sees runs in input order, the completed runs are always a prefix of the
/// sequence and the file is bitwise identical whatever the thread count, and across a resume.
/// A RunDistributor (RunOptions::distributor; the MPI campaign, mpi_campaign.hpp) replaces stage 2
/// only: it may compute runs anywhere but hands them to stage 3 in the order stage 1 issued them.

#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/size_estimate.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include "navmc/run/single_run.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace navmc::mc {

/// One run the commit stage expects, issued in commit order (cell-major, then run index).
struct RunTicket {
  int cell = 0;
  std::uint32_t run = 0;
  /// The cell's scenario, shared by its runs; null when preparing it failed (`prepare_error`).
  std::shared_ptr<const PreparedScenario> prepared;
  std::string prepare_error;
};

/// Compute one run here (thread-safe): run_single, or a failed result naming the prepare error.
RunResult compute_run(const Campaign& campaign, const RunTicket& ticket);

/// A computed run on its way to the commit stage, with its histories encoded as the file
/// stores them (null: the commit stage encodes them, at the serial stage's expense).
struct FinishedRun {
  RunResult result;
  std::shared_ptr<const EncodedRun> encoded;
};

/// Who computes the runs of run_campaign when it is not this process's TBB pipeline.
class RunDistributor {
 public:
  /// ResultsWriter::encode_run of the campaign's file: thread-safe, no HDF5 call.
  using Encoder = std::function<std::shared_ptr<const EncodedRun>(int cell, const RunResult& run)>;
  virtual ~RunDistributor() = default;
  /// Compute every ticket `next` issues and pass each result to `commit`, in the order `next`
  /// issued them; `commit` writes the file, so a ticket handed out but never committed is simply
  /// not in it (a later --resume computes it). Call both from one thread. `next` returns nullopt
  /// once every run is issued or a stop was requested; `commit` may throw (NoSpaceError): stop
  /// and rethrow. `encode` may be called from any thread: call it off the commit thread (beside
  /// the run) so that the serial stage only stores finished chunks. `threads`: this process's
  /// compute threads.
  /// @return true when it stopped before `next` ran dry (a stop request seen by another process)
  virtual bool distribute(int threads, const std::function<std::optional<RunTicket>()>& next, const Encoder& encode,
                          const std::function<void(RunTicket&, FinishedRun&&)>& commit) = 0;
};

struct RunOptions {
  std::string output_path;
  int threads = 0;          ///< <= 0: all cores (tbb::info::default_concurrency())
  bool resume = false;      ///< continue an existing file (a missing file starts a new one)
  bool force = false;       ///< overwrite an existing file
  /// The runs of this process (--shard K/N; every run by default). The file records it; a
  /// resume must give the same.
  RunSelection selection;
  bool allow_mixed_builds = false;  ///< --resume a file written by another build
  /// Set asynchronously (signal handler) to stop issuing runs; in-flight runs are still written.
  const std::atomic<bool>* stop = nullptr;
  /// Progress line destination (nullptr: none). The caller decides (e.g. only for a terminal).
  std::FILE* progress = nullptr;
  /// Test hook: stop issuing runs after this many runs were issued in this session (< 0: off).
  long long stop_after_runs = -1;
  /// Where the header line goes (campaign, cells x runs, output, size estimate, free space);
  /// nullptr: none.
  std::FILE* header = nullptr;
  /// After this much wall time (s), one line on `header`: runs done, measured rate and the wall
  /// time it implies for the remaining runs (not printed when the campaign ends sooner).
  double estimate_after_s = 10.0;
  /// Free bytes of the file system holding directory `dir` (default: std::filesystem::space's
  /// `available`); injectable so a test can fake a full disk.
  std::function<std::uint64_t(const std::string& dir)> free_space;
  /// Who computes the runs (nullptr: this process's TBB pipeline). Not owned.
  RunDistributor* distributor = nullptr;
};

struct CellSummary {
  std::string name;
  int n_states = 17;
  std::uint32_t runs = 0;          ///< runs per cell
  CellTally tally;                 ///< ok / diverged / failed, final horizontal error
  double final_time = 0.0;         ///< last epoch reached by an ok run (s)
  double final_anees = 0.0;        ///< ANEES / n_states at that epoch (1 if consistent)
  std::int64_t final_count = 0;    ///< ok runs in that average
};

struct CampaignOutcome {
  std::string output_path;
  bool complete = false;           ///< every run of every cell is in the file
  bool interrupted = false;        ///< stopped by the stop flag / stop_after_runs
  std::uint64_t runs_total = 0;    ///< runs this process owns (all, or its shard's)
  std::uint64_t runs_done_before = 0;  ///< found complete in the file (resume)
  std::uint64_t runs_done_now = 0;     ///< completed in this session
  int threads = 1;
  double wall_time_s = 0.0;
  /// CPU time (s, user + system) of this session's pipeline: the whole process, and the serial
  /// commit stage alone (accumulator add, HDF5 writes, flushes, progress). Their ratio at one
  /// thread is the serial share that bounds the speed-up on many cores (Amdahl); measured for
  /// bench/, not a result.
  double cpu_time_s = 0.0;
  double serial_cpu_time_s = 0.0;
  /// Of the commit stage's CPU, the part in the statistics' chunk encoding (parallel over the
  /// chunks, not in serial_cpu_time_s); bench/, not a result.
  double stats_encode_cpu_time_s = 0.0;
  std::vector<CellSummary> cells;
  std::uint64_t diverged() const;
  std::uint64_t failed() const;
};

/// Checks that need the trajectories (outage/jamming windows inside each cell's trajectory)
/// by building each distinct trajectory once; returns each cell's trajectory duration (s).
/// @throws ConfigError naming the cell
std::vector<double> preflight_campaign(const Campaign& campaign);

/// Refuse a campaign whose results cannot fit: when the free space of the output's file system
/// is below `estimate.minimum_bytes` (less what an existing file being resumed holds already).
/// @throws ConfigError naming the output, the estimate and the free space
void check_free_space(const RunOptions& options, const SizeEstimate& estimate);

/// Check the output path: writable directory; an existing file needs `resume` or `force`.
/// @throws ConfigError naming the path
void check_output_path(const RunOptions& options);

/// Run (or continue) the campaign into options.output_path. Validates everything that can be
/// validated before creating the file, so a bad campaign leaves no output.
/// @throws ConfigError for bad input, std::runtime_error for I/O failures
CampaignOutcome run_campaign(const Campaign& campaign, const RunOptions& options);

/// The final summary table (one line per cell, then diverged/failed reasons).
std::string format_summary(const CampaignOutcome& outcome);

}  // namespace navmc::mc
