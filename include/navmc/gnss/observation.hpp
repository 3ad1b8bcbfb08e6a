#pragma once
/// @file
/// One epoch of GPS measurements as the receiver hands them to a filter.
///
/// Measurement models (all SI, metres and metres per second; Groves 2nd ed. eqs. 8.35-8.36, 8.44):
///   rho_j    = |C_s r_ej_e(t_tx) - r_eb_e(t_rx)| + c dt_rx + (errors)
///   rhodot_j = u_bj_e . (C_s (v_ej_e + Omega_ie r_ej_e) - (v_eb_e + Omega_ie r_eb_e)) + c ddt_rx + (noise)
/// with C_s = C_sagnac(tau) the Earth rotation during the light time tau = range / c, Omega_ie the
/// skew-symmetric matrix of the Earth rate, u_bj_e the unit vector from the receiver to C_s r_ej_e.
/// The geometric terms are line_of_sight() in gnss/geometry.hpp (used by the simulator and the
/// filters' predictions, filter/tc_measurement_model.hpp); the error terms are listed in
/// gnss/gnss_simulator.hpp. The satellite position and velocity given here are those the receiver
/// computes from the broadcast ephemeris at the transmission time, in ECEF at transmission time
/// (Sagnac rotation NOT applied), with the satellite clock already corrected.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace navmc {

/// Per-satellite event flags (bit mask), recorded with each observation epoch.
enum GnssEventFlags : std::uint32_t {
  kEventNone = 0,
  kEventFullOutage = 1u << 0,     ///< scheduled full outage active
  kEventPartialOutage = 1u << 1,  ///< scheduled partial outage active (satellites removed)
  kEventJamming = 1u << 2,        ///< jammer J/S above zero
  kEventRandomDropout = 1u << 3,  ///< at least one satellite dropped at random this epoch
  kEventLossOfLock = 1u << 4,     ///< at least one satellite below the C/N0 tracking threshold
};

struct SatelliteObservation {
  int prn = 0;                                        ///< satellite PRN (1..32) or slot index
  Eigen::Vector3d r_ej_e = Eigen::Vector3d::Zero();   ///< satellite position at t_tx, ECEF at t_tx (m)
  Eigen::Vector3d v_ej_e = Eigen::Vector3d::Zero();   ///< satellite velocity at t_tx, ECEF (m/s)
  double pseudorange = 0.0;                           ///< rho (m)
  double pseudorange_rate = 0.0;                      ///< rhodot (m/s)
  double sigma_pseudorange = 0.0;    ///< 1-sigma the receiver reports for rho (m)
  double sigma_pseudorange_rate = 0.0;  ///< 1-sigma the receiver reports for rhodot (m/s)
  /// 1-sigma of the white tracking noise alone in rho (m): equal to sigma_pseudorange when the
  /// receiver reports tracking sigmas, smaller when it reports the UERE. A filter that estimates
  /// the correlated range errors takes its R from this one (FilterConfig::measurement_sigma).
  double sigma_pseudorange_tracking = 0.0;
  double cn0_dbhz = 0.0;             ///< carrier-to-noise density (dB-Hz)
  double elevation = 0.0;            ///< elevation at the true receiver position (rad)
  double azimuth = 0.0;              ///< azimuth from north, clockwise (rad)
};

struct GnssEpoch {
  double t = 0.0;                     ///< receive time since run start, true GPS time (s)
  std::uint32_t events = kEventNone;  ///< GnssEventFlags active during this epoch
  int n_visible = 0;                  ///< satellites above the mask before outages/jamming
  std::vector<SatelliteObservation> sats;  ///< tracked satellites, sorted by PRN
};

}  // namespace navmc
