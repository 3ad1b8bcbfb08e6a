// Whole-trajectory benchmarks: navmc::run_single (truth -> IMU and GPS simulation -> 17-state TC
// filter -> per-epoch statistics) on a prepared scenario, reported as microseconds of CPU per
// simulated second; the one-off scenario preparation (truth trajectory, constellation) is
// measured separately because every run of a cell shares it.

#include "bench_util.hpp"
#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/run/single_run.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <mutex>
#include <utility>

namespace navmc::bench {
namespace {

// Prepared scenarios are cached per (duration, covariance interval): building a 1 h truth takes a
// while and is not part of the per-run cost.
const PreparedScenario& prepared(double duration, int covariance_interval_steps = 1) {
  static std::mutex m;
  static std::map<std::pair<double, int>, std::unique_ptr<PreparedScenario>> cache;
  const std::lock_guard<std::mutex> lock(m);
  auto& p = cache[{duration, covariance_interval_steps}];
  if (!p) {
    Scenario s = trajectory_scenario(duration);
    s.filter.covariance_interval_steps = covariance_interval_steps;
    p = std::make_unique<PreparedScenario>(prepare_scenario(s));
  }
  return *p;
}

void set_per_sim_second(benchmark::State& state, double duration) {
  state.counters["us_per_sim_s"] =
      benchmark::Counter(1e-6 * duration * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// range(0): simulated duration (s); range(1): covariance propagated every range(1) IMU steps
// (1: at 100 Hz, the issue-7 target configuration; 10: at the 10 Hz GPS rate).
void BM_WholeTrajectory(benchmark::State& state) {
  const double duration = static_cast<double>(state.range(0));
  const PreparedScenario& prep = prepared(duration, static_cast<int>(state.range(1)));
  std::uint32_t run = 0;
  double sats = 0.0;
  for (auto _ : state) {
    const RunResult r = run_single(prep, run++);
    if (r.status != RunStatus::kOk) {
      state.SkipWithError(("run " + std::to_string(r.run_index) + ": " + r.reason).c_str());
      break;
    }
    sats += r.mean_satellites;
    benchmark::DoNotOptimize(r.records.data());
  }
  set_per_sim_second(state, duration);
  state.counters["sats"] = sats / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
}
BENCHMARK(BM_WholeTrajectory)
    ->ArgNames({"sim_s", "interval"})
    ->Args({600, 1})
    ->Args({3600, 1})
    ->Args({600, 10})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// The same run without the filter: IMU and GPS synthesis only, i.e. the simulation share of
// BM_WholeTrajectory.
void BM_TrajectorySimulationOnly(benchmark::State& state) {
  const double duration = static_cast<double>(state.range(0));
  const PreparedScenario& prep = prepared(duration);
  const Scenario& sc = prep.scenario;
  std::uint32_t run = 0;
  for (auto _ : state) {
    ImuSimulator imu(sc.imu, sc.seed, run);
    GnssSimulator gnss(sc.gnss, prep.constellation, sc.seed, run);
    ++run;
    GnssEpoch ep;
    GnssEpochTruth tr;
    const std::size_t n = prep.truth.imu.size();
    for (std::size_t k = 0; k <= n; ++k) {
      if (k % static_cast<std::size_t>(prep.imu_per_gps) == 0) {
        gnss.simulate_epoch(prep.truth.states[k], ep, &tr);
        benchmark::DoNotOptimize(ep.sats.data());
      }
      if (k == n) break;
      benchmark::DoNotOptimize(imu.measure(prep.truth.imu[k]));
    }
  }
  set_per_sim_second(state, duration);
}
BENCHMARK(BM_TrajectorySimulationOnly)->Arg(600)->Unit(benchmark::kMillisecond);

// One-off per scenario: truth trajectory generation (RK4 + inverse strapdown) and constellation.
void BM_PrepareScenario(benchmark::State& state) {
  const double duration = static_cast<double>(state.range(0));
  const Scenario sc = trajectory_scenario(duration);
  for (auto _ : state) {
    const PreparedScenario p = prepare_scenario(sc);
    benchmark::DoNotOptimize(p.truth.states.data());
  }
  set_per_sim_second(state, duration);
}
BENCHMARK(BM_PrepareScenario)->Arg(600)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace navmc::bench
