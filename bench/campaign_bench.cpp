// Campaign throughput: runs per second of wall time for 1 and 2 worker threads on a short
// campaign (120 s trajectories), so the scaling is visible. Each run's result is folded into
// an in-memory ensemble accumulator and then dropped, as a campaign driver does, so peak memory
// (ru_maxrss, reported as a counter after each benchmark) must stay flat when the number of
// runs grows.
//
// BM_Campaign runs the real campaign driver (navmc::mc::run_campaign: TBB pipeline, Welford
// statistics, HDF5 file with decimated per-run histories, store = "full"); BM_CampaignNoIo drives
// run_single with tbb::parallel_for and an in-memory accumulator only, so the I/O and
// bookkeeping cost is the difference between the two.

#include "bench_util.hpp"
#include "navmc/run/single_run.hpp"

#ifdef NAVMC_BENCH_HAVE_MONTECARLO
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <filesystem>
#include <unistd.h>
#endif

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <sys/resource.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

namespace navmc::bench {
namespace {

constexpr double kCampaignDuration = 120.0;  // s per run

const PreparedScenario& campaign_prepared() {
  static const PreparedScenario p = prepare_scenario(trajectory_scenario(kCampaignDuration));
  return p;
}

double max_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kB
}

// Per-record ensemble sums (mean NEES per record index), the statistic a campaign keeps.
struct Accumulator {
  std::mutex m;
  std::vector<double> nees_sum;
  std::vector<long> count;
  void add(const RunResult& r) {
    const std::lock_guard<std::mutex> lock(m);
    if (nees_sum.size() < r.records.size()) {
      nees_sum.resize(r.records.size(), 0.0);
      count.resize(r.records.size(), 0);
    }
    for (std::size_t i = 0; i < r.records.size(); ++i) {
      nees_sum[i] += r.records[i].nees;
      ++count[i];
    }
  }
};

// range(0): threads, range(1): runs per campaign.
void BM_CampaignNoIo(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const auto runs = static_cast<std::uint32_t>(state.range(1));
  const PreparedScenario& prep = campaign_prepared();
  tbb::task_arena arena(threads);
  std::uint32_t base = 0;
  std::atomic<int> failed{0};
  for (auto _ : state) {
    Accumulator acc;
    arena.execute([&] {
      tbb::parallel_for(std::uint32_t{0}, runs, [&](std::uint32_t i) {
        const RunResult r = run_single(prep, base + i);
        if (r.status != RunStatus::kOk) failed.fetch_add(1);
        acc.add(r);
      });
    });
    base += runs;
    benchmark::DoNotOptimize(acc.nees_sum.data());
  }
  if (failed.load() > 0) state.SkipWithError("some runs diverged or failed");
  state.counters["runs_per_s"] = benchmark::Counter(
      static_cast<double>(runs) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["maxrss_MB"] = max_rss_mb();
}
BENCHMARK(BM_CampaignNoIo)
    ->ArgNames({"threads", "runs"})
    ->Args({1, 16})
    ->Args({2, 16})
    ->Args({2, 64})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

#ifdef NAVMC_BENCH_HAVE_MONTECARLO
// One cell of `runs` runs of the `duration` s scenario, records at 1 Hz, HDF5 output in /tmp.
mc::Campaign bench_campaign(std::uint32_t runs, const char* store = "full", double duration = kCampaignDuration) {
  mc::Campaign c = mc::parse_campaign_string(
      "name = \"bench\"\nseed = 1\nruns = " + std::to_string(runs) + "\nstore = \"" + store +
          "\"\n[output]\nevery_n_gps_epochs = 10\n",
      "bench-campaign", "/tmp");
  Scenario sc = trajectory_scenario(duration);
  sc.seed = c.seed;
  c.base = sc;
  for (mc::Cell& cell : c.cells) cell.scenario = sc;
  return c;
}

// range(0): threads, range(1): runs.
void BM_Campaign(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const auto runs = static_cast<std::uint32_t>(state.range(1));
  const mc::Campaign campaign = bench_campaign(runs);
  mc::RunOptions opt;
  opt.output_path = "/tmp/navmc_bench_campaign_" + std::to_string(::getpid()) + ".h5";
  opt.threads = threads;
  opt.force = true;
  std::uint64_t bad = 0;
  double bytes = 0.0, cpu = 0.0, serial_cpu = 0.0;
  for (auto _ : state) {
    const mc::CampaignOutcome out = mc::run_campaign(campaign, opt);
    bad += out.diverged() + out.failed();
    cpu += out.cpu_time_s;
    serial_cpu += out.serial_cpu_time_s;
    state.PauseTiming();
    bytes = static_cast<double>(std::filesystem::file_size(opt.output_path));
    std::filesystem::remove(opt.output_path);
    state.ResumeTiming();
  }
  if (bad > 0) state.SkipWithError("some runs diverged or failed");
  state.counters["runs_per_s"] = benchmark::Counter(
      static_cast<double>(runs) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["file_kB_per_run"] = bytes / 1024.0 / runs;
  state.counters["serial_pct"] = cpu > 0.0 ? 100.0 * serial_cpu / cpu : 0.0;
  state.counters["maxrss_MB"] = max_rss_mb();
}
BENCHMARK(BM_Campaign)
    ->ArgNames({"threads", "runs"})
    ->Args({1, 16})
    ->Args({2, 16})
    ->Args({1, 64})
    ->Args({2, 64})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The serial commit stage's share of the campaign's CPU time at one thread (Amdahl: the
// speed-up on any number of cores is at most 100 / serial_pct). range(0): 0 = store "full",
// 1 = store "summary"; range(1): run duration (s); range(2): runs.
void BM_CampaignSerialShare(benchmark::State& state) {
  const char* store = state.range(0) == 0 ? "full" : "summary";
  const auto runs = static_cast<std::uint32_t>(state.range(2));
  const mc::Campaign campaign = bench_campaign(runs, store, static_cast<double>(state.range(1)));
  mc::RunOptions opt;
  opt.output_path = "/tmp/navmc_bench_serial_" + std::to_string(::getpid()) + ".h5";
  opt.threads = 1;
  opt.force = true;
  std::uint64_t bad = 0;
  double cpu = 0.0, serial_cpu = 0.0, stats_cpu = 0.0, bytes = 0.0;
  for (auto _ : state) {
    const mc::CampaignOutcome out = mc::run_campaign(campaign, opt);
    bad += out.diverged() + out.failed();
    cpu += out.cpu_time_s;
    serial_cpu += out.serial_cpu_time_s;
    stats_cpu += out.stats_encode_cpu_time_s;
    state.PauseTiming();
    bytes = static_cast<double>(std::filesystem::file_size(opt.output_path));
    std::filesystem::remove(opt.output_path);
    state.ResumeTiming();
  }
  if (bad > 0) state.SkipWithError("some runs diverged or failed");
  state.counters["runs_per_s"] = benchmark::Counter(
      static_cast<double>(runs) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["serial_pct"] = cpu > 0.0 ? 100.0 * serial_cpu / cpu : 0.0;
  // The statistics' chunk encoding at the end of the cell: parallel over its chunks (a tail of
  // limited parallelism, not in serial_pct).
  state.counters["stats_encode_pct"] = cpu > 0.0 ? 100.0 * stats_cpu / cpu : 0.0;
  state.counters["serial_ms_per_run"] =
      1e3 * serial_cpu / (static_cast<double>(runs) * static_cast<double>(state.iterations()));
  state.counters["file_kB_per_run"] = bytes / 1024.0 / runs;
}
BENCHMARK(BM_CampaignSerialShare)
    ->ArgNames({"summary", "sim_s", "runs"})
    ->Args({0, 120, 64})
    ->Args({1, 120, 64})
    ->Args({0, 3600, 4})
    ->Args({1, 3600, 4})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
#endif

}  // namespace
}  // namespace navmc::bench
