// LinCov with fixed initial errors (`[filter.initial_error]`) on the matched cell of
// montecarlo/campaigns/ci-consistency.toml: a fixed offset is a deterministic mean propagated
// through the same Phi and (I - K H) as the second moment, so LinCov predicts the ensemble mean
// and spread separately (RMS^2 = mean^2 + variance). Position, velocity, attitude (roll/pitch/
// yaw), accelerometer bias and clock bias are fixed; the gyro bias and clock drift stay drawn
// from P0. A seeded ensemble of N = 100 runs: every NED component's mean within its t(N - 1)
// band around LinCov's mean, its sample sd within its chi-square(N - 1) band around LinCov's
// sd (each family at alpha 1 %, Bonferroni over the 151 epochs x 9 components). Negative
// control: LinCov with the fixed group off (zero mean) is rejected by the same mean test.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/lincov/budget.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/units.hpp"

#include <algorithm>
#include <string>

namespace navmc::lincov {
namespace {

constexpr int kRuns = 100;
constexpr double kAlpha = 0.01;

Scenario fixed_error_scenario() {
  const mc::Campaign c =
      mc::parse_campaign_file(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-consistency.toml");
  Scenario s = c.cells[0].scenario;
  s.initial_error.position_ned = Eigen::Vector3d(12.0, -8.0, 6.0);
  s.initial_error.velocity_ned = Eigen::Vector3d(0.3, -0.2, 0.1);
  s.initial_error.attitude_rpy = Eigen::Vector3d(0.3, -0.3, 1.0) * units::kDeg;
  s.initial_error.accel_bias = Eigen::Vector3d(400.0, -300.0, 200.0) * units::kMicroG;
  s.initial_error.clock_bias = 25.0;
  return s;
}

TEST(LinCovInitialError, FixedOffsetIsAMeanThroughTheSameMaps) {
  const PreparedScenario prep = prepare_scenario(fixed_error_scenario());
  const NominalPass nom = build_nominal(prep);
  ASSERT_FALSE(lincov_unsupported(prep.scenario).has_value());
  const LinCovResult all = run_lincov(prep.scenario, nom);
  const LinCovResult fixed = run_lincov(prep.scenario, nom, only(SourceGroup::kInitialFixed));
  ASSERT_EQ(all.records.size(), fixed.records.size());
  // t = 0, before any propagation: the mean is the fixed offset itself (after the first update).
  const LinCovRecord& r0 = fixed.records.front();
  double worst_rank_one = 0.0, worst_mean = 0.0;
  for (std::size_t k = 0; k < all.records.size(); ++k) {
    const LinCovRecord& f = fixed.records[k];
    const LinCovRecord& a = all.records[k];
    // Alone, the deterministic group is exactly rank one, m m^T.
    const Eigen::MatrixXd mm = f.error_mean * f.error_mean.transpose();
    worst_rank_one = std::max(worst_rank_one, (f.error_moment - mm).norm() / std::max(mm.norm(), 1e-300));
    // The mean does not depend on the random sources (the matched cell has no fixed IMU errors).
    worst_mean = std::max(worst_mean, (a.error_mean - f.error_mean).norm() / std::max(f.error_mean.norm(), 1e-300));
  }
  EXPECT_GT(r0.error_mean.norm(), 1.0);
  EXPECT_LT(worst_rank_one, 1e-9);
  EXPECT_LT(worst_mean, 1e-12);
}

TEST(LinCovInitialError, EnsembleMeanAndSpreadWithinTheirBandsAroundLinCov) {
  const PreparedScenario prep = prepare_scenario(fixed_error_scenario());
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleMoments mc = testing::ensemble_moments(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::MomentCheck b = testing::moment_check(mc, testing::predicted_moments(lc, nom), kAlpha);
  testing::print("fixed initial errors, ensemble vs LinCov", b);
  EXPECT_EQ(b.mean_outside, 0);
  EXPECT_EQ(b.sd_outside, 0);
  EXPECT_EQ(b.exact_outside, 0);
  EXPECT_LT(b.exact, b.tests / 100);  // only the t = 0 attitude
  // Negative control: without the fixed group LinCov predicts zero mean, which the test rejects.
  SourceMask no_fixed = all_sources();
  no_fixed.reset(static_cast<std::size_t>(SourceGroup::kInitialFixed));
  const LinCovResult zero = run_lincov(prep.scenario, nom, no_fixed);
  const testing::MomentCheck z = testing::moment_check(mc, testing::predicted_moments(zero, nom), kAlpha);
  testing::print("fixed initial errors, ensemble vs LinCov without them", z);
  EXPECT_GT(z.mean_outside, 0);
}

TEST(LinCovInitialError, BudgetHasTheFixedSourceAndSumsToTheTotal) {
  Scenario s = default_scenario();  // fixed IMU errors too: two deterministic groups with a cross term
  s.gnss.rate_hz = 2.0;
  s.record.every_n_gps_epochs = 4;
  s.initial_error = fixed_error_scenario().initial_error;
  s.imu.accel.fixed_bias = Eigen::Vector3d(-150.0, 100.0, 50.0) * units::kMicroG;
  s.imu.gyro.fixed_bias = Eigen::Vector3d(0.5, -0.3, 0.2) * units::kDegPerHour;
  const PreparedScenario prep = prepare_scenario(s);
  NominalPass nom = build_nominal(prep);
  const std::vector<BudgetTime> times = budget_times(prep.scenario, nom, {});
  add_record_epochs(nom, times);
  const Budget b = compute_budget(prep.scenario, nom, times);
  std::printf("%zu groups, max |sum - total| / total = %.3e\n", b.groups.size(), b.max_sum_error);
  EXPECT_LT(b.max_sum_error, 1e-9);
  const auto it = std::find(b.groups.begin(), b.groups.end(), SourceGroup::kInitialFixed);
  ASSERT_NE(it, b.groups.end());
  EXPECT_EQ(b.labels[static_cast<std::size_t>(it - b.groups.begin())], "initial error (fixed)");
  EXPECT_NE(std::find(b.groups.begin(), b.groups.end(), SourceGroup::kDeterministicImu), b.groups.end());
  // At t = 0 the fixed offset dominates the position error.
  EXPECT_GT(b.contribution[static_cast<std::size_t>(it - b.groups.begin())][0][kHorizontalPosition],
            0.5 * b.total[0][kHorizontalPosition]);
}

}  // namespace
}  // namespace navmc::lincov
