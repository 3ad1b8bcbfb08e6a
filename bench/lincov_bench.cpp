// LinCov cost against the Monte Carlo it replaces (issue 17), each ratio measured in one
// benchmark run so that machine load affects both sides alike:
//  - BM_LinCovVs20Runs/sim_s:3600: one LinCov pass (nominal pass included) of the 1 h tactical
//    flight of BM_WholeTrajectory (trajectory_scenario(): tactical IMU, correlated GPS errors,
//    TC filter) against 20 run_single() of it on one thread; counters lincov_s, mc20_s and
//    ratio = lincov_s / mc20_s (the target is <= 1).
//  - BM_BudgetVs20Passes/sim_s:3600: the whole budget (1 + 24 group passes, sharing one nominal
//    pass) against 20 all-sources LinCov passes; counters budget_s, passes20_s, ratio.
#include "bench_util.hpp"
#include "navmc/lincov/budget.hpp"
#include "navmc/run/single_run.hpp"

#include <benchmark/benchmark.h>

#include <chrono>

namespace navmc::bench {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const PreparedScenario& hour_flight(double duration) {
  static const PreparedScenario p = prepare_scenario(trajectory_scenario(duration));
  return p;
}

void BM_LinCovVs20Runs(benchmark::State& state) {
  const PreparedScenario& prep = hour_flight(static_cast<double>(state.range(0)));
  double lc = 0.0, mc = 0.0;
  int states = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const lincov::NominalPass nom = lincov::build_nominal(prep);
    const lincov::LinCovResult r = lincov::run_lincov(prep.scenario, nom);
    lc += seconds_since(t0);
    states = r.max_augmented_states;
    benchmark::DoNotOptimize(r.records.data());
    t0 = std::chrono::steady_clock::now();
    for (std::uint32_t i = 0; i < 20; ++i) {
      const RunResult run = run_single(prep, i);
      benchmark::DoNotOptimize(run.records.data());
    }
    mc += seconds_since(t0);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["lincov_s"] = lc / n;
  state.counters["mc20_s"] = mc / n;
  state.counters["ratio"] = lc / mc;
  state.counters["truth_states"] = states;
}
BENCHMARK(BM_LinCovVs20Runs)->ArgName("sim_s")->Arg(3600)->Iterations(1)->Unit(benchmark::kSecond);

void BM_BudgetVs20Passes(benchmark::State& state) {
  const PreparedScenario& prep = hour_flight(static_cast<double>(state.range(0)));
  double budget = 0.0, passes = 0.0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    lincov::NominalPass nom = lincov::build_nominal(prep);
    const std::vector<lincov::BudgetTime> times = lincov::budget_times(prep.scenario, nom, {});
    lincov::add_record_epochs(nom, times);
    const lincov::Budget b = lincov::compute_budget(prep.scenario, nom, times);
    budget += seconds_since(t0);
    benchmark::DoNotOptimize(b.total.data());
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 20; ++i) {
      const lincov::LinCovResult r = lincov::run_lincov(prep.scenario, nom);
      benchmark::DoNotOptimize(r.records.data());
    }
    passes += seconds_since(t0);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["budget_s"] = budget / n;
  state.counters["passes20_s"] = passes / n;
  state.counters["ratio"] = budget / passes;
}
BENCHMARK(BM_BudgetVs20Passes)->ArgName("sim_s")->Arg(3600)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace navmc::bench
