#include "mpi_coordinator.hpp"

#include "navmc/montecarlo/run_result_codec.hpp"

#include <fmt/format.h>

#include <chrono>
#include <thread>

namespace navmc::mc::mpi_detail {
namespace {

// Blocks a rank holds at once to keep `threads` busy: enough tickets for 2 x threads runs (what
// the single-process pipeline keeps in flight), plus the one it is asking for.
std::size_t blocks_for(int threads, std::uint32_t block_runs) {
  return (2 * static_cast<std::size_t>(threads) + block_runs - 1) / block_runs + 1;
}

}  // namespace

Coordinator::Coordinator(const Campaign& campaign, const RunOptions& options, const MpiCampaignOptions& mpi,
                         std::vector<int> worker_threads)
    : campaign_(campaign), options_(options), mpi_(mpi), workers_(worker_threads.size()) {
  for (std::size_t r = 1; r < workers_.size(); ++r) workers_[r].threads = worker_threads[r];
}

std::optional<std::uint64_t> Coordinator::issue(int owner) {
  if (stopping_ || exhausted_ || blocks_.size() >= window_) return std::nullopt;
  Block b;
  b.owner = owner;
  while (b.tickets.size() < mpi_.block_runs) {
    std::optional<RunTicket> t = (*next_)();
    if (!t) {
      exhausted_ = true;
      break;
    }
    b.tickets.push_back(std::move(*t));
  }
  if (b.tickets.empty()) return std::nullopt;
  b.results.resize(b.tickets.size());
  const std::uint64_t id = next_block_++;
  blocks_.emplace(id, std::move(b));
  return id;
}

// A block to a worker, or (no id) "no more blocks". A worker prepares its cells itself, so the
// shared scenarios are dropped from the tickets kept here.
void Coordinator::send_block(int worker, std::optional<std::uint64_t> id) {
  std::string msg;
  append(msg, id ? *id : std::uint64_t{0});
  if (!id) {
    append(msg, std::uint32_t{0});
  } else {
    Block& b = blocks_.at(*id);
    append(msg, static_cast<std::uint32_t>(b.tickets.size()));
    for (RunTicket& t : b.tickets) {
      append(msg, static_cast<std::int32_t>(t.cell));
      append(msg, t.run);
      t.prepared.reset();
    }
  }
  send(worker, kBlock, msg);
}

// Requests that found the window full, answered once it has room (or there is no more work).
void Coordinator::serve_pending() {
  for (std::size_t r = 1; r < workers_.size(); ++r) {
    Worker& w = workers_[r];
    while (w.pending_requests > 0) {
      const std::optional<std::uint64_t> id = issue(static_cast<int>(r));
      if (!id && !(exhausted_ || stopping_)) return;  // window still full
      send_block(static_cast<int>(r), id);
      --w.pending_requests;
    }
  }
}

void Coordinator::handle(Message& m) {
  if (m.source <= 0 || static_cast<std::size_t>(m.source) >= workers_.size())
    throw std::runtime_error(fmt::format("MPI campaign: a message from unknown rank {}", m.source));
  Worker& w = workers_[static_cast<std::size_t>(m.source)];
  switch (m.tag) {
    case kRequest:
      ++w.pending_requests;
      serve_pending();
      break;
    case kResult: receive_result(m); break;
    case kDone:
      w.done = true;
      if (Fields(m.bytes).get<std::uint8_t>() != 0 && !stopping_) {
        remote_stop_ = true;
        begin_stop();
      }
      break;
    default:
      throw std::runtime_error(fmt::format("MPI campaign: unexpected message tag {} from rank {}", m.tag, m.source));
  }
}

void Coordinator::receive_result(Message& m) {
  Fields f(m.bytes);
  const auto block = f.get<std::uint64_t>();
  const auto index = f.get<std::uint32_t>();
  check_awaited(block, index);
  const int cell = blocks_.at(block).tickets[index].cell;
  if (pool_ && pool_->open()) {
    PoolItem item;
    item.block = block;
    item.index = index;
    item.ticket.cell = cell;
    item.offset = m.bytes.size() - f.rest().size();
    item.computed = std::move(m.bytes);
    std::vector<PoolItem> items;
    items.push_back(std::move(item));
    pool_->push(std::move(items));
    return;
  }
  FinishedRun r{decode_run_result(f.rest()), nullptr};
  if (encode_ && *encode_) r.encoded = (*encode_)(cell, r.result);
  store(block, index, std::move(r));
}

void Coordinator::check_awaited(std::uint64_t block, std::uint32_t index) const {
  const auto it = blocks_.find(block);
  if (it == blocks_.end() || index >= it->second.results.size() || it->second.results[index])
    throw std::runtime_error(fmt::format("MPI campaign: a result for run {} of block {} that is not awaited", index,
                                         block));
}

void Coordinator::store(std::uint64_t block, std::uint32_t index, FinishedRun&& r) {
  check_awaited(block, index);
  blocks_.at(block).results[index] = std::move(r);
}

void Coordinator::commit_ready() {
  while (!blocks_.empty()) {
    Block& b = blocks_.begin()->second;
    if (!b.results[commit_index_]) return;
    FinishedRun r = std::move(*b.results[commit_index_]);
    b.results[commit_index_].reset();
    (*commit_)(b.tickets[commit_index_], std::move(r));
    if (++commit_index_ == b.tickets.size()) {
      blocks_.erase(blocks_.begin());
      commit_index_ = 0;
    }
  }
}

void Coordinator::begin_stop() {
  if (stopping_) return;
  stopping_ = true;
  for (std::size_t r = 1; r < workers_.size(); ++r)
    if (!workers_[r].done) send(static_cast<int>(r), kStop, {});
  serve_pending();  // "no more blocks" to whoever is still asking
}

bool Coordinator::workers_done() const {
  for (std::size_t r = 1; r < workers_.size(); ++r)
    if (!workers_[r].done) return false;
  return true;
}

bool Coordinator::distribute(int threads, const std::function<std::optional<RunTicket>()>& next,
                             const Encoder& encode, const std::function<void(RunTicket&, FinishedRun&&)>& commit) {
  next_ = &next;
  encode_ = &encode;
  commit_ = &commit;
  window_ = blocks_for(threads, mpi_.block_runs);
  for (std::size_t r = 1; r < workers_.size(); ++r) window_ += blocks_for(workers_[r].threads, mpi_.block_runs);
  TicketPool local(campaign_, threads, encode);
  pool_ = &local;
  struct Unset {
    TicketPool*& p;
    ~Unset() { p = nullptr; }
  } unset{pool_};
  bool local_closed = false;
  try {
    for (;;) {
      bool busy = false;
      if (options_.stop && options_.stop->load(std::memory_order_relaxed)) begin_stop();
      Message m;
      while (poll(MPI_ANY_SOURCE, m)) {
        handle(m);
        busy = true;
      }
      for (PoolResult& r : local.take_results()) {
        store(r.block, r.index, std::move(r.run));
        busy = true;
      }
      commit_ready();
      serve_pending();
      while (local.queued() < static_cast<std::size_t>(threads)) {
        const std::optional<std::uint64_t> id = issue(0);
        if (!id) break;
        std::vector<PoolItem> items;
        Block& b = blocks_.at(*id);
        for (std::uint32_t i = 0; i < b.tickets.size(); ++i) items.push_back({*id, i, b.tickets[i], {}, 0});
        local.push(std::move(items));
        busy = true;
      }
      // Open until the other ranks are done too: it decodes their runs (kDone follows a rank's
      // last result).
      const bool all_received = exhausted_ && workers_done();
      if (stopping_) local.stop();
      else if (all_received && !local_closed) local.close();
      local_closed = local_closed || all_received || stopping_;
      if (workers_done() && local.finished()) {
        for (PoolResult& r : local.take_results()) store(r.block, r.index, std::move(r.run));
        commit_ready();
        break;
      }
      if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  } catch (...) {
    // Commit failed (e.g. a full disk) or a transport error: stop every rank, then report.
    local.stop();
    try {
      release_workers();
    } catch (...) {
    }
    throw;
  }
  release_workers();
  // Runs issued after a stop but never computed are not in the file: --resume computes them.
  return remote_stop_ || (stopping_ && !blocks_.empty());
}

void Coordinator::release_workers() {
  begin_stop();
  while (!workers_done()) {
    Message m;
    if (!poll(MPI_ANY_SOURCE, m)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (m.tag == kResult) continue;  // too late to commit: after the stop, or after a failure
    if (m.tag == kRequest) {
      if (m.source > 0 && static_cast<std::size_t>(m.source) < workers_.size()) send_block(m.source, std::nullopt);
      continue;
    }
    handle(m);
  }
  for (std::size_t r = 1; r < workers_.size(); ++r) {
    if (workers_[r].released) continue;
    workers_[r].released = true;
    send(static_cast<int>(r), kBye, {});
  }
}

}  // namespace navmc::mc::mpi_detail
