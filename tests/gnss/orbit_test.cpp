// OrbitModel: the Taylor series of SatelliteJet against fresh evaluations, and the speed/radius
// bounds that the simulator's visibility pre-screen skipping relies on.
#include "navmc/gnss/orbit.hpp"

#include "navmc/gnss/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace navmc {
namespace {

// Ephemeris-like elements with every term that enters the jet non-zero (e, delta_n, idot, af1).
OrbitElements ephemeris_like() {
  OrbitElements el;
  el.prn = 11;
  el.t_ref = GpsTime{2082, 147456.0};
  el.sqrt_a = 5153.7;
  el.e = 0.02;
  el.i0 = 0.95;
  el.Omega0 = -2.1;
  el.omega = 0.7;
  el.M0 = 1.3;
  el.Omega_dot = -8.1e-9;
  el.delta_n = 4.5e-9;
  el.idot = 5e-10;
  el.af0 = 1e-4;
  el.af1 = 2e-12;
  return el;
}

TEST(OrbitModel, EvaluateOrbitIsTheModel) {
  const OrbitElements el = ephemeris_like();
  const OrbitModel m(el);
  for (double tk : {-3000.0, 0.0, 12345.6}) {
    const SatelliteState a = evaluate_orbit(el, tk), b = m.evaluate(tk);
    EXPECT_EQ(a.r_ej_e, b.r_ej_e);
    EXPECT_EQ(a.v_ej_e, b.v_ej_e);
    EXPECT_EQ(a.clock_bias, b.clock_bias);
  }
}

TEST(OrbitModel, JetMatchesEvaluationOverLightTimeSteps) {
  // The light-time iteration moves the satellite by at most ~0.03 s. The Taylor truncation there is
  // < 1e-15 m / 1e-13 m/s (header), so what remains is the rounding of evaluate() itself: the mean
  // anomaly M = M0 + n tk (~ 1e-15 rad at tk ~ 1e4 s) times |r| = 2.7e7 m, i.e. up to ~1e-7 m; the
  // velocity rounds at ~ 1e-12 m/s. Without the jerk term the velocity error would be
  // |j| dt^2 / 2 ~ 5e-8 m/s at 0.03 s, without the acceleration the position error ~ 2.5e-4 m.
  const OrbitElements el = ephemeris_like();
  const OrbitModel m(el);
  double worst_r = 0.0, worst_v = 0.0, worst_clk = 0.0;
  for (double tk : {-7200.0, 0.0, 5000.0, 20000.0}) {
    const SatelliteJet jet = m.jet(tk);
    EXPECT_EQ(jet.at(0.0).r_ej_e, jet.state.r_ej_e);
    for (double dt : {-0.03, -0.015, -0.005, 0.004, 0.012, 0.03}) {
      const SatelliteState a = jet.at(dt), b = m.evaluate(tk + dt);
      worst_r = std::max(worst_r, (a.r_ej_e - b.r_ej_e).norm());
      worst_v = std::max(worst_v, (a.v_ej_e - b.v_ej_e).norm());
      worst_clk = std::max(worst_clk, std::abs(a.clock_bias - b.clock_bias));
    }
  }
  std::printf("jet vs evaluate: %.2e m, %.2e m/s, clock %.2e s\n", worst_r, worst_v, worst_clk);
  EXPECT_LT(worst_r, 3e-7);
  EXPECT_LT(worst_v, 1e-10);
  EXPECT_LT(worst_clk, 1e-18);
}

TEST(OrbitModel, SpeedAndRadiusBoundsHold) {
  const OrbitElements el = ephemeris_like();
  const OrbitModel m(el);
  double v_max = 0.0, r_min = 1e300;
  for (double tk = 0.0; tk < 86400.0; tk += 60.0) {
    const SatelliteState s = m.evaluate(tk);
    v_max = std::max(v_max, s.v_ej_e.norm());
    r_min = std::min(r_min, s.r_ej_e.norm());
  }
  EXPECT_LE(v_max, m.max_speed());
  EXPECT_GE(r_min, m.min_radius());
  // ...and not uselessly loose: ECEF speed of GPS ~ 3.2 km/s, bound = perigee speed 3.95 km/s +
  // w |r| 1.94 km/s (the two never add up fully), so about 1.8x.
  EXPECT_LT(m.max_speed(), 2.0 * v_max);
  EXPECT_GT(m.min_radius(), 0.999 * r_min);
}

}  // namespace
}  // namespace navmc
