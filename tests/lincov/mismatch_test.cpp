// LinCov of mismatched filters against seeded Monte Carlo ensembles (ctest label `consistency`).
//  1. The built-in scenario (default_scenario(): tactical IMU with turn-on biases, scale factors,
//     misalignments and g-sensitivity that the 17-state filter does not model; realistic
//     correlated GPS errors (iono, tropo, satellite clock, multipath) that it only weights
//     through the UERE; a 30 s outage), N = 40 runs, record epochs every 10 s.
//  2. The matched ci-consistency scenario with q_scale = 0.5 (the filter believes half the
//     process noise), N = 100 runs.
// For each: every NED component's ensemble RMS lies within its chi-square sampling band around
// LinCov's prediction (family-wise alpha 1 %, Bonferroni over epochs x 9 components), while the
// same test applied to the filter's own sigma rejects it.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <string>

namespace navmc::lincov {
namespace {

constexpr double kAlpha = 0.01;

TEST(LinCovMismatch, BuiltInScenarioFollowsLinCovNotTheFilter) {
  Scenario s = default_scenario();
  s.record.every_n_gps_epochs = 100;  // 10 s: fewer, less correlated tests
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  constexpr int kRuns = 40;
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("built-in, ensemble vs LinCov", b);
  testing::print("built-in, ensemble vs filter sigma", f);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

TEST(LinCovMismatch, HalvedProcessNoiseFollowsLinCovNotTheFilter) {
  const mc::Campaign c =
      mc::parse_campaign_file(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-consistency.toml");
  Scenario s = c.cells[0].scenario;
  mc::apply_q_scale(s, 0.5);
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  constexpr int kRuns = 100;
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size());
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("q_scale=0.5, ensemble vs LinCov", b);
  testing::print("q_scale=0.5, ensemble vs filter sigma", f);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
