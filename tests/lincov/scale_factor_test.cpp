// LinCov of the augmented filter with scale-factor states (ctest label `consistency`). The truth
// IMU (montecarlo/grades/matched-mems-scale-factor.toml) draws 3000 ppm accel and gyro scale
// factors per run, and the filter estimates them with a matched P0 (random constant): the model
// is matched, so LinCov's true-error moment equals the filter's own covariance at every epoch;
// a seeded ensemble of N = 40 runs of the augmented filter has every NED RMS within its
// chi-square band around LinCov (family-wise alpha 1 %, Bonferroni over epochs x 9
// components). Negative control: the 17-state filter on the same truth ignores the scale
// factors, and LinCov's true error then differs from its sigma.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"

#include <string>

namespace navmc::lincov {
namespace {

using testing::worst_rms_vs_sigma;

constexpr int kRuns = 40;
constexpr double kAlpha = 0.01;

// A 60 s flight with turns (the scale factors become observable through the turn rate and the
// specific force) on white GPS errors.
Scenario scenario(const std::string& states) {
  return testing::white_gps_turns_scenario("lincov-sf", "matched-mems-scale-factor.toml", states);
}

TEST(LinCovScaleFactors, MatchedTrueErrorMomentEqualsFilterCovarianceAtEveryEpoch) {
  const PreparedScenario prep = prepare_scenario(scenario("states = [\"scale_factors\"]\n"));
  ASSERT_FALSE(lincov_unsupported(prep.scenario).has_value());
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  ASSERT_EQ(lc.n_states, 23);  // every core state, as the run engine records (17 + 6)
  ASSERT_GT(lc.records.size(), 50u);
  const double worst = worst_rms_vs_sigma(lc);
  std::printf("scale factors, matched: worst |LinCov RMS - filter sigma| / sigma = %.3e over %zu epochs\n", worst,
              lc.records.size());
  EXPECT_LT(worst, 1e-6);
  // Without the states the same truth is a mismatch (the control that the SF terms matter).
  const PreparedScenario plain = prepare_scenario(scenario(""));
  const LinCovResult lp = run_lincov(plain.scenario, build_nominal(plain));
  const double worst_plain = worst_rms_vs_sigma(lp);
  std::printf("scale factors, 17-state filter: worst relative difference %.3e\n", worst_plain);
  EXPECT_GT(worst_plain, 0.1);
}

TEST(LinCovScaleFactors, EnsembleRmsWithinItsBandAroundLinCov) {
  const PreparedScenario prep = prepare_scenario(scenario("states = [\"scale_factors\"]\n"));
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  for (std::size_t k = 0; k < mc.t.size(); ++k) ASSERT_DOUBLE_EQ(mc.t[k], lc.records[k].t);
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  testing::print("scale factors, ensemble vs LinCov", b);
  EXPECT_GT(b.tests, 0);
  EXPECT_EQ(b.outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
