#pragma once
/// @file
/// Strapdown inertial navigation in ECEF (Groves ch. 5.2, "precise" form), for 100-400 Hz.

#include "navmc/earth/earth_model.hpp"
#include "navmc/ins/nav_state.hpp"

namespace navmc {

/// Advance the navigation solution by one IMU interval.
/// @param[in] earth  Earth model (gravity, rotation rate)
/// @param[in] prev   state at t - dt
/// @param[in] imu    increments over (t - dt, t] (rad, m/s), body frame
/// @return state at t = prev.t + imu.dt
NavState strapdown_update(const EarthModel& earth, const NavState& prev, const ImuIncrement& imu);

}  // namespace navmc
