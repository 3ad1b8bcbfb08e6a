#pragma once
// State of a ResultsWriter shared by the files that implement it (results_file.hpp lists them).
// Private to the montecarlo library.

#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/input_files.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/results_schema.hpp"
#include "results_chunks.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace navmc::mc {

/// The HDF5 type of a numeric dataset element (results_layout.cpp); throws for the string and
/// record elements, which have custom types.
h5::Type numeric_type(schema::Element e);

/// Commit points: after this many runs of a cell, or this long after the first uncommitted one
/// (whichever comes first), at the end of a cell and before statistics are written. A killed
/// writer loses the runs since the last commit point (and those in flight).
inline constexpr std::size_t kCommitRuns = 32;
inline constexpr std::chrono::milliseconds kCommitInterval{2000};

struct ResultsWriter::Impl {
  std::string path;
  const Campaign* campaign = nullptr;
  int deflate = 4;
  WriteOptions options;  // the runs this file owns
  h5::Id file;
  // Open datasets of the current cell.
  int cell = -1;
  h5::Id group;
  std::map<std::string, h5::Id, std::less<>> ds;
  std::vector<double> times;  // record times of the current cell
  hsize_t epochs = 0;         // epoch extent of the current cell
  std::int64_t innovation_end = 0;
  bool closed = false;
  int space_cell = -1;  // cell whose once-per-cell allocations check_space has counted
  std::uint64_t space_budget = 0;  // free bytes at the last measurement less the bounds since
  struct SpaceChunk {
    schema::Shape dataset_shape;
    std::uint64_t bytes;          // of one chunk
    std::vector<hsize_t> shape;   // chunk shape
  };
  std::vector<SpaceChunk> space_chunks;  // of cell space_chunks_cell's open datasets
  int space_chunks_cell = -1;
  /// Per cell, the histories the parallel stage encodes; fixed once the file is open (read by
  /// encode_run from any thread).
  std::vector<CellChunkPlans> plans;
  // ---- chunks deflated later (results_innovations.cpp) ----
  /// Rows the serial stage placed whose chunks (those of the innovations table, the innovation
  /// offsets of a run: both depend on the runs before) wait for their deflate, which any
  /// encode_run call (the parallel stage) may take; the serial stage stores them in queue order
  /// at the next commit point.
  struct ChunkJob {
    const ChunkPlan* plan = nullptr;
    const char* dataset = nullptr;                   // schema::ds, of the open cell
    std::vector<hsize_t> offset;                     // of its first chunk
    std::size_t axis = 0;                            // the chunked axis (epochs or rows)
    std::vector<unsigned char> rows;                 // plan's element type, row-major
    hsize_t n_rows = 0;
    std::vector<EncodedChunk> chunks;                // once deflated
    std::exception_ptr error;                        // of the deflate, rethrown by the serial stage
    enum class State { kQueued, kTaken, kDone } state = State::kQueued;  // under jobs_mutex
  };
  mutable std::mutex jobs_mutex;
  mutable std::condition_variable jobs_done;
  mutable std::deque<std::shared_ptr<ChunkJob>> jobs_queued;  // not yet taken
  std::vector<std::shared_ptr<ChunkJob>> jobs;                // not yet stored, in queue order
  void queue_chunks(std::shared_ptr<ChunkJob> job);
  /// Rows of the table's last chunk (from row innovation_tail_first), loaded from the file at the
  /// cell's first write; stored as a partial chunk at commit points.
  std::vector<schema::InnovationRecord> innovation_tail;  // of the innovations table
  hsize_t innovation_tail_first = 0;
  bool innovation_tail_loaded = false;
  bool innovation_tail_stored = true;  // the file holds the tail as it is
  /// Append a run's rows (the table already grown to hold them).
  void append_innovation_rows(const schema::InnovationRecord* rows, std::size_t m);
  /// Store the queued chunks and the innovations' partial last one (commit points).
  void store_queued_chunks();
  /// Deflate queued chunks (any thread; the parallel stage calls it beside each run).
  void deflate_queued_chunks() const;

  // ---- the commit point (results_commit.cpp) ----
  /// Rows of run-indexed datasets of the pending runs, in run order (written as one hyperslab
  /// per contiguous range at the commit point instead of one write per value and run).
  struct Staged {
    h5::Type type = h5::Type::kF64;
    bool reason = false;  // fixed-length string rows
    std::size_t row_bytes = 0;
    std::vector<std::uint32_t> runs;
    std::vector<unsigned char> bytes;
  };
  std::map<std::string, Staged, std::less<>> staged;
  /// Runs of the open cell whose data is written but whose run_done flag is not (in run order),
  /// with their ordinals among the runs the file owns in the cell.
  std::vector<std::uint32_t> pending;
  std::vector<std::uint64_t> pending_ordinal;
  EnsembleAccumulator before_last;  ///< the cell's accumulator before its last written run
  std::chrono::steady_clock::time_point batch_start{};

  /// Whether a shard of a store = "summary" campaign: it keeps the per-run histories the
  /// statistics are computed from, so that merge can recompute stats/ in run order.
  bool summary_shard() const { return campaign->store == StoreMode::kSummary && !options.selection.all(); }

