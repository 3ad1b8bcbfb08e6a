#pragma once
/// @file
/// The campaign results file (HDF5, layout in montecarlo/SCHEMA.md and results_schema.hpp).
/// ResultsWriter is used by exactly one thread at a time (the serial writer stage of the campaign
/// pipeline). Its implementation is split by what it does: results_layout.cpp (creating the
/// groups, datasets and attributes), results_run.cpp (committing a run, writing statistics),
/// results_resume.cpp (reopening a file and restoring the cells' state), results_file.cpp (the
/// rest: open cell, close).
///
/// Crash safety: all groups, datasets and attributes are created first; then the same handle
/// switches to SWMR-write mode (HDF5 >= 1.10, latest format), in which HDF5 orders its metadata
/// writes so that the file on disk is always a valid HDF5 file, even if the process is killed.
/// A run's data is stored when it arrives (its histories as chunks encode_run built off the
/// serial stage); runs are committed in groups at commit points (results_commit.cpp: every
/// kCommitRuns runs of a cell, kCommitInterval, the end of a cell, before statistics), in two
/// steps: (1) the pending runs' rows and an accumulator slot (slot i % 2 holds the state after
/// the cell's i-th owned run), flush; (2) their run_done flags, flush. A run counts as complete
/// only when its flag is set, and the flag reaches the disk only after the data, so a killed
/// campaign loses at most the runs since the last commit point and those in flight. Resume
/// clears the superblock's "open for writing" flags (as `h5clear -s` does) and continues from
/// the flags.

#include "navmc/montecarlo/accumulator.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/results_schema.hpp"
#include "navmc/montecarlo/run_selection.hpp"
#include "navmc/run/run_record.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace navmc::mc {

// The format constants live in the schema module, shared with the readers.
using schema::kFormatMajor;
using schema::kFormatMinor;
using schema::kFormatName;
using schema::kReasonBytes;

/// The output's file system has no room for the next run: nothing of that run was written, and
/// the file is intact (close it and --resume later).
class NoSpaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Who wrote the file this session (timing metadata, excluded from reproducibility checks).
struct SessionInfo {
  std::string start_time_utc;  ///< ISO 8601
  std::string host;
  int threads = 1;
};
/// The current UTC time in ISO 8601 ("2026-12-18T13:30:00Z"), as session attributes store it.
std::string utc_now_iso8601();
/// This session: start time now, this machine's host name ("unknown" if it has none), `threads`.
SessionInfo this_session(int threads);

/// Running per-cell tally for the final summary table (independent of the run count in memory).
struct CellTally {
  std::uint32_t ok = 0, diverged = 0, failed = 0;
  std::uint32_t large_error = 0;  ///< ok runs flagged large-error (in the statistics unless excluded)
  double mean_final_horizontal_error = 0.0;  ///< mean over ok runs (m)
  double max_final_horizontal_error = 0.0;   ///< (m)
  double final_time = 0.0;                   ///< latest last-record time of an ok run (s)
  std::vector<std::pair<std::string, std::uint32_t>> reasons;  ///< distinct reasons (at most 16 kept)
  std::uint32_t other_reasons = 0;  ///< runs whose reason did not fit in `reasons`
  void add(RunStatus status, bool large_error, const std::string& reason, double final_horizontal_error,
           double final_time);
};

/// What this file holds and which builds it may combine (beyond the campaign itself).
struct WriteOptions {
  RunSelection selection;           ///< the runs this file owns (every run by default)
  bool allow_mixed_builds = false;  ///< resume a file of another build (recorded in mixed_builds)
};

/// State of one cell when a file is opened for resume.
struct CellResumeState {
  /// The first runs_done runs the file owns in this cell are complete (for a file owning every
  /// run: runs 0..runs_done-1).
  std::uint32_t runs_done = 0;
  std::uint32_t next_run = 0;  ///< first owned run not complete (runs per cell if none)
  /// State after run runs_done-1; for a complete cell only its last epoch row is kept.
  EnsembleAccumulator accumulator;
  CellTally tally;
};

/// Per-run scalars derived from the records (stored in run_* datasets).
struct RunScalars {
  double final_time = 0.0;                ///< (s), NaN without records
  double final_horizontal_error = 0.0;    ///< (m)
  double max_horizontal_error = 0.0;      ///< (m)
  double rms_horizontal_error = 0.0;      ///< over the recorded epochs (m)
  double final_nees = 0.0;                ///< (-)
};
RunScalars run_scalars(const RunResult& run);

