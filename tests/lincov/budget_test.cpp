// The LinCov error budget is exact in the linear model: the per-group passes add up to the
// all-sources pass (to 1e-9 relative; rounding only) at every record epoch and quantity, on the
// built-in scenario (every kind of truth source present: IMU biases, scale factors,
// misalignments, g-sensitivity, white noise, receiver clock, four correlated GPS sources,
// tracking noise, initial errors), at 2 Hz GPS to stay fast.
#include <gtest/gtest.h>

#include "navmc/lincov/budget.hpp"

#include <algorithm>
#include <cmath>

namespace navmc::lincov {
namespace {

TEST(LinCovBudget, ContributionsSumToTheTotal) {
  Scenario s = default_scenario();
  s.gnss.rate_hz = 2.0;
  s.record.every_n_gps_epochs = 4;
  const PreparedScenario prep = prepare_scenario(s);
  NominalPass nom = build_nominal(prep);
  const std::vector<BudgetTime> times = budget_times(prep.scenario, nom, {100.0});
  ASSERT_EQ(times.size(), 3u);
  EXPECT_DOUBLE_EQ(times[0].t, 100.0);
  EXPECT_DOUBLE_EQ(times[1].t, 329.5);  // last epoch of the outage [300, 330) at 2 Hz
  EXPECT_EQ(times[1].reason, "end of outage 1");
  add_record_epochs(nom, times);
  const Budget b = compute_budget(prep.scenario, nom, times);
  std::printf("%zu groups, max |sum - total| / total = %.3e\n", b.groups.size(), b.max_sum_error);
  EXPECT_LT(b.max_sum_error, 1e-9);
  for (SourceGroup g : {SourceGroup::kIono, SourceGroup::kTropo, SourceGroup::kSatClock, SourceGroup::kMultipath,
                        SourceGroup::kTracking, SourceGroup::kGyroScaleFactor, SourceGroup::kAccelMisalignment,
                        SourceGroup::kGyroGSensitivity, SourceGroup::kAccelTurnOn, SourceGroup::kReceiverClock,
                        SourceGroup::kInitialAttitude})
    EXPECT_NE(std::find(b.groups.begin(), b.groups.end(), g), b.groups.end()) << source_info(g).key;
  // Independent recomputation of the sum at the outage end from the stored contributions.
  const std::size_t k = b.time_record[1];
  EXPECT_DOUBLE_EQ(b.t[k], 329.5);
  for (int q = 0; q < kBudgetQuantities; ++q) {
    double sum = 0.0;
    for (std::size_t g = 0; g < b.groups.size(); ++g) {
      EXPECT_GE(b.contribution[g][k][static_cast<std::size_t>(q)], 0.0);
      sum += b.contribution[g][k][static_cast<std::size_t>(q)];
    }
    EXPECT_NEAR(sum, b.total[k][static_cast<std::size_t>(q)], 1e-9 * b.total[k][static_cast<std::size_t>(q)]);
  }
}

// The loosely coupled filter with init = "lsq" and a fixed attitude error: the fix errors and
// the initial position/velocity error come from the GPS error states and tracking noise (their
// groups), the fixed error is its own deterministic group; still exact.
TEST(LinCovBudget, LooseLsqInitWithFixedErrorSumsToTheTotal) {
  Scenario s = default_scenario();
  s.coupling = Coupling::kLoose;
  s.init = InitMode::kLeastSquares;
  s.initial_error.attitude_rpy = Eigen::Vector3d(0.1, -0.1, 0.5) * (std::acos(-1.0) / 180.0);
  s.imu.accel.fixed_bias = Eigen::Vector3d(1e-3, -5e-4, 2e-4);  // m/s^2: a second deterministic group
  s.gnss.rate_hz = 2.0;
  s.record.every_n_gps_epochs = 4;
  const PreparedScenario prep = prepare_scenario(s);
  NominalPass nom = build_nominal(prep);
  const std::vector<BudgetTime> times = budget_times(prep.scenario, nom, {1.0});
  add_record_epochs(nom, times);
  const Budget b = compute_budget(prep.scenario, nom, times);
  std::printf("loose + lsq + fixed: %zu groups, max |sum - total| / total = %.3e\n", b.groups.size(), b.max_sum_error);
  EXPECT_LT(b.max_sum_error, 1e-9);
  const auto has = [&](SourceGroup g) { return std::find(b.groups.begin(), b.groups.end(), g) != b.groups.end(); };
  for (SourceGroup g : {SourceGroup::kInitialFixed, SourceGroup::kDeterministicImu, SourceGroup::kTracking,
                        SourceGroup::kIono, SourceGroup::kMultipath})
    EXPECT_TRUE(has(g)) << source_info(g).key;
  // The fix replaces the drawn position, velocity and clock, the fixed roll/pitch/yaw the drawn
  // attitude: those P0 groups contribute nothing.
  EXPECT_FALSE(has(SourceGroup::kInitialAttitude));
  EXPECT_FALSE(has(SourceGroup::kInitialPosition));
  EXPECT_FALSE(has(SourceGroup::kInitialVelocity));
  EXPECT_FALSE(has(SourceGroup::kInitialClock));
}

TEST(LinCovBudget, SplitAxesAddUpToTheirGroups) {
  Scenario s = default_scenario();
  s.gnss.rate_hz = 2.0;
  s.record.every_n_gps_epochs = 20;
  const PreparedScenario prep = prepare_scenario(s);
  NominalPass nom = build_nominal(prep);
  const std::vector<BudgetTime> times = budget_times(prep.scenario, nom, {});
  add_record_epochs(nom, times);
  const Budget whole = compute_budget(prep.scenario, nom, times);
  const Budget split = compute_budget(prep.scenario, nom, times, true);
  EXPECT_LT(split.max_sum_error, 1e-9);
  EXPECT_GT(split.groups.size(), whole.groups.size());
  const std::size_t k = split.time_record.back();
  for (std::size_t g = 0; g < whole.groups.size(); ++g) {
    double axes = 0.0;
    int n = 0;
    for (std::size_t j = 0; j < split.groups.size(); ++j)
      if (split.groups[j] == whole.groups[g]) {
        axes += split.contribution[j][k][kHorizontalPosition];
        n += split.axis[j] >= 0 ? 1 : 0;
      }
    EXPECT_EQ(n > 0, splits_by_axis(whole.groups[g])) << whole.keys[g];
    EXPECT_NEAR(axes, whole.contribution[g][k][kHorizontalPosition], 1e-9 * whole.total[k][kHorizontalPosition])
        << whole.keys[g];
  }
}

TEST(LinCovBudget, RejectsTimesOutsideTheRun) {
  const PreparedScenario prep = prepare_scenario(default_scenario());
  const NominalPass nom = build_nominal(prep);
  EXPECT_THROW(budget_times(prep.scenario, nom, {-1.0}), std::invalid_argument);
  EXPECT_THROW(budget_times(prep.scenario, nom, {1e6}), std::invalid_argument);
}

}  // namespace
}  // namespace navmc::lincov
