#pragma once
// Shared scenario helpers for the filter tests: a nominal flight state, the error-state "boxplus"
// used by the numerical Jacobians, synthetic satellites and seeded random covariances.

#include "navmc/attitude/rotation.hpp"
#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/geometry.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/random/philox_stream.hpp"
#include "navmc/units.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace navmc::filter::test {

inline constexpr std::uint64_t kSeed = 20240604;

/// Truth-like nominal state: 45 N, 10 E, 1 km, 50 m/s N + 80 m/s E, climbing 2 m/s.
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

inline InertialBiases nominal_biases() {
  InertialBiases b;
  b.b_a = Eigen::Vector3d(3e-3, -2e-3, 5e-3);
  b.b_g = Eigen::Vector3d(1e-5, -2e-5, 1.5e-5);
  return b;
}

/// x_hat = x (+) dx with the state_layout.hpp convention (dx = x_hat - x, C_hat = exp(-psi) C).
inline void boxplus(const state::StateVec& dx, const NavState& nav, const InertialBiases& b,
                    const ClockState& c, NavState& nav_hat, InertialBiases& b_hat,
                    ClockState& c_hat) {
  nav_hat = nav;
  nav_hat.r_eb_e += dx.segment<3>(state::kPos);
  nav_hat.v_eb_e += dx.segment<3>(state::kVel);
  nav_hat.C_b_e = exp_so3(-dx.segment<3>(state::kAtt)) * nav.C_b_e;
  b_hat.b_a = b.b_a + dx.segment<3>(state::kBa);
  b_hat.b_g = b.b_g + dx.segment<3>(state::kBg);
  c_hat.bias = c.bias + dx(state::kClkBias);
  c_hat.drift = c.drift + dx(state::kClkDrift);
}

/// Typical 1-sigma per error state, used for perturbation steps and dimensionless comparisons.
inline state::StateVec typical_sigma() {
  state::StateVec s;
  s << 5, 5, 5, 0.05, 0.05, 0.05, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-5, 1e-5, 1e-5, 30, 1;
  return s;
}

/// n satellites spread over the sky of `nav` (elevations 10..80 deg), on a 26 560 km orbit
/// sphere with 3.9 km/s velocities; observations generated from the truth (nav, clock) with
/// line_of_sight() plus seeded noise (sigma 3 m, 0.1 m/s).
inline GnssEpoch make_epoch(const NavState& nav, const ClockState& clock, int n,
                            std::uint32_t run = 0, bool noise = true) {
  const EarthModel& earth = EarthModel::wgs84();
  const Geodetic g = earth.ecef_to_geodetic(nav.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const PhiloxStream code(kSeed, run, NoiseSource::kGnssCode);
  const PhiloxStream rate(kSeed, run, NoiseSource::kGnssRate);
  GnssEpoch ep;
  ep.t = nav.t;
  ep.n_visible = n;
  for (int k = 0; k < n; ++k) {
    const double az = 2.399963229728653 * k + 0.3;  // golden-angle spiral in azimuth
    const double el = (10.0 + 70.0 * ((k * 7) % 12) / 11.0) * units::kDeg;
    const Eigen::Vector3d d_n(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              -std::sin(el));
    const Eigen::Vector3d d = C_n_e * d_n;
    // |r + rho d| = R_orbit -> rho = -r.d + sqrt((r.d)^2 - |r|^2 + R^2).
    const double R_orbit = 26.56e6;
    const double rd = nav.r_eb_e.dot(d);
    const double rho = -rd + std::sqrt(rd * rd - nav.r_eb_e.squaredNorm() + R_orbit * R_orbit);
    SatelliteObservation s;
    s.prn = k + 1;
    s.r_ej_e = nav.r_eb_e + rho * d;
    const Eigen::Vector3d ax = Eigen::Vector3d(std::sin(0.7 * k), std::cos(1.3 * k), 0.5).normalized();
    s.v_ej_e = 3.9e3 * ax.cross(s.r_ej_e).normalized() -
               Eigen::Vector3d(0.0, 0.0, kOmegaIeGps).cross(s.r_ej_e);
    s.sigma_pseudorange = 3.0;
    s.sigma_pseudorange_rate = 0.1;
    s.elevation = el;
    s.azimuth = az;
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, nav.r_eb_e, nav.v_eb_e);
    s.pseudorange = los.range + clock.bias + (noise ? 3.0 * code.normal(k) : 0.0);
    s.pseudorange_rate = los.range_rate + clock.drift + (noise ? 0.1 * rate.normal(k) : 0.0);
    ep.sats.push_back(s);
  }
  return ep;
}

/// Seeded random SPD covariance with diagonal scales `sigma` and random correlations
/// (P = D (B B^T / n + 0.2 I) D / 1.2, B standard normal).
template <int N>
Eigen::Matrix<double, N, N> random_covariance(const Eigen::Matrix<double, N, 1>& sigma,
                                              std::uint32_t run) {
  const PhiloxStream s(kSeed, run, NoiseSource::kInitialError, 7);
  Eigen::Matrix<double, N, N> B;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) B(i, j) = s.normal(static_cast<std::uint64_t>(i * N + j));
  }
  const Eigen::Matrix<double, N, N> C =
      (B * B.transpose() / N + 0.2 * Eigen::Matrix<double, N, N>::Identity()) / 1.2;
  const Eigen::Matrix<double, N, N> P = sigma.asDiagonal() * C * sigma.asDiagonal();
  return 0.5 * (P + P.transpose());
}

/// Seeded error-state draw e = L n (P = L L^T), n standard normal.
inline state::StateVec draw_error(const state::StateCov& P, std::uint32_t run) {
  const PhiloxStream s(kSeed, run, NoiseSource::kInitialError, 3);
  state::StateVec n;
  for (int i = 0; i < state::kNx; ++i) n(i) = s.normal(static_cast<std::uint64_t>(i));
  const Eigen::Matrix<double, state::kNx, state::kNx> L = P.llt().matrixL();
  return L * n;
}

}  // namespace navmc::filter::test