/// A run's histories in their stored chunks (results_chunks.hpp, private to the library).
struct EncodedRun;

class ResultsWriter {
 public:
  /// Create `path` (truncating) with the whole layout for `campaign`, then switch the same handle
  /// to SWMR writing. @throws std::runtime_error on HDF5 failure
  static std::unique_ptr<ResultsWriter> create(const std::string& path, const Campaign& campaign,
                                               const SessionInfo& session, const WriteOptions& options = {});
  /// Open an existing file to continue it. Checks that it was written by the same campaign text,
  /// seed, runs per cell and store mode, the same shard and build (unless
  /// options.allow_mixed_builds) (ConfigError otherwise), restores every cell's state and
  /// rewrites the statistics of complete cells. @throws ConfigError, std::runtime_error
  static std::unique_ptr<ResultsWriter> resume(const std::string& path, const Campaign& campaign,
                                               const SessionInfo& session, const WriteOptions& options = {});
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// Per-cell state found by resume() (all zero for a new file).
  const std::vector<CellResumeState>& initial_state() const { return initial_; }
  /// Whether the output's file system has room for committing `run` to `cell` (an upper bound
  /// of what it allocates). @throws NoSpaceError naming the file and the sizes
  void check_space(int cell, const RunResult& run);
  /// The run's histories encoded as stored (chunk buffers, shuffled and deflated): the expensive
  /// part of committing a run, done here so that it can run on any thread, concurrently with
  /// other encode_run calls and with the writer's other functions (it makes no HDF5 call).
  std::shared_ptr<const EncodedRun> encode_run(int cell, const RunResult& run) const;
  /// The run's histories as another file of the same campaign and build stores them in cell
  /// group `source` (a shard), copied chunk by chunk without decoding: what encode_run would
  /// build, since both files deflate the same values the same way. Null where a dataset's chunk
  /// layout differs from this file's (then write_run encodes).
  std::shared_ptr<const EncodedRun> copy_stored_chunks(int cell, const RunResult& run, const h5::Id& source) const;
  /// Commit one run (data, then accumulator `after` that already includes it, then its flag).
  /// `encoded`: encode_run(cell, run), or null to encode here (the file is the same either way).
  void write_run(int cell, const RunResult& run, const EnsembleAccumulator& after,
                 const EncodedRun* encoded = nullptr);
  /// Write the named statistics datasets of `cell` from `acc`.
  void write_cell_stats(int cell, const EnsembleAccumulator& acc);
  /// CPU seconds the calling thread has spent so far encoding the statistics' chunks, a loop
  /// parallel over the chunks inside write_cell_stats (for bench/: the serial stage's share
  /// without it).
  double stats_encode_cpu_seconds() const;
  /// Leave SWMR mode and record the session end: `state` = "complete" | "interrupted" | "failed".
  /// Recording needs the file's lock: another process holding it (a reader in the middle of
  /// opening the file) delays it by up to lock_wait(); after that it throws, naming the file,
  /// with every committed run kept (--resume records the end later).
  void close(const std::string& state, const std::string& end_time_utc, std::uint64_t runs_completed);
  /// How long resume() and, by default, close() wait for another process to release the file.
  static constexpr std::chrono::milliseconds kDefaultLockWait{60000};
  /// How long close() waits for another process to release the file.
  std::chrono::milliseconds lock_wait() const { return lock_wait_; }
  void set_lock_wait(std::chrono::milliseconds wait) { lock_wait_ = wait; }

  struct Impl;

 private:
  explicit ResultsWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::vector<CellResumeState> initial_;
  std::chrono::milliseconds lock_wait_ = kDefaultLockWait;
};

/// Hash (64-bit FNV-1a over type, shape and bytes) of every dataset and attribute of a results
/// file, keyed by "path" for datasets and "path@attribute" for attributes. Timing and host
/// metadata (start_time, end_time, host, threads, sessions, run_wall_time_s) are left out unless
/// `include_timing`, so two files from identical campaigns compare equal. The file may be open
/// by a SWMR writer or left by a killed one (it is opened SWMR-read-only).
std::vector<std::pair<std::string, std::uint64_t>> digest_results_file(const std::string& path,
                                                                       bool include_timing = false);

/// The same hash of one attribute of an open object.
std::uint64_t digest_attribute(const h5::Id& loc, const std::string& name);

}  // namespace navmc::mc
