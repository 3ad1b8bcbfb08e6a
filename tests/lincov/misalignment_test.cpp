// LinCov of the augmented filter with misalignment states (and scale-factor states). The truth
// IMU (montecarlo/grades/matched-mems-misalignment.toml) draws 3000 ppm scale factors and 3 mrad
// misalignments per run; the filter estimates both with a matched P0 (random constant): the
// model is matched, so LinCov's true-error moment equals the filter's own covariance at every
// epoch (to 1e-6). Negative control: the same truth through the filter with scale-factor states
// only leaves the misalignments unmodelled, and LinCov's true error then differs from its sigma.
// And LinCov's filter covariance equals the run engine's filter's along run 0 (the misalignment
// columns of F are built alike from the nominal sums and from the filter's own increments).
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/filter/augmented_model.hpp"

#include <string>

namespace navmc::lincov {
namespace {

using testing::worst_rms_vs_sigma;

// The 60 s turning flight of scale_factor_test.cpp (turn rate and specific force on several
// axes make the misalignments observable) on white GPS errors.
Scenario scenario(const std::string& states) {
  return testing::white_gps_turns_scenario("lincov-misal", "matched-mems-misalignment.toml", states);
}

TEST(LinCovMisalignments, MatchedTrueErrorMomentEqualsFilterCovarianceAtEveryEpoch) {
  const PreparedScenario prep = prepare_scenario(scenario("states = [\"scale_factors\", \"misalignments\"]\n"));
  ASSERT_FALSE(lincov_unsupported(prep.scenario).has_value());
  ASSERT_EQ(filter::AugmentedOffsets::of(prep.scenario.filter).n, filter::kMaxAugmentedStates);
  const LinCovResult lc = run_lincov(prep.scenario, build_nominal(prep));
  ASSERT_EQ(lc.n_states, 35);  // every core state, as the run engine records (17 + 6 + 12)
  ASSERT_GT(lc.records.size(), 50u);
  const double worst = worst_rms_vs_sigma(lc);
  std::printf("scale factors + misalignments, matched: worst |LinCov RMS - filter sigma| / sigma = %.3e over %zu "
              "epochs\n", worst, lc.records.size());
  EXPECT_LT(worst, 1e-6);
  const PreparedScenario sf_only = prepare_scenario(scenario("states = [\"scale_factors\"]\n"));
  const double worst_sf = worst_rms_vs_sigma(run_lincov(sf_only.scenario, build_nominal(sf_only)));
  std::printf("misalignments unmodelled (scale-factor states only): worst relative difference %.3e\n", worst_sf);
  EXPECT_GT(worst_sf, 0.1);
}

TEST(LinCovMisalignments, FilterCovarianceEqualsTheRunEnginesFilter) {
  // LinCov's P_f comes from the filter's F with the misalignment columns built from the nominal
  // sums; the run engine's AugmentedTcEkf builds them from its own increments. With the filter
  // propagating P once per GPS interval, as LinCov does (covariance_interval_steps = 100 at
  // 100 Hz / 1 Hz; per IMU step the two differ by the discretisation, ~2-4 % here), the two
  // sigmas differ only through the linearisation about the estimate instead of the truth
  // (measured 6.6e-3); LinCov without the misalignment columns differs by far more.
  const PreparedScenario prep = prepare_scenario(
      scenario("states = [\"scale_factors\", \"misalignments\"]\ncovariance_interval_steps = 100\n"));
  const LinCovResult lc = run_lincov(prep.scenario, build_nominal(prep));
  const RunResult run = run_single(prep, 0);
  ASSERT_EQ(run.status, RunStatus::kOk);
  ASSERT_EQ(run.records.size(), lc.records.size()) << "no verdict: records differ";
  double worst = 0.0;
  for (std::size_t k = 0; k < lc.records.size(); ++k) {
    ASSERT_DOUBLE_EQ(run.records[k].t, lc.records[k].t);
    for (int i = 0; i < state::kNx; ++i) {
      const double sigma_lc = std::sqrt(lc.records[k].filter_covariance(i, i));
      worst = std::max(worst, std::abs(run.records[k].sigma(i) - sigma_lc) / sigma_lc);
    }
  }
  std::printf("misalignment states: worst |run sigma - LinCov sigma| / sigma = %.3e\n", worst);
  EXPECT_LT(worst, 1e-2);
}

}  // namespace
}  // namespace navmc::lincov
