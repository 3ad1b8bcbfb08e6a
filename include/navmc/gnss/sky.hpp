#pragma once
/// @file
/// Elevation/azimuth of a line of sight and dilution of precision.

#include "navmc/earth/earth_model.hpp"

#include <Eigen/Core>

#include <span>

namespace navmc {

struct ElevationAzimuth {
  double elevation = 0.0;  ///< angle above the local (geodetic) horizon (rad), [-pi/2, pi/2]
  double azimuth = 0.0;    ///< from north, clockwise towards east (rad), [0, 2 pi)
};

/// Elevation and azimuth of the unit line of sight u_bj_e (receiver -> satellite, ECEF) seen from
/// the receiver at r_eb_e, using the geodetic vertical: u_n = C_n_e^T u_e,
/// el = asin(-u_n.down), az = atan2(u_n.east, u_n.north).
ElevationAzimuth elevation_azimuth(const EarthModel& earth, const Eigen::Vector3d& r_eb_e,
                                   const Eigen::Vector3d& u_bj_e);

/// Same, with C_n_e already computed (saves the geodetic conversion when many satellites share it).
ElevationAzimuth elevation_azimuth(const Eigen::Matrix3d& C_n_e, const Eigen::Vector3d& u_bj_e);

/// Dilution of precision for unit weights, from G = [-u^T 1] (rows per satellite).
struct Dop {
  double gdop = 0.0;
  double pdop = 0.0;
  double hdop = 0.0;
  double vdop = 0.0;
  double tdop = 0.0;
  bool valid = false;  ///< false with < 4 satellites or singular geometry (values are then 0)
};

/// DOPs of the lines of sight u_bj_e (ECEF) at a receiver whose local frame is C_n_e.
Dop compute_dop(std::span<const Eigen::Vector3d> u_bj_e, const Eigen::Matrix3d& C_n_e);

}  // namespace navmc
