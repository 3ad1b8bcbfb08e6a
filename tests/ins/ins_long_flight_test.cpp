// Error-free INS over a one-hour generated flight with turns, climbs and speed changes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "ins_test_util.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/trajectory/segment_trajectory.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

using units::kDeg;

SegmentTrajectoryConfig one_hour_flight() {
  SegmentTrajectoryConfig c;
  c.start_lat = 40.0 * kDeg;
  c.start_lon = -3.0 * kDeg;
  c.start_height = 3000.0;
  c.speed = 150.0;
  c.heading = 10.0 * kDeg;
  using K = SegmentKind;
  // 12 blocks of 300 s: turn right, climb, turn left, descend, speed up and back.
  for (int i = 0; i < 12; ++i) {
    c.segments.push_back({K::kStraight, 40.0, 0.0, 0.0, 0.0});
    c.segments.push_back({K::kTurn, 45.0, 2.0 * kDeg, 0.0, 0.0});
    c.segments.push_back({K::kClimb, 40.0, 0.0, 8.0, 0.0});
    c.segments.push_back({K::kTurn, 30.0, -4.0 * kDeg, 0.0, 0.0});
    c.segments.push_back({K::kStraight, 25.0, 0.0, 0.0, 0.0});
    c.segments.push_back({K::kClimb, 40.0, 0.0, -8.0, 0.0});
    c.segments.push_back({K::kAccelerate, 20.0, 0.0, 0.0, 1.5});
    c.segments.push_back({K::kTurn, 30.0, 3.0 * kDeg, 0.0, 0.0});
    c.segments.push_back({K::kAccelerate, 20.0, 0.0, 0.0, -1.5});
    c.segments.push_back({K::kStraight, 10.0, 0.0, 0.0, 0.0});
  }
  return c;
}

// Free inertial: the truth positions come from RK4 kinematics, not from the trapezoidal rule, so
// the INS integrates the per-step residual (~dt^3 r''' / 12) and the vertical channel amplifies
// it; the bound is the task's 10 m.
TEST(InsLongFlightTest, ErrorFreeInsFollowsOneHourFlight) {
  const EarthModel& earth = EarthModel::wgs84();
  const SegmentTrajectoryConfig cfg = one_hour_flight();
  ASSERT_FALSE(cfg.validate().has_value()) << *cfg.validate();
  const Trajectory traj = generate_segment_trajectory(earth, cfg);
  ASSERT_NEAR(traj.duration(), 3600.0, 1e-6);
  NavState ins = traj.states.front();
  double max_pos = 0.0;
  double max_horiz = 0.0;
  double max_att = 0.0;
  for (std::size_t k = 0; k < traj.imu.size(); ++k) {
    ins = strapdown_update(earth, ins, traj.imu[k]);
    const test::NedError e = test::ned_error(earth, ins, traj.states[k + 1]);
    max_pos = std::max(max_pos, e.dr_n.norm());
    max_horiz = std::max(max_horiz, e.dr_n.head<2>().norm());
    max_att = std::max(max_att, e.attitude);
  }
  std::printf("1 h flight (%zu states): max position error %.3g m (horizontal %.3g m), attitude "
              "%.3g deg; max trapezoid residual %.3g m\n",
              traj.size(), max_pos, max_horiz, max_att / kDeg, max_trapezoid_residual(traj));
  EXPECT_LT(max_pos, 10.0);
  EXPECT_LT(max_att, 1e-6 * kDeg);
}

}  // namespace
}  // namespace navmc
