#pragma once
/// @file
/// One campaign over the ranks of an MPI job: `mpirun -n P navmc run CAMPAIGN.toml -o OUT.h5`.
///
/// Rank 0 owns the one output file and the single-process commit stage (run_campaign with a
/// RunDistributor): the file, --resume, the crash guarantees and the bitwise identity are those
/// of a single-process run. Rank 0 hands out blocks of consecutive runs (in commit order) to any
/// rank that has idle threads, itself included, so ranks of different speeds and cells of
/// different cost stay balanced; every rank computes with its own TBB threads and sends each
/// finished RunResult to rank 0 (run_result_codec.hpp), which commits them in order through a
/// reorder window of a bounded number of blocks (memory flat in the number of runs).
///
/// Only each rank's main thread calls MPI (MPI_THREAD_FUNNELED); the TBB threads never do.
/// Built only with NAVMC_MPI (target navmc_montecarlo_mpi, not part of the installed package).

#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <functional>
#include <optional>

namespace navmc::mc {

/// MPI for the lifetime of the object: MPI_Init_thread (MPI_THREAD_FUNNELED) on construction,
/// MPI_Finalize on destruction. One per process.
class MpiSession {
 public:
  /// @throws std::runtime_error if MPI cannot give MPI_THREAD_FUNNELED
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

struct MpiCampaignOptions {
  /// Runs per block handed out (>= 1). Small enough to balance the last cells, large enough that
  /// a request per block is negligible beside its runs (each takes milliseconds at least).
  std::uint32_t block_runs = 4;
  /// Test hook (a worker rank only): raise SIGKILL on itself after sending this many results, or
  /// when told there are no more blocks (its last runs then die with it), to test that a dead
  /// rank loses nothing committed (< 0: off).
  long long die_after_results = -1;
};

/// Run the campaign over every rank of MPI_COMM_WORLD (size >= 2; with one rank call
/// run_campaign). Each rank calls `load` to parse the campaign itself; rank 0 checks that every
/// rank read the same campaign text, input files and build before any work is handed out.
/// `options` are every rank's (the same command line); only rank 0 uses output, resume, force,
/// progress and header; options.stop is polled by each rank (a stop on any rank stops all).
/// @return the outcome on rank 0, nullopt on the other ranks
/// @throws ConfigError on rank 0 for bad input on any rank (naming the rank), or for options
///         MPI cannot honour (a --shard); std::runtime_error for I/O and transport failures
std::optional<CampaignOutcome> run_campaign_mpi(const MpiSession& mpi, const std::function<Campaign()>& load,
                                                const RunOptions& options, const MpiCampaignOptions& mpi_options);

}  // namespace navmc::mc
