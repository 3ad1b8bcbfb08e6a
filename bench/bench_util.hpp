#pragma once
// Shared fixtures of the benchmark suite: a nominal flight state, synthetic satellite epochs and
// the scenarios of the whole-trajectory and campaign benchmarks. Benchmarks are not tests: they
// assert nothing about time; they only refuse to report a number when the filter diverged.

#include "navmc/attitude/rotation.hpp"
#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/gnss/geometry.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/random/philox_stream.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/units.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace navmc::bench {

inline constexpr std::uint64_t kSeed = 20240607;
inline constexpr double kImuDt = 0.01;     ///< 100 Hz IMU (s)
inline constexpr int kImuPerGps = 10;      ///< 10 Hz GPS

/// 45 N, 10 E, 1 km, 50 m/s N + 80 m/s E, slight climb and bank.
inline NavState nominal_nav() {
  const EarthModel& earth = EarthModel::wgs84();
  const double lat = 45.0 * units::kDeg, lon = 10.0 * units::kDeg;
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(lat, lon);
  NavState nav;
  nav.t = 100.0;
  nav.r_eb_e = earth.geodetic_to_ecef({lat, lon, 1000.0});
  nav.v_eb_e = C_n_e * Eigen::Vector3d(50.0, 80.0, -2.0);
  nav.C_b_e = C_n_e * euler_to_dcm({0.1, 0.05, 1.0});
  return nav;
}

/// Gently turning, level flight increments (measured = true + small biases).
inline ImuIncrement imu_step(double t) {
  ImuIncrement imu;
  imu.t = t;
  imu.dt = kImuDt;
  imu.dtheta_ib_b = Eigen::Vector3d(0.01 + 1e-5, -0.02 - 2e-5, 0.05 + 1.5e-5) * kImuDt;
  imu.dv_ib_b = Eigen::Vector3d(0.5 + 3e-3, 0.2 - 2e-3, -9.81 + 5e-3) * kImuDt;
  return imu;
}

/// n satellites spread over the sky of `nav` (elevations 10..80 deg) on a 26 560 km sphere,
/// observations from the truth plus seeded noise (3 m, 0.1 m/s).
inline GnssEpoch make_epoch(const NavState& nav, int n, std::uint32_t run = 0) {
  const EarthModel& earth = EarthModel::wgs84();
  const Geodetic g = earth.ecef_to_geodetic(nav.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const PhiloxStream code(kSeed, run, NoiseSource::kGnssCode);
  const PhiloxStream rate(kSeed, run, NoiseSource::kGnssRate);
  GnssEpoch ep;
  ep.t = nav.t;
  ep.n_visible = n;
  for (int k = 0; k < n; ++k) {
    const double az = 2.399963229728653 * k + 0.3;
    const double el = (10.0 + 70.0 * ((k * 7) % 12) / 11.0) * units::kDeg;
    const Eigen::Vector3d d =
        C_n_e * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                -std::sin(el));
    const double R_orbit = 26.56e6;
    const double rd = nav.r_eb_e.dot(d);
    const double rho = -rd + std::sqrt(rd * rd - nav.r_eb_e.squaredNorm() + R_orbit * R_orbit);
    SatelliteObservation s;
    s.prn = k + 1;
    s.r_ej_e = nav.r_eb_e + rho * d;
    const Eigen::Vector3d ax =
        Eigen::Vector3d(std::sin(0.7 * k), std::cos(1.3 * k), 0.5).normalized();
    s.v_ej_e = 3.9e3 * ax.cross(s.r_ej_e).normalized() -
               Eigen::Vector3d(0.0, 0.0, kOmegaIeGps).cross(s.r_ej_e);
    s.sigma_pseudorange = 3.0;
    s.sigma_pseudorange_rate = 0.1;
    s.elevation = el;
    s.azimuth = az;
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, nav.r_eb_e, nav.v_eb_e);
    s.pseudorange = los.range + 2500.0 + 3.0 * code.normal(static_cast<std::uint64_t>(k));
    s.pseudorange_rate = los.range_rate + 30.0 + 0.1 * rate.normal(static_cast<std::uint64_t>(k));
    ep.sats.push_back(s);
  }
  return ep;
}

/// Filter configuration of the filter benchmarks: tactical-grade defaults, propagation every IMU
/// step (covariance_interval_steps = 1, the accurate and expensive setting).
inline filter::FilterConfig bench_filter_config() {
  filter::FilterConfig cfg;
  cfg.covariance_interval_steps = 1;
  return cfg;
}

/// Tactical IMU with every error term switched on (white noise, turn-on, Gauss-Markov and
/// random-walk biases, scale factor, misalignment, g-sensitivity, quantization).
inline ImuErrorModel all_terms_imu() {
  ImuErrorModel m = imu_grade("tactical");
  for (InertialSensorErrors* e : {&m.accel, &m.gyro}) {
    const bool acc = (e == &m.accel);
    const double unit = acc ? units::kMicroG : units::kDegPerHour;
    if (e->white_noise_density.isZero()) {
      e->white_noise_density.setConstant(acc ? 0.03 * units::kMPerSPerSqrtHour
                                             : 0.1 * units::kDegPerSqrtHour);
    }
    if (e->turn_on_bias_sigma.isZero()) e->turn_on_bias_sigma.setConstant(100.0 * unit);
    if (e->gauss_markov_sigma.isZero()) e->gauss_markov_sigma.setConstant(50.0 * unit);
    e->gauss_markov_tau.setConstant(300.0);
    if (e->bias_random_walk.isZero()) e->bias_random_walk.setConstant(1.0 * unit / 60.0);
    if (e->scale_factor_sigma.isZero()) e->scale_factor_sigma.setConstant(100e-6);
    if (e->misalignment_sigma == 0.0) e->misalignment_sigma = 0.1e-3;
    if (e->quantization == 0.0) e->quantization = acc ? 1e-6 : 1e-8;
  }
  if (m.gyro_g_sensitivity_sigma == 0.0) m.gyro_g_sensitivity_sigma = 1.0 * units::kDegPerHour / 9.81;
  return m;
}

/// Scenario of the whole-trajectory and campaign benchmarks: the built-in flight plan repeated
/// to `duration` seconds (straight legs, turns, climbs), tactical grade, 100 Hz IMU, nominal
/// 24-slot GPS at 10 Hz (about 10 satellites tracked), no outage, tightly coupled filter with
/// covariance propagation at every IMU step, records decimated to 1 Hz.
inline Scenario trajectory_scenario(double duration) {
  Scenario s = default_scenario();
  s.name = "bench";
  s.gnss.outages.clear();
  SegmentTrajectoryConfig& seg = s.trajectory.segments;
  const std::vector<FlightSegment> plan = seg.segments;
  seg.segments.clear();
  double total = 0.0;
  while (total < duration) {
    for (const FlightSegment& f : plan) {
      FlightSegment g = f;
      if (total + g.duration > duration) {
        g = FlightSegment{};
        g.kind = SegmentKind::kStraight;
        g.duration = std::max(duration - total, seg.transition);
      }
      seg.segments.push_back(g);
      total += g.duration;
      if (total >= duration) break;
    }
  }
  s.filter.covariance_interval_steps = 1;
  s.record.every_n_gps_epochs = 10;
  return s;
}

}  // namespace navmc::bench
