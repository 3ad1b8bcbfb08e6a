#include "mpi_ticket_pool.hpp"

#include "navmc/montecarlo/run_result_codec.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

namespace navmc::mc::mpi_detail {

TicketPool::TicketPool(const Campaign& campaign, int threads, RunDistributor::Encoder encode)
    : campaign_(campaign), threads_(threads < 1 ? 1 : threads), encode_(std::move(encode)),
      thread_([this] { compute(); }) {}

TicketPool::~TicketPool() {
  stop();
  if (thread_.joinable()) thread_.join();
}

void TicketPool::push(std::vector<PoolItem> items) {
  {
    const std::lock_guard lock(mutex_);
    for (PoolItem& i : items) {
      // Computed runs first: decoding one takes far less than a run, and the commit waits for it.
      if (!i.computed.empty()) {
        queue_.push_front(std::move(i));
      } else {
        queue_.push_back(std::move(i));
        ++tickets_queued_;
      }
    }
  }
  cv_.notify_all();
}

void TicketPool::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

void TicketPool::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopped_ = true;
    // Runs computed elsewhere are kept (they are at the front): they are finished runs to commit.
    while (!queue_.empty() && queue_.back().computed.empty()) queue_.pop_back();
    tickets_queued_ = 0;
  }
  cv_.notify_all();
}

std::size_t TicketPool::queued() const {
  const std::lock_guard lock(mutex_);
  return tickets_queued_;
}

bool TicketPool::open() const {
  const std::lock_guard lock(mutex_);
  return !stopped_ && !closed_;
}

std::vector<PoolResult> TicketPool::take_results() {
  const std::lock_guard lock(mutex_);
  std::vector<PoolResult> out;
  out.swap(results_);
  return out;
}

bool TicketPool::finished() const {
  const std::lock_guard lock(mutex_);
  if (error_) std::rethrow_exception(error_);
  return finished_;
}

// The first (serial) stage blocks until a ticket comes or the pool is closed: the rank's main
// thread fills the queue before it runs dry, so the wait is short except at the very end.
bool TicketPool::next(PoolItem& item) {
  {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return stopped_ || closed_ || !queue_.empty(); });
    if (queue_.empty() || (stopped_ && queue_.front().computed.empty())) return false;
    item = std::move(queue_.front());
    queue_.pop_front();
    if (!item.computed.empty()) return true;
    --tickets_queued_;
  }
  if (!item.ticket.prepared && item.ticket.prepare_error.empty()) {
    if (prepared_cell_ != item.ticket.cell) prepare(item.ticket.cell);
    item.ticket.prepared = prepared_;
    item.ticket.prepare_error = prepare_error_;
  }
  return true;
}

// The same preparation, and the same message on failure, as run_campaign's first stage: a run
// of a cell that cannot be prepared is a failed run with identical contents on every rank.
void TicketPool::prepare(int cell) {
  prepared_.reset();
  prepare_error_.clear();
  try {
    prepared_ = std::make_shared<const PreparedScenario>(
        prepare_scenario(campaign_.cells.at(static_cast<std::size_t>(cell)).scenario));
  } catch (const std::exception& e) {
    prepare_error_ = std::string("preparing the scenario failed: ") + e.what();
  }
  prepared_cell_ = cell;
}

void TicketPool::compute() {
  try {
    // An MPI launcher binds each rank to its cores (Open MPI: one core per rank by default), and
    // TBB sizes its worker pool from that mask; --threads T is honoured as in a single process
    // (T threads sharing the rank's cores unless the job gives it more: README, MPI).
    const tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads_));
    tbb::task_arena arena(threads_);
    arena.execute([&] {
      tbb::parallel_pipeline(
          static_cast<std::size_t>(2 * threads_),
          tbb::make_filter<void, PoolItem*>(tbb::filter_mode::serial_in_order,
                                            [&](tbb::flow_control& fc) -> PoolItem* {
                                              auto item = std::make_unique<PoolItem>();
                                              if (next(*item)) return item.release();
                                              fc.stop();
                                              return nullptr;
                                            }) &
              tbb::make_filter<PoolItem*, void>(tbb::filter_mode::parallel, [&](PoolItem* raw) {
                const std::unique_ptr<PoolItem> item(raw);
                PoolResult r{item->block, item->index, {}};
                if (item->computed.empty()) {
                  r.run.result = compute_run(campaign_, item->ticket);
                } else {
                  r.run.result = decode_run_result(std::string_view(item->computed).substr(item->offset));
                  item->computed.clear();
                }
                item->ticket.prepared.reset();
                if (encode_) r.run.encoded = encode_(item->ticket.cell, r.run.result);
                const std::lock_guard lock(mutex_);
                results_.push_back(std::move(r));
              }));
    });
  } catch (...) {
    const std::lock_guard lock(mutex_);
    error_ = std::current_exception();
  }
  const std::lock_guard lock(mutex_);
  prepared_.reset();
  finished_ = true;
}

}  // namespace navmc::mc::mpi_detail
