#pragma once
/// @file
/// Keplerian (almanac / broadcast-ephemeris-like) satellite elements and their evaluation by the
/// IS-GPS-200 user algorithm (Table 20-IV; gnss.md §1.3) with the analytic velocity of Remondi /
/// gps-sdr-sim satpos(). Every constellation (nominal 24-slot, Walker, YUMA or SEM almanac) is
/// represented this way, so there is a single orbit code path.

#include "navmc/gnss/gps_time.hpp"

#include <Eigen/Core>

namespace navmc {

/// Elements of one satellite. Harmonic corrections are not modelled (almanac level, as RTKLIB
/// alm2pos()); delta_n and idot are kept so that ephemeris-like orbits can be expressed.
struct OrbitElements {
  int prn = 0;             ///< PRN (1..32) or slot number
  bool healthy = true;     ///< unhealthy satellites are never tracked
  GpsTime t_ref;           ///< reference time toa/toe (GPST)
  double sqrt_a = 0.0;     ///< square root of the semi-major axis (m^0.5)
  double e = 0.0;          ///< eccentricity (-)
  double i0 = 0.0;         ///< inclination at t_ref (rad)
  double Omega0 = 0.0;     ///< longitude of the ascending node at the start of week t_ref.week (rad)
  double omega = 0.0;      ///< argument of perigee (rad)
  double M0 = 0.0;         ///< mean anomaly at t_ref (rad)
  double Omega_dot = 0.0;  ///< rate of right ascension (rad/s)
  double delta_n = 0.0;    ///< mean-motion correction (rad/s)
  double idot = 0.0;       ///< inclination rate (rad/s)
  double af0 = 0.0;        ///< broadcast satellite clock offset at t_ref (s)
  double af1 = 0.0;        ///< broadcast satellite clock drift (s/s)
};

/// Satellite state from the elements at one GPS time.
struct SatelliteState {
  Eigen::Vector3d r_ej_e = Eigen::Vector3d::Zero();  ///< position, ECEF at that same instant (m)
  Eigen::Vector3d v_ej_e = Eigen::Vector3d::Zero();  ///< velocity w.r.t. ECEF, resolved in ECEF (m/s)
  double clock_bias = 0.0;   ///< broadcast satellite clock offset incl. relativistic term (s)
  double clock_drift = 0.0;  ///< broadcast satellite clock drift (s/s)
};

/// Evaluate the elements `tk` seconds after t_ref (tk = t - t_ref, already formed by the caller
/// with seconds_between(), no week wrapping applied).
///   Omega_k = Omega0 + (Omega_dot - omega_ie) tk - omega_ie toa   (IS-GPS-200 Table 20-IV)
///   clock   = af0 + af1 tk + F e sqrt(A) sin E_k                  (IS-GPS-200 20.3.3.3.3.1)
/// Kepler's equation is solved by Newton iteration to 1e-13 rad (RTKLIB eph2pos()).
SatelliteState evaluate_orbit(const OrbitElements& el, double tk);

}  // namespace navmc
