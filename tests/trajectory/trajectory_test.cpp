// Trajectory container: construction checks, lookup and interpolation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "navmc/attitude/rotation.hpp"
#include "navmc/trajectory/segment_trajectory.hpp"
#include "navmc/trajectory/stationary_trajectory.hpp"
#include "navmc/trajectory/trajectory.hpp"

namespace navmc {
namespace {

const EarthModel& earth() { return EarthModel::wgs84(); }

TEST(TrajectoryTest, MakeTrajectoryRejectsBadInput) {
  NavState a;
  EXPECT_THROW(make_trajectory(earth(), {a}), std::invalid_argument);
  NavState b = a;
  b.t = 0.01;
  NavState c = a;
  c.t = 0.025;  // off the 0.0125 s grid by 2.5 ms
  EXPECT_THROW(make_trajectory(earth(), {a, b, c}), std::invalid_argument);
  EXPECT_THROW(make_trajectory(earth(), {b, a}), std::invalid_argument);
}

TEST(TrajectoryTest, LookupAndBounds) {
  StationaryConfig cfg;
  cfg.duration = 2.0;
  const Trajectory traj = generate_stationary(earth(), cfg);
  EXPECT_EQ(traj.size(), 201u);
  EXPECT_EQ(traj.imu.size(), 200u);
  EXPECT_DOUBLE_EQ(traj.duration(), 2.0);
  EXPECT_EQ(traj.index_at(0.1), 10u);
  EXPECT_EQ(traj.index_at(0.1049), 10u);
  EXPECT_EQ(traj.index_at(2.0), 200u);
  EXPECT_THROW(traj.index_at(2.1), std::out_of_range);
  EXPECT_THROW(traj.state_at(-0.001), std::out_of_range);
  EXPECT_THROW(traj.state_at(2.001), std::out_of_range);
  // Stationary on the ground: |mean specific force| is local gravity (~9.80 m/s^2).
  EXPECT_NEAR(traj.mean_f_ib_b(0).norm(), earth().gravity_ecef(traj.states[0].r_eb_e).norm(), 1e-9);
  EXPECT_NEAR(traj.mean_omega_ib_b(0).norm(), earth().omega_ie(), 1e-15);
}

// Interpolating a 100 Hz trajectory half-way between samples against the sample of the same
// flight generated at 200 Hz. Expected errors: Hermite position ~dt^4 r''''/384, linear velocity
// ~dt^2 a'/8 (a' <= 1 m/s^3 here -> ~1e-5 m/s), attitude geodesic ~dt^2 omega' / 8.
TEST(TrajectoryTest, StateAtInterpolatesBetweenSamples) {
  SegmentTrajectoryConfig cfg = default_flight();
  const Trajectory t100 = generate_segment_trajectory(earth(), cfg);
  cfg.imu_rate = 200.0;
  cfg.substeps = 1;
  const Trajectory t200 = generate_segment_trajectory(earth(), cfg);
  double max_dr = 0.0;
  double max_dv = 0.0;
  double max_att = 0.0;
  for (std::size_t k = 1; k + 1 < t200.size(); k += 2) {
    const NavState& ref = t200.states[k];
    const NavState s = t100.state_at(ref.t);
    max_dr = std::max(max_dr, (s.r_eb_e - ref.r_eb_e).norm());
    max_dv = std::max(max_dv, (s.v_eb_e - ref.v_eb_e).norm());
    max_att = std::max(max_att, log_so3(ref.C_b_e.transpose() * s.C_b_e).norm());
  }
  std::printf("state_at mid-sample vs 200 Hz truth: %.3g m, %.3g m/s, %.3g rad\n", max_dr, max_dv,
              max_att);
  EXPECT_LT(max_dr, 1e-5);
  EXPECT_LT(max_dv, 1e-4);
  EXPECT_LT(max_att, 1e-4);
  // On a sample the stored state comes back unchanged.
  const NavState s = t100.state_at(t100.states[1234].t);
  EXPECT_EQ(s.r_eb_e, t100.states[1234].r_eb_e);
  EXPECT_EQ(s.C_b_e, t100.states[1234].C_b_e);
}

}  // namespace
}  // namespace navmc
