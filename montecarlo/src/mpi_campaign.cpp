#include "navmc/montecarlo/mpi_campaign.hpp"

#include "mpi_coordinator.hpp"
#include "mpi_protocol.hpp"
#include "mpi_worker.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/build_identity.hpp"
#include "navmc/montecarlo/input_files.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/info.h>

#include <exception>

namespace navmc::mc {

MpiSession::MpiSession() {
  int provided = 0;
  mpi_detail::check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: the library does not provide MPI_THREAD_FUNNELED, which navmc needs");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

namespace {

using namespace mpi_detail;

// What makes two ranks' runs the same: campaign text, runs per cell, every input file's bytes
// and the build (the identity checks --resume and merge make on files).
std::string fingerprint(const Campaign& c) {
  std::string s = this_build().summary();
  s += fmt::format("\nruns {}\n", c.runs);
  for (const InputFile& f : digest_input_files(c)) s += f.path + " " + f.sha256 + "\n";
  s += c.text;
  return sha256_hex(s);
}

int rank_threads(const RunOptions& o) { return o.threads > 0 ? o.threads : tbb::info::default_concurrency(); }

void send_to_all(int size, Tag tag) {
  for (int r = 1; r < size; ++r) send(r, tag, {});
}

}  // namespace

std::optional<CampaignOutcome> run_campaign_mpi(const MpiSession& mpi, const std::function<Campaign()>& load,
                                                const RunOptions& options, const MpiCampaignOptions& mpi_options) {
  // Every rank has the same command line, so every rank decides this alike; rank 0 reports it.
  if (!options.selection.all()) {
    if (mpi.rank() != 0) return std::nullopt;
    throw ConfigError(fmt::format("--shard {} with {} MPI ranks: a shard is one process's share of a campaign; "
                                  "run the shards as separate jobs (see montecarlo/cluster/), or drop --shard to "
                                  "spread the whole campaign over the ranks",
                                  options.selection.to_string(), mpi.size()));
  }
  if (mpi_options.block_runs < 1) throw ConfigError("MPI campaign: block_runs must be >= 1");
  std::optional<Campaign> campaign;
  std::exception_ptr error;
  std::string print;
  try {
    campaign = load();
    print = fingerprint(*campaign);
  } catch (const std::exception&) {
    error = std::current_exception();
  }
  const int threads = rank_threads(options);

  if (mpi.rank() != 0) {
    std::string hello;
    append(hello, static_cast<std::uint32_t>(threads));
    if (error) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        hello += std::string("!") + e.what();
      }
    } else {
      hello += print;
    }
    send(0, kHello, hello);
    for (;;) {
      const Message m = receive(0);
      if (m.tag == kBye) return std::nullopt;  // rank 0 refused the campaign and says why
      if (m.tag == kStart) break;
    }
    run_worker(*campaign, options, mpi_options, threads);
    return std::nullopt;
  }

  std::vector<int> worker_threads(static_cast<std::size_t>(mpi.size()), threads);
  std::string refusal;
  for (int r = 1; r < mpi.size(); ++r) {
    const Message m = receive(r);
    if (m.tag != kHello) throw std::runtime_error(fmt::format("MPI campaign: rank {} did not say hello", r));
    Fields f(m.bytes);
    worker_threads[static_cast<std::size_t>(r)] = static_cast<int>(f.get<std::uint32_t>());
    const std::string_view rest = f.rest();
    if (!refusal.empty() || error) continue;
    if (!rest.empty() && rest.front() == '!')
      refusal = fmt::format("MPI rank {}: {}", r, rest.substr(1));
    else if (rest != print)
      refusal = fmt::format("MPI rank {} read another campaign text, other input files or runs another navmc build "
                            "than rank 0: every rank must see the same files and run the same navmc",
                            r);
  }
  if (error || !refusal.empty()) {
    send_to_all(mpi.size(), kBye);
    if (error) std::rethrow_exception(error);
    throw ConfigError(refusal);
  }
  send_to_all(mpi.size(), kStart);
  Coordinator coordinator(*campaign, options, mpi_options, worker_threads);
  RunOptions o = options;
  o.distributor = &coordinator;
  try {
    CampaignOutcome out = run_campaign(*campaign, o);
    coordinator.release_workers();
    return out;
  } catch (...) {
    try {
      coordinator.release_workers();
    } catch (...) {
    }
    throw;
  }
}

}  // namespace navmc::mc
