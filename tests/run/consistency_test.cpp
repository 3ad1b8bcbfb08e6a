// Matched-model Monte Carlo consistency of the tightly coupled EKF (ctest label `consistency`).
//
// N = 100 seeded runs of the built-in 365 s flight with 10 Hz GPS and a 30 s full outage at
// 150 s; truth and filter share every stochastic model (white-noise + Gauss-Markov IMU, white
// pseudorange/rate noise, two-state clock) and each run starts from an error drawn from P0.
// At each of the K recorded epochs (1 Hz) the ensemble ANEES must lie in the two-sided chi-square
// band chi2_{N n}(a/2K)/N ... chi2_{N n}(1 - a/2K)/N (Bonferroni over epochs), and likewise each
// 3-state block, the clock block and the per-epoch pooled NIS with its actual dof.
// The family-wise alpha of 1 % is split over the 8 tests, so a consistent filter fails this test
// with probability <= 1 %; the bands come from N and K, not from the seed.
// The negative control halves R in the filter only (overconfident): it must fail.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <string>
#include <vector>

#include "navmc/run/ensemble_consistency.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

namespace navmc {
namespace {

constexpr int kRuns = 100;
constexpr double kFamilyAlpha = 0.01;
constexpr int kTests = 8;  // full NEES, 6 blocks, NIS

std::string scenario_text(double r_scale) {
  return R"(
name = "consistency"
seed = 20261212
[imu]
rate_hz = 100
grade_file = "matched-mems.toml"
[gnss]
iono = false
tropo = false
sat_clock = false
multipath = false
tracking_noise_model = "constant"
code_sigma_m = 1.0
rate_sigma_mps = 0.05
clock_initial_bias_sigma_m = 10.0
clock_initial_drift_sigma_mps = 0.1
[[gnss.outage]]
start_s = 150
duration_s = 30
kind = "full"
[filter]
position_sigma_m = 3
velocity_sigma_mps = 0.1
attitude_sigma_deg = 0.5
pseudorange_variance_scale = )" +
         std::to_string(r_scale) + "\npseudorange_rate_variance_scale = " + std::to_string(r_scale) +
         "\n";
}

std::vector<RunResult> run_campaign(double r_scale) {
  const Scenario sc = parse_scenario_string(scenario_text(r_scale), "consistency.toml",
                                            std::string(NAVMC_SOURCE_DIR) + "/tests/data");
  const PreparedScenario prep = prepare_scenario(sc);
  std::vector<RunResult> runs(kRuns);
  tbb::parallel_for(0, kRuns, [&](int i) { runs[i] = run_single(prep, static_cast<std::uint32_t>(i)); });
  return runs;
}

std::vector<EnsembleTest> all_tests(const std::vector<RunResult>& runs) {
  const double alpha = kFamilyAlpha / kTests;
  std::vector<EnsembleTest> t;
  t.push_back(ensemble_nees_test(runs, -1, alpha));
  for (int b = 0; b < kNeesBlocks; ++b) t.push_back(ensemble_nees_test(runs, b, alpha));
  t.push_back(ensemble_nis_test(runs, alpha));
  return t;
}

std::string describe(const EnsembleTest& t) {
  double mean = 0.0;
  for (const auto& e : t.per_epoch) mean += e.value;
  mean /= static_cast<double>(t.per_epoch.size());
  return t.name + ": " + std::to_string(t.outside) + "/" + std::to_string(t.epochs) +
         " epochs outside [" + std::to_string(t.per_epoch.front().band.lo) + ", " +
         std::to_string(t.per_epoch.front().band.hi) + "], mean " + std::to_string(mean) +
         ", worst ratio " + std::to_string(t.worst_ratio) + " at t = " + std::to_string(t.worst_t);
}

TEST(Consistency, MatchedTightlyCoupledFilterIsConsistent) {
  const std::vector<RunResult> runs = run_campaign(1.0);
  for (const RunResult& r : runs) ASSERT_EQ(r.status, RunStatus::kOk) << r.reason;
  // The outage must really be in the data (no updates for 30 s).
  int outage_epochs = 0;
  for (const EpochRecord& rec : runs[0].records) outage_epochs += rec.nis_dof == 0;
  EXPECT_GE(outage_epochs, 29);
  for (const EnsembleTest& t : all_tests(runs)) {
    EXPECT_TRUE(t.passed()) << describe(t);
    std::printf("%s\n", describe(t).c_str());
  }
}

TEST(Consistency, OverconfidentFilterWithHalvedRFails) {
  const std::vector<RunResult> runs = run_campaign(0.5);
  const std::vector<EnsembleTest> tests = all_tests(runs);
  bool nees_failed = !tests[0].passed();
  bool nis_failed = !tests.back().passed();
  for (const EnsembleTest& t : tests) std::printf("%s\n", describe(t).c_str());
  EXPECT_TRUE(nis_failed) << describe(tests.back());
  EXPECT_TRUE(nees_failed) << describe(tests[0]);
}

}  // namespace
}  // namespace navmc
