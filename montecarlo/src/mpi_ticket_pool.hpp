#pragma once
// The compute side of one MPI rank: tickets (runs of the blocks this rank was given) in, finished
// runs out, computed by run_single on a TBB arena driven from a thread of its own, so that the
// rank's main thread stays free for MPI (MPI_THREAD_FUNNELED: only it calls MPI). On rank 0 it
// also decodes the runs other ranks computed and encodes every run's histories, which would
// otherwise load rank 0's serial commit stage. No MPI here.
#include "navmc/montecarlo/campaign_runner.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace navmc::mc::mpi_detail {

struct PoolItem {
  std::uint64_t block = 0;
  std::uint32_t index = 0;  ///< position in its block
  RunTicket ticket;         ///< a null `prepared` without an error: the pool prepares the cell
  /// Non-empty: not a run to compute but one another rank computed, run_result_codec bytes from
  /// `offset` on (a received message kept whole), to decode (and encode) here.
  std::string computed;
  std::size_t offset = 0;
};
struct PoolResult {
  std::uint64_t block = 0;
  std::uint32_t index = 0;
  FinishedRun run;
};

class TicketPool {
 public:
  /// Starts the compute thread with `threads` TBB threads (at most 2 x threads runs in flight).
  /// `encode` (may be empty: none): applied to every finished run on the compute threads.
  TicketPool(const Campaign& campaign, int threads, RunDistributor::Encoder encode = {});
  ~TicketPool();  ///< stop() and join
  TicketPool(const TicketPool&) = delete;
  TicketPool& operator=(const TicketPool&) = delete;

  void push(std::vector<PoolItem> items);
  /// No more tickets will come: compute the queued ones, then finish.
  void close();
  /// Drop the queued tickets, finish the runs already started (and decode the computed runs
  /// pushed), then finish.
  void stop();
  /// Tickets not yet started (computed runs waiting to be decoded are not counted).
  std::size_t queued() const;
  /// Whether push() still accepts items: neither stop() nor close() was called. Decoding needs
  /// it, since a stopped pool ends once its runs in flight are done.
  bool open() const;
  /// The runs finished since the last call, in no particular order.
  std::vector<PoolResult> take_results();
  /// The compute thread has ended (closed or stopped, nothing in flight); take_results() may
  /// still hold its last results. Rethrows an exception of the compute thread.
  bool finished() const;

 private:
  void compute();  // the compute thread
  bool next(PoolItem& item);
  void prepare(int cell);

  const Campaign& campaign_;
  const int threads_;
  const RunDistributor::Encoder encode_;
  std::size_t tickets_queued_ = 0;  // items of queue_ that are tickets
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<PoolItem> queue_;
  std::vector<PoolResult> results_;
  bool closed_ = false, stopped_ = false, finished_ = false;
  std::exception_ptr error_;
  // Used by the serial first stage only.
  int prepared_cell_ = -1;
  std::shared_ptr<const PreparedScenario> prepared_;
  std::string prepare_error_;
  std::thread thread_;
};

}  // namespace navmc::mc::mpi_detail
