#pragma once
// Rank 0 of an MPI campaign: the RunDistributor that run_campaign drives. It deals blocks of
// consecutive tickets to whichever rank asks (its own TicketPool included), and commits the
// results in ticket order through a window of at most `window` blocks in flight.
#include "navmc/montecarlo/mpi_campaign.hpp"

#include "mpi_protocol.hpp"
#include "mpi_ticket_pool.hpp"

#include <map>
#include <optional>
#include <vector>

namespace navmc::mc::mpi_detail {

class Coordinator final : public RunDistributor {
 public:
  /// `worker_threads[r]`: the compute threads of rank r (index 0: rank 0's, unused).
  Coordinator(const Campaign& campaign, const RunOptions& options, const MpiCampaignOptions& mpi,
              std::vector<int> worker_threads);
  /// Rank 0's own pool computes its runs and decodes and encodes those of the other ranks, so
  /// that the commit (this thread) only stores finished chunks.
  bool distribute(int threads, const std::function<std::optional<RunTicket>()>& next, const Encoder& encode,
                  const std::function<void(RunTicket&, FinishedRun&&)>& commit) override;
  /// Stop every worker still working and wait for its kDone, then send kBye (idempotent; for the
  /// end of distribute and for a run_campaign that threw before or during it).
  void release_workers();

 private:
  struct Block {
    int owner = 0;
    std::vector<RunTicket> tickets;
    std::vector<std::optional<FinishedRun>> results;
  };
  struct Worker {
    int threads = 1;
    int pending_requests = 0;  // asked while the window was full
    bool done = false;
    bool released = false;
  };

  std::optional<std::uint64_t> issue(int owner);
  void send_block(int worker, std::optional<std::uint64_t> id);
  void serve_pending();
  void handle(Message& m);
  /// A run another rank computed: to the pool to decode, or decoded here once the pool is closed.
  void receive_result(Message& m);
  /// Throws unless run `index` of `block` is awaited.
  void check_awaited(std::uint64_t block, std::uint32_t index) const;
  void store(std::uint64_t block, std::uint32_t index, FinishedRun&& r);
  void commit_ready();
  void begin_stop();
  bool workers_done() const;

  const Campaign& campaign_;
  const RunOptions& options_;
  const MpiCampaignOptions mpi_;
  std::vector<Worker> workers_;  // index = rank; [0] unused
  std::size_t window_ = 1;
  const std::function<std::optional<RunTicket>()>* next_ = nullptr;
  const Encoder* encode_ = nullptr;
  const std::function<void(RunTicket&, FinishedRun&&)>* commit_ = nullptr;
  TicketPool* pool_ = nullptr;  // rank 0's, during distribute
  std::map<std::uint64_t, Block> blocks_;  // in flight, not yet committed
  std::uint64_t next_block_ = 0;
  std::uint32_t commit_index_ = 0;  // next run to commit in blocks_.begin()
  bool exhausted_ = false, stopping_ = false, remote_stop_ = false;
};

}  // namespace navmc::mc::mpi_detail
