#pragma once
// The compute side of one MPI rank: tickets (runs of the blocks this rank was given) in, finished
// runs out, computed by run_single on a TBB arena driven from a thread of its own, so that the
// rank's main thread stays free for MPI (MPI_THREAD_FUNNELED: only it calls MPI). No MPI here.
#include "navmc/montecarlo/campaign_runner.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace navmc::mc::mpi_detail {

struct PoolItem {
  std::uint64_t block = 0;
  std::uint32_t index = 0;  ///< position in its block
  RunTicket ticket;         ///< a null `prepared` without an error: the pool prepares the cell
};
struct PoolResult {
  std::uint64_t block = 0;
  std::uint32_t index = 0;
  RunResult result;
};

class TicketPool {
 public:
  /// Starts the compute thread with `threads` TBB threads (at most 2 x threads runs in flight).
  TicketPool(const Campaign& campaign, int threads);
  ~TicketPool();  ///< stop() and join
  TicketPool(const TicketPool&) = delete;
  TicketPool& operator=(const TicketPool&) = delete;

  void push(std::vector<PoolItem> items);
  /// No more tickets will come: compute the queued ones, then finish.
  void close();
  /// Drop the queued tickets, finish the runs already started, then finish.
  void stop();
  /// Tickets not yet started.
  std::size_t queued() const;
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
