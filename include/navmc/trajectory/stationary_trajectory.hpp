#pragma once
/// @file
/// Stationary truth: a body fixed w.r.t. the Earth with constant attitude.

#include <optional>
#include <string>

#include "navmc/earth/earth_model.hpp"
#include "navmc/trajectory/trajectory.hpp"

namespace navmc {

struct StationaryConfig {
  double lat = 0.0;         ///< geodetic latitude (rad), [-pi/2, pi/2]
  double lon = 0.0;         ///< longitude (rad)
  double height = 0.0;      ///< ellipsoidal height (m), [-1e4, 1e6]
  double roll = 0.0;        ///< body roll w.r.t. NED (rad)
  double pitch = 0.0;       ///< body pitch w.r.t. NED (rad), |pitch| < pi/2
  double yaw = 0.0;         ///< body heading w.r.t. NED (rad)
  double duration = 60.0;   ///< length (s), > 0
  double imu_rate = 100.0;  ///< IMU sampling rate (Hz), [1, 2000]

  /// @return message naming the wrong field and its unit, or nothing if valid
  std::optional<std::string> validate() const;

  bool operator==(const StationaryConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// Stationary truth: all states equal but for t; every increment is
/// dtheta = C_b_e^T omega_ie_e dt (Earth rate) and dv = -C_b_e^T g dt (to the inverse-strapdown
/// rounding).
/// @throws std::invalid_argument with the validate() message if the config is invalid
Trajectory generate_stationary(const EarthModel& earth, const StationaryConfig& config);

}  // namespace navmc
