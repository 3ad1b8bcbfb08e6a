#include "mpi_worker.hpp"

#include "mpi_protocol.hpp"
#include "mpi_ticket_pool.hpp"

#include "navmc/montecarlo/run_result_codec.hpp"

#include <chrono>
#include <csignal>
#include <thread>

namespace navmc::mc::mpi_detail {

void wait_for_bye() {
  for (;;)
    if (receive(0).tag == kBye) return;
}

void run_worker(const Campaign& campaign, const RunOptions& options, const MpiCampaignOptions& mpi, int threads) {
  TicketPool pool(campaign, threads);
  bool requested = false, no_more = false, stopped = false, own_signal = false;
  long long sent = 0;
  SendQueue results;
  for (;;) {
    bool busy = false;
    if (!stopped && options.stop && options.stop->load(std::memory_order_relaxed)) {
      stopped = own_signal = true;
      pool.stop();
    }
    if (!requested && !no_more && !stopped && pool.queued() < static_cast<std::size_t>(threads)) {
      send(0, kRequest, {});
      requested = true;
    }
    Message m;
    while (poll(0, m)) {
      busy = true;
      if (m.tag == kBlock) {
        requested = false;
        Fields f(m.bytes);
        const auto block = f.get<std::uint64_t>();
        const auto n = f.get<std::uint32_t>();
        if (n == 0) {
          // The hook must kill the rank before the campaign ends, however few runs it got.
          if (mpi.die_after_results >= 0) {
            results.drain();
            std::raise(SIGKILL);
          }
          no_more = true;
          pool.close();
          continue;
        }
        std::vector<PoolItem> items(n);
        for (std::uint32_t i = 0; i < n; ++i) {
          items[i].block = block;
          items[i].index = i;
          items[i].ticket.cell = f.get<std::int32_t>();
          items[i].ticket.run = f.get<std::uint32_t>();
        }
        if (!stopped) pool.push(std::move(items));
      } else if (m.tag == kStop) {
        stopped = true;
        pool.stop();
      } else if (m.tag == kBye) {
        return;  // rank 0 gave up on this rank (it failed)
      }
    }
    // finished() first: once true, the results taken below are the pool's last.
    const bool finished = pool.finished();
    results.progress();
    for (PoolResult& r : pool.take_results()) {
      std::string msg;
      append(msg, r.block);
      append(msg, r.index);
      encode_run_result(r.run.result, msg);
      results.post(0, kResult, std::move(msg));
      busy = true;
      if (mpi.die_after_results >= 0 && ++sent >= mpi.die_after_results) {
        results.drain();  // "sent" means rank 0 has it
        std::raise(SIGKILL);
      }
    }
    if (finished) break;
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  results.drain();
  std::string msg;
  append(msg, static_cast<std::uint8_t>(own_signal ? 1 : 0));
  send(0, kDone, msg);
  wait_for_bye();
}

}  // namespace navmc::mc::mpi_detail
