// `[filter.initial_error]`: fixed initial estimation errors reach the filter exactly (the first
// record, taken before any update, shows them), blocks not fixed keep their P0 draw, and fixed
// errors mark the scenario as not matched to the truth.
#include <gtest/gtest.h>

#include <string>

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

// 20 s stationary, tight coupling, no satellites at t = 0 (a full outage over the first epoch),
// so the record at t = 0 is the initial estimate itself.
std::string scenario(const std::string& initial_error) {
  return R"(
seed = 5
[trajectory]
source = "stationary"
lat_deg = 47.0
lon_deg = 8.0
height_m = 500
yaw_deg = 30
duration_s = 20
[gnss]
clock_initial_bias_sigma_m = 10
clock_initial_drift_sigma_mps = 0.1
[[gnss.outage]]
start_s = 0
duration_s = 0.05
kind = "full"
[filter]
coupling = "tight"
[filter.initial_error]
)" + initial_error;
}

EpochRecord first_record(const std::string& initial_error) {
  const PreparedScenario p = prepare_scenario(parse_scenario_string(scenario(initial_error), "ie.toml", ""));
  const RunResult r = run_single(p, 0);
  EXPECT_EQ(r.status, RunStatus::kOk) << r.reason;
  EXPECT_FALSE(r.records.empty());
  EXPECT_EQ(r.records.front().n_satellites, 0);
  return r.records.front();
}

Eigen::Matrix3d C_n_e() { return EarthModel::C_n_e(47.0 * units::kDeg, 8.0 * units::kDeg); }

TEST(InitialError, FixedBlocksReachTheFilterExactly) {
  const EpochRecord r = first_record(R"(
position_ned_m = [10, -5, 2]
velocity_ned_mps = [0.3, -0.2, 0.1]
attitude_rpy_deg = [0.5, -0.3, 2]
accel_bias_ug = [500, -200, 100]
gyro_bias_dph = [3, -1, 2]
clock_bias_m = 25
clock_drift_mps = -0.4
)");
  EXPECT_LT((r.pos_error_ned - Eigen::Vector3d(10, -5, 2)).norm(), 1e-6);
  EXPECT_LT((r.vel_error_ned - Eigen::Vector3d(0.3, -0.2, 0.1)).norm(), 1e-12);
  EXPECT_LT((r.att_error_rpy_deg - Eigen::Vector3d(0.5, -0.3, 2)).norm(), 1e-9);
  EXPECT_LT((r.error.segment<3>(state::kBa) - Eigen::Vector3d(500, -200, 100) * units::kMicroG).norm(), 1e-15);
  EXPECT_LT((r.error.segment<3>(state::kBg) - Eigen::Vector3d(3, -1, 2) * units::kDegPerHour).norm(), 1e-18);
  EXPECT_NEAR(r.error(state::kClkBias), 25.0, 1e-9);
  EXPECT_NEAR(r.error(state::kClkDrift), -0.4, 1e-12);
}

TEST(InitialError, SmallAnglesAboutNedAreTheAttitudeState) {
  const EpochRecord r = first_record("attitude_ned_deg = [0.1, -0.2, 0.3]\n");
  const Eigen::Vector3d psi_n = C_n_e().transpose() * r.error.segment<3>(state::kAtt);
  EXPECT_LT((psi_n - Eigen::Vector3d(0.1, -0.2, 0.3) * units::kDeg).norm(), 1e-15);
}

TEST(InitialError, BlocksNotFixedKeepTheirDraw) {
  const EpochRecord drawn = first_record("");
  const EpochRecord fixed = first_record("clock_bias_m = 25\n");
  EXPECT_NE(drawn.error(state::kClkBias), fixed.error(state::kClkBias));
  for (int i = 0; i < state::kNx; ++i) {
    if (i == state::kClkBias) continue;
    EXPECT_EQ(drawn.error(i), fixed.error(i)) << state::kStateNames[static_cast<std::size_t>(i)];
  }
  // The drawn attitude error is not the fixed one of the test above (the fix does something).
  EXPECT_GT((C_n_e().transpose() * drawn.error.segment<3>(state::kAtt) -
             Eigen::Vector3d(0.1, -0.2, 0.3) * units::kDeg).norm(), 1e-6);
}

}  // namespace
}  // namespace navmc