  // ---- layout (results_layout.cpp) ----
  /// K = min([output] trajectory_runs, R).
  hsize_t showcase_runs() const;
  /// Whether dataset `d` exists in cell `c` of this campaign (store mode, options).
  bool stored_in(const schema::DatasetDef& d, const Cell& c) const;
  void create_layout(const SessionInfo& session);
  /// Fill `plans` from the datasets of every cell (after create_layout or the resume checks).
  void build_chunk_plans();

  // ---- the open cell (results_file.cpp) ----
  void open_cell(int index);
  void close_cell();
  const h5::Id& d(const char* name) const {
    const auto it = ds.find(name);
    if (it == ds.end()) throw std::logic_error(std::string("results writer: dataset ") + name + " not open");
    return it->second;
  }
  bool has(const char* name) const { return ds.count(name) != 0; }
  /// Grow every epoch-axis dataset of the open cell to `n` epochs.
  void grow_epochs(hsize_t n);
  /// Stage one run's row of a run-indexed dataset ([R, ...]); stored at the next commit point.
  template <typename T>
  void put_run(const char* name, std::uint32_t run, T value) {
    stage(name, h5::type_of<T>(), false, run, &value, sizeof(T));
  }
  void stage(const char* name, h5::Type type, bool reason, std::uint32_t run, const void* row, std::size_t bytes);

  // ---- free space (results_space.cpp) ----
  /// Upper bound of the bytes committing `run` to the open cell allocates (uncompressed chunks).
  std::uint64_t run_bytes_bound(const RunResult& run);
  /// @throws NoSpaceError, before anything of the run is written, when the output's file system
  /// has less free space than run_bytes_bound
  void check_space(const RunResult& run);

  // ---- one run and the statistics (results_run.cpp) ----
  void write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc, const EncodedRun* encoded);
  /// Thread-safe (no HDF5 calls, `plans` only).
  EncodedRun encode_run(int cell_index, const RunResult& run) const;
  /// ResultsWriter::copy_stored_chunks; false when a layout differs.
  bool copy_stored_chunks(int cell_index, const RunResult& run, const h5::Id& source, EncodedRun& out) const;
  /// results_stats.cpp: the statistics' chunks encoded in parallel (tbb::parallel_for over chunks)
  /// and stored by the calling (serial) stage.
  void write_stats(const EnsembleAccumulator& acc);
  /// CPU seconds the calling thread spent in write_stats' parallel chunk encoding (bench/).
  double stats_encode_cpu_s = 0.0;

 private:
  void extend_epoch_axis(int cell_index, const RunResult& run, const EnsembleAccumulator& acc);
  void write_run_scalars(std::uint32_t r, const RunResult& run);
  /// The run's histories: the encoded chunks as they are, the rest through ordinary writes.
  void write_histories(std::uint32_t r, const RunResult& run, const EncodedRun& encoded);
  void write_history_rows(std::uint32_t r, const char* name, const std::vector<unsigned char>& rows, hsize_t n);
  void write_innovations(std::uint32_t r, const RunResult& run, const EncodedRun& encoded);
  void write_whiteness(std::uint32_t r, const RunResult& run);
  void commit(std::uint32_t r, const RunResult& run, const EnsembleAccumulator& acc);

 public:
  /// Store the staged rows, the accumulator slots and the run_done flags of the pending runs
  /// (the commit protocol in results_file.hpp); `acc` is the accumulator after the last of them.
  void commit_pending(const EnsembleAccumulator& acc);

 private:
  void write_staged();
  void write_slot(std::uint64_t ordinal, std::uint32_t run, const EnsembleAccumulator& acc);
  void write_flags(std::size_t count);
};

/// Free bytes (for an unprivileged user) on the file system of `path` (UINT64_MAX if unknown).
std::uint64_t free_bytes(const std::string& path);

/// Session attributes (start time, host, threads; end time "" and state "running").
void write_session_attrs(const h5::Id& file, const SessionInfo& session);

/// The runs a file owns (root shard_* attributes; a file without them owns every run).
RunSelection read_run_selection(const h5::Id& file);
/// Refuse (ConfigError) to resume `path` as another shard than options.selection, or with
/// another build unless options.allow_mixed_builds; returns the file's new `mixed_builds`
/// (empty for one build).
std::vector<std::string> check_resumable_shard_and_build(const std::string& path, const WriteOptions& options);
/// Root `input_files` / `input_digests` (results_inputs.cpp).
void write_input_attrs(const h5::Id& file, const std::vector<InputFile>& inputs);
/// @throws ConfigError naming the first input file whose digest differs from the one `path`
/// stores (or the lists when files were added or removed); reads only
void check_inputs_unchanged(const schema::AttrReader& root, const std::string& path,
                            const std::vector<InputFile>& inputs);

/// Open `path` for writing (not SWMR), retrying while another process holds HDF5's file lock
/// (a reader in the middle of opening the file), for up to `wait`. @throws h5::FileLockedError
h5::Id open_for_writing(const std::string& path, bool clear_status_flags, std::chrono::milliseconds wait);

}  // namespace navmc::mc
