// The recorded attitude error as small angles about north/east/down (EpochRecord::
// att_error_ned_deg, Groves' delta psi_nb^n: C_hat_b_n = (I - [delta psi x]) C_b_n), checked
// against two independent computations at every record of a run that starts with a fixed
// attitude error of several degrees and flies turns and a climb:
//  - from the recorded roll/pitch/yaw of truth and estimate through the attitude module (the
//    exact rotation C_b_n C_hat_b_n^T and its small-angle extraction);
//  - the ECEF attitude error state (`error`, att_x..z) rotated to NED at the true position;
// and, at t = 0 before any update, the fixed error of `[filter.initial_error] attitude_ned_deg`.
#include <gtest/gtest.h>

#include "navmc/attitude/rotation.hpp"
#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"
#include "navmc/units.hpp"

#include <cmath>
#include <string>

namespace navmc {
namespace {

// A fixed initial attitude error large enough that the small-angle extraction differs from the
// exact one (|psi| ~ 6 deg), and no satellites at t = 0, so the first record is the initial
// estimate itself.
const char* kScenario = R"(
seed = 11
[imu]
rate_hz = 100
grade = "tactical"
[trajectory]
start_lat_deg = 52.0
start_lon_deg = -1.0
start_height_m = 1000
speed_mps = 80
heading_deg = 30
[[trajectory.segment]]
kind = "turn"
turn_rate_dps = 6
duration_s = 15
[[trajectory.segment]]
kind = "climb"
climb_rate_mps = 10
duration_s = 15
[gnss]
clock_initial_bias_sigma_m = 10
clock_initial_drift_sigma_mps = 0.1
[[gnss.outage]]
start_s = 0
duration_s = 0.05
kind = "full"
[filter]
coupling = "tight"
attitude_sigma_deg = 3
[filter.initial_error]
attitude_ned_deg = [2.0, -1.5, 5.5]
)";

Euler rpy(const NavComponents& c) {
  return {c[kNavRoll] * units::kDeg, c[kNavPitch] * units::kDeg, c[kNavYaw] * units::kDeg};
}

// vee of the skew-symmetric part of A (A = [a x] for a skew matrix).
Eigen::Vector3d vee_skew(const Eigen::Matrix3d& A) {
  return 0.5 * Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

TEST(AttErrorNed, MatchesTheEulerAttitudesAndTheRotatedErrorState) {
  const PreparedScenario p = prepare_scenario(parse_scenario_string(kScenario, "att_ned.toml", ""));
  const RunResult run = run_single(p, 0);
  ASSERT_EQ(run.status, RunStatus::kOk) << run.reason;
  ASSERT_GT(run.records.size(), 25u);

  const EpochRecord& r0 = run.records.front();
  ASSERT_EQ(r0.n_satellites, 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r0.att_error_ned_deg(i), Eigen::Vector3d(2.0, -1.5, 5.5)(i), 1e-9) << i;

  double largest = 0.0, largest_small_angle_gap = 0.0;
  for (const EpochRecord& r : run.records) {
    SCOPED_TRACE(r.t);
    const Eigen::Vector3d psi_ned = r.att_error_ned_deg * units::kDeg;  // (rad)
    // (1) The error state rotated to NED at the true position.
    const Eigen::Matrix3d C_n_e =
        EarthModel::C_n_e(r.truth_states[kNavLat] * units::kDeg, r.truth_states[kNavLon] * units::kDeg);
    const Eigen::Vector3d from_state = C_n_e.transpose() * r.error.segment<3>(state::kAtt);
    EXPECT_LT((psi_ned - from_state).norm(), 1e-12);

    // (2) From the Euler angles: C_hat_b_n C_b_n^T = exp(-[psi x]). The estimate's Euler angles
    // are w.r.t. the NED frame at the estimated position, which differs from the true one by
    // about |position error| / R (< 1e-5 rad here).
    const Eigen::Matrix3d C_true = euler_to_dcm(rpy(r.truth_states));
    const Eigen::Matrix3d C_est = euler_to_dcm(rpy(r.estimate_states));
    const Eigen::Vector3d exact = -log_so3(C_est * C_true.transpose());
    const double frame = 1e-5;
    EXPECT_LT((psi_ned - exact).norm(), frame);
    // Small-angle extraction, (I - C_hat_b_n C_b_n^T) = [psi x] to first order: the skew part is
    // sin|psi| / |psi| psi, so the gap is below |psi|^3 / 6.
    const Eigen::Vector3d small = vee_skew(Eigen::Matrix3d::Identity() - C_est * C_true.transpose());
    const double a = exact.norm();
    EXPECT_LT((psi_ned - small).norm(), a * a * a / 6.0 + frame);
    largest = std::max(largest, a);
    largest_small_angle_gap = std::max(largest_small_angle_gap, (small - exact).norm());
  }
  // The run exercised large angles (so (2) tells the exact and the small-angle forms apart).
  EXPECT_GT(largest, 5.0 * units::kDeg);
  EXPECT_GT(largest_small_angle_gap, 10.0 * 1e-5);
}

}  // namespace
}  // namespace navmc
