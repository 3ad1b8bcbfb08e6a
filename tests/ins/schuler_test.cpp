// Schuler oscillation of a stationary free-inertial INS with a horizontal accelerometer bias.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ins_test_util.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/trajectory/stationary_trajectory.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

using units::kDeg;

// Stationary, level, heading north at 45 deg latitude; bias b on body x (north) for 3 h at
// 20 Hz (stationary, so the mechanization's truncation error is nil at any rate). The north
// velocity error is (b / w_s) sin(w_s t), modulated by the slow Foucault rotation (period
// 2 pi / (omega_ie sin lat) ~ 34 h), so its zero crossings are half a Schuler period apart.
// Vertical channel: held to truth after each step (test::hold_vertical, height and down velocity
// reset), because free-inertial height diverges with time constant ~ 9.5 min.
TEST(SchulerTest, HorizontalErrorOscillatesWithSchulerPeriod) {
  const EarthModel& earth = EarthModel::wgs84();
  StationaryConfig cfg;
  cfg.lat = 45.0 * kDeg;
  cfg.imu_rate = 20.0;
  cfg.duration = 1.0;
  const Trajectory traj = generate_stationary(earth, cfg);
  const NavState truth = traj.states.front();
  const double b = 1e-3;  // m/s^2
  ImuIncrement d = traj.imu.front();
  d.dv_ib_b.x() += b * d.dt;

  const double T = 3.0 * units::kHour;
  const long n = std::lround(T / d.dt);
  NavState ins = truth;
  double prev_vn = 0.0;
  double max_north = 0.0;
  std::vector<double> crossings;
  for (long k = 1; k <= n; ++k) {
    ins = strapdown_update(earth, ins, d);
    test::hold_vertical(earth, ins, truth);
    const double t = static_cast<double>(k) * d.dt;
    const test::NedError e = test::ned_error(earth, ins, truth);
    max_north = std::max(max_north, e.dr_n.x());
    const double vn = e.dv_n.x();
    if (k > 1 && ((prev_vn > 0.0) != (vn > 0.0))) {
      // Linear interpolation of the crossing inside the last step.
      crossings.push_back(t - d.dt * vn / (vn - prev_vn));
    }
    prev_vn = vn;
  }
  ASSERT_GE(crossings.size(), 3u);
  const double period =
      2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double R = std::sqrt(earth.meridian_radius(cfg.lat) * earth.transverse_radius(cfg.lat));
  const double g = earth.gravity_ecef(truth.r_eb_e).norm();
  const double period_theory = 2.0 * units::kPi * std::sqrt(R / g);
  std::printf("Schuler: %zu zero crossings, period %.2f min (2 pi sqrt(R/g) = %.2f min), "
              "max north error %.1f m (2 b / w_s^2 = %.1f m)\n",
              crossings.size(), period / 60.0, period_theory / 60.0, max_north,
              2.0 * b * R / g);
  EXPECT_NEAR(period / 60.0, 84.4, 0.02 * 84.4);
  // Peak north error of (b / w_s^2)(1 - cos w_s t) is 2 b / w_s^2 = 2 b R / g.
  EXPECT_NEAR(max_north, 2.0 * b * R / g, 0.05 * 2.0 * b * R / g);
}

}  // namespace
}  // namespace navmc
