#pragma once
/// @file
/// Exact inverse of navmc::strapdown_update ("inverse strapdown", as PSINS trjsimu): the IMU
/// increments that take one truth state to the next under the mechanization's own update rules,
/// plus the Earth-rotation DCM both directions share. The formulas are written out in
/// src/ins/strapdown.cpp.

#include <Eigen/Core>

#include "navmc/earth/earth_model.hpp"
#include "navmc/ins/nav_state.hpp"

namespace navmc {

/// Rotation of the ECEF axes over an Earth-rotation angle alpha = omega_ie * dt (rad):
/// C_earth(alpha) = [[c, s, 0], [-s, c, 0], [0, 0, 1]], c = cos(alpha), s = sin(alpha), i.e. the
/// matrix that maps coordinates in e(t) of an inertially fixed vector to coordinates in
/// e(t + dt), Groves (2.145) / (5.73).
Eigen::Matrix3d earth_rotation_dcm(double alpha);

/// IMU increments over (prev.t, next.t] such that strapdown_update(earth, prev, result)
/// reproduces next.C_b_e and next.v_eb_e to rounding (~1e-15 rad, ~1e-12 m/s). The position is not
/// an input of the inversion: strapdown_update re-integrates it by the trapezoidal rule, so the
/// caller's truth positions are reproduced only to the trapezoidal residual
/// next.r - prev.r - (prev.v + next.v) dt / 2 = -r'''(t) dt^3 / 12 + O(dt^4).
/// @param[in] earth  Earth model (gravity, rotation rate)
/// @param[in] prev   truth state at the start of the interval (m, m/s, DCM; ECEF)
/// @param[in] next   truth state at the end of the interval; next.t > prev.t (s)
/// @return increments with t = next.t, dt = next.t - prev.t; dtheta_ib_b (rad) and dv_ib_b (m/s)
///         resolved in the body frame at prev.t
/// @throws std::invalid_argument if next.t <= prev.t
ImuIncrement strapdown_increment(const EarthModel& earth, const NavState& prev, const NavState& next);

}  // namespace navmc
