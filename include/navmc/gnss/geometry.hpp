#pragma once
/// @file
/// Line-of-sight geometry shared by the GPS simulator (truth) and the filters (prediction).
///
/// Sagnac convention (Groves 8.35-8.36, equivalent to RTKLIB geodist() to mm): the satellite
/// position at transmission time, expressed in ECEF at transmission time, is rotated into ECEF at
/// reception time by C_sagnac(tau) = [[cos w tau, sin w tau, 0], [-sin w tau, cos w tau, 0], [0,0,1]],
/// w = omega_ie, tau = range / c (light time).

#include <Eigen/Core>

namespace navmc {

inline constexpr double kOmegaIeGps = 7.2921151467e-5;  ///< IS-GPS-200 Earth rotation (rad/s)

/// Light-time tolerance of line_of_sight() (s).
inline constexpr double kLightTimeTolerance = 1e-12;
/// Largest shift (m) of the line of sight by the final light-time step that line_of_sight()
/// applies to first order (range error < shift^2 / range ~ 1e-14 m); GPS needs at most ~3e-4 m.
inline constexpr double kMaxLinearLightTimeShift = 1e-2;
inline constexpr double kGmGps = 3.986005e14;          ///< IS-GPS-200 GM (m^3/s^2)

/// Range, line of sight and its rate between a receiver and a satellite.
struct LineOfSight {
  double range = 0.0;                                   ///< geometric range incl. Sagnac (m)
  Eigen::Vector3d u_bj_e = Eigen::Vector3d::Zero();     ///< unit vector receiver -> satellite, in e
  double range_rate = 0.0;                              ///< d(range)/dt (m/s)
  /// Relative inertial velocity C_s (v_ej_e + Omega_ie r_ej_e) - (v_eb_e + Omega_ie r_eb_e)
  /// resolved in e at reception (m/s); range_rate = u_bj_e . v_rel_e.
  Eigen::Vector3d v_rel_e = Eigen::Vector3d::Zero();
};

/// Geometric range and range rate from the receiver at (r_eb_e, v_eb_e) at reception time to a
/// satellite whose position/velocity (r_ej_e, v_ej_e) are given at transmission time in ECEF at
/// transmission time. The light time is iterated to 1e-12 s (one iteration from the first-order
/// Sagnac start for GPS geometry).
/// range_rate = u . (C_s (v_ej_e + Omega_ie r_ej_e) - (v_eb_e + Omega_ie r_eb_e)), Groves (8.44).
LineOfSight line_of_sight(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                          const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                          double omega_ie = kOmegaIeGps);

/// Range |C_sagnac(tau) r_ej_e - r_eb_e| (m) for a given light time tau (s): one step of the
/// light-time fixed point tau = range / c.
double sagnac_range(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& r_eb_e, double tau,
                    double omega_ie = kOmegaIeGps);

/// line_of_sight() for a light time tau (s) that is already known, e.g. from a light-time
/// iteration that also moved the satellite (no iteration here): range = |C_sagnac(tau) r_ej_e -
/// r_eb_e|, which equals c tau when tau is converged.
LineOfSight line_of_sight_for_light_time(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                                         const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                                         double tau, double omega_ie = kOmegaIeGps);

}  // namespace navmc
