// LinCov of the augmented filter with per-satellite range-error states (ctest label
// `consistency`). The truth has every correlated GPS source (iono, tropo, satellite clock,
// multipath at their defaults) and the filter estimates each per satellite with the same sigma
// and tau (filter_toml.cpp: matched by default, R the tracking noise alone), so the model is
// matched: LinCov's true-error second moment equals the filter's own covariance at every record
// epoch for the recorded base states (the channel states are the filter's nuisance states). A
// 10 s full outage shorter than the hold time keeps every satellite's states. Control: the
// filter's iono tau set to a tenth of the truth's breaks the match and the same check fails.
// With range_error_hold_s = 5 the filter retires every satellite's states in the outage and
// restarts them on reacquisition (estimate 0, P = sigma^2, uncorrelated): the true error -c x of
// the satellite's truth state is correlated with the base states' errors, so the filter is no
// longer matched after t = 35 s; a seeded ensemble of N = 100 runs of the augmented filter has
// every NED RMS within its chi-square band around LinCov and rejects the filter's own sigma
// (family-wise alpha 1 %, Bonferroni over epochs x 9 components). The same with filter.init =
// "lsq" (t = 0 fix with the range errors in it).
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"

#include <string>

namespace navmc::lincov {
namespace {

using testing::worst_rms_vs_sigma;

constexpr int kRuns = 100;
constexpr double kAlpha = 0.01;

Scenario scenario(const std::string& filter_extra) {
  const std::string text =
      "name = \"lincov-range\"\nseed = 17\n[imu]\nrate_hz = 100\ngrade_file = \"matched-mems.toml\"\n"
      "[trajectory]\nstart_lat_deg = 48\nstart_lon_deg = 11\nstart_height_m = 800\nspeed_mps = 80\n"
      "heading_deg = 10\n[[trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 3\nduration_s = 30\n"
      "[[trajectory.segment]]\nkind = \"straight\"\nduration_s = 30\n"
      "[gnss]\ngps_rate_hz = 1\ntracking_noise_model = \"constant\"\ncode_sigma_m = 1.0\nrate_sigma_mps = 0.05\n"
      "[[gnss.outage]]\nstart_s = 25\nduration_s = 10\n"
      "[record]\nevery_n_gps_epochs = 1\n[filter]\ncoupling = \"tight\"\nstates = [\"range_errors\"]\n" +
      filter_extra;
  return parse_scenario_string(text, "lincov-range.toml", std::string(NAVMC_SOURCE_DIR) + "/montecarlo/grades");
}

TEST(LinCovRangeErrors, MatchedTrueErrorMomentEqualsFilterCovarianceAtEveryEpoch) {
  const PreparedScenario prep = prepare_scenario(scenario(""));
  ASSERT_TRUE(prep.scenario.filter.range_errors.estimated);
  ASSERT_EQ(prep.scenario.filter.range_errors.source_count(), 4);
  ASSERT_FALSE(lincov_unsupported(prep.scenario).has_value());
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  ASSERT_EQ(lc.n_states, 17);  // the base states, as the run engine records the augmented filter
  ASSERT_GT(lc.records.size(), 50u);
  const double worst = worst_rms_vs_sigma(lc);
  std::printf("range errors, matched: worst |LinCov RMS - filter sigma| / sigma = %.3e over %zu epochs, "
              "%d augmented states at most\n",
              worst, lc.records.size(), lc.max_augmented_states);
  EXPECT_LT(worst, 1e-6);
  // Truth and channel states of every satellite in view were carried (4 sources, > 4 satellites).
  EXPECT_GT(lc.max_augmented_states, 2 * 4 * 4);
}

TEST(LinCovRangeErrors, WrongFilterTauFailsTheMatchedCheck) {
  Scenario s = scenario("");
  s.filter.range_errors.sources[static_cast<std::size_t>(GpsErrorSource::kIono)].tau /= 10.0;
  const PreparedScenario prep = prepare_scenario(s);
  const LinCovResult lc = run_lincov(prep.scenario, build_nominal(prep));
  const double worst = worst_rms_vs_sigma(lc);
  std::printf("range errors, filter iono tau / 10: worst relative difference %.3e\n", worst);
  EXPECT_GT(worst, 1e-2);
}

TEST(LinCovRangeErrors, EnsembleRmsWithinItsBandAroundLinCov) {
  const PreparedScenario prep = prepare_scenario(scenario("range_error_hold_s = 5\n"));
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  // Before the outage the model is matched; the states restarted at t = 35 s lose their
  // correlation with the base states in the filter but not in the truth.
  double before = 0.0, after = 0.0;
  for (const LinCovRecord& r : lc.records)
    for (int i = 0; i < 3; ++i) {
      const double d = std::abs(std::sqrt(r.error_moment(i, i) / r.filter_covariance(i, i)) - 1.0);
      (r.t < 25.0 ? before : after) = std::max(r.t < 25.0 ? before : after, d);
    }
  std::printf("range errors, hold 5 s: worst position |RMS / sigma - 1| %.2e before the outage, %.3f after\n", before,
              after);
  EXPECT_LT(before, 1e-6);
  EXPECT_GT(after, 0.05);
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  for (std::size_t k = 0; k < mc.t.size(); ++k) ASSERT_DOUBLE_EQ(mc.t[k], lc.records[k].t);
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("range errors, ensemble vs LinCov", b);
  testing::print("range errors, ensemble vs filter sigma", f);
  EXPECT_GT(b.tests, 0);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

// filter.init = "lsq": the t = 0 fix carries the satellites' range errors into the initial
// position and clock errors, so the channels admitted at t = 0 start correlated with them through
// the truth states (the filter's P0 knows nothing of it: its sigma is rejected).
TEST(LinCovRangeErrors, LsqInitEnsembleWithinItsBandAroundLinCov) {
  const PreparedScenario prep = prepare_scenario(scenario("init = \"lsq\"\n"));
  ASSERT_EQ(prep.scenario.init, InitMode::kLeastSquares);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("range errors, init lsq, ensemble vs LinCov", b);
  testing::print("range errors, init lsq, ensemble vs filter sigma", f);
  EXPECT_GT(b.tests, 0);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
