// Error-free INS over the Groves aircraft profile: perfect increments must reproduce the truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "ins_test_util.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/trajectory/profile_import.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

struct MaxErrors {
  double position = 0.0;  // m
  double velocity = 0.0;  // m/s
  double attitude = 0.0;  // rad
};

MaxErrors run_free_inertial(const EarthModel& earth, const Trajectory& traj) {
  MaxErrors m;
  NavState ins = traj.states.front();
  for (std::size_t k = 0; k < traj.imu.size(); ++k) {
    ins = strapdown_update(earth, ins, traj.imu[k]);
    const test::NedError e = test::ned_error(earth, ins, traj.states[k + 1]);
    m.position = std::max(m.position, e.dr_n.norm());
    m.velocity = std::max(m.velocity, e.dv_n.norm());
    m.attitude = std::max(m.attitude, e.attitude);
  }
  return m;
}

const std::string kProfile3 = std::string(NAVMC_SOURCE_DIR) + "/data/profiles/groves_profile_3.csv";

// Free inertial (no vertical hold): the truth is consistent with the mechanization, so only
// rounding is left, which the vertical channel amplifies by cosh(418 s / 571 s) ~ 1.3.
TEST(InsProfileTest, ErrorFreeInsFollowsAircraftProfile) {
  const EarthModel& earth = EarthModel::wgs84();
  const ProfileImport imp = import_profile_csv(earth, kProfile3);
  ASSERT_NEAR(imp.trajectory.duration(), 418.0, 0.011);
  const MaxErrors m = run_free_inertial(earth, imp.trajectory);
  std::printf("profile 3 (418 s), re-integrated truth: max errors %.3g m, %.3g m/s, %.3g deg\n",
              m.position, m.velocity, m.attitude / units::kDeg);
  EXPECT_LT(m.position, 1.0);
  EXPECT_LT(m.attitude, 0.01 * units::kDeg);
}

// With the file's own positions as truth the INS still uses the file's velocities, so it drifts
// from the file by the file's own position/velocity inconsistency (reported, loosely bounded).
TEST(InsProfileTest, FilePositionsDifferByTheirOwnInconsistency) {
  const EarthModel& earth = EarthModel::wgs84();
  ProfileImportOptions opt;
  opt.position_source = ProfilePositionSource::kFile;
  const ProfileImport imp = import_profile_csv(earth, kProfile3, opt);
  const MaxErrors m = run_free_inertial(earth, imp.trajectory);
  std::printf("profile 3, file positions as truth: max errors %.3g m, %.3g m/s, %.3g deg; "
              "file drift vs re-integration %.3g m (max), %.3g m (final), step residual max "
              "%.3g m rms %.3g m\n",
              m.position, m.velocity, m.attitude / units::kDeg, imp.consistency.max_drift,
              imp.consistency.final_drift, imp.consistency.max_step_residual,
              imp.consistency.rms_step_residual);
  EXPECT_LT(m.attitude, 0.01 * units::kDeg);
  EXPECT_LT(m.position, 3.0 * imp.consistency.max_drift + 1.0);
}

}  // namespace
}  // namespace navmc
