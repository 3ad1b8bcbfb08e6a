#pragma once
/// @file
/// Tightly coupled measurement model: predicted pseudorange / pseudorange rate of one satellite and
/// their rows of H (derivatives w.r.t. the 17-state error, dx = x_hat - x, state_layout.hpp).
///
///   rho_hat     = |C_s r_ej_e - r_hat| + cb_hat                     (line_of_sight().range)
///   rhodot_hat  = u . w + cd_hat,  w = C_s (v_ej_e + Omega r_ej_e) - (v_hat + Omega r_hat)
///   d rho / d dr       = -u^T,   d rho / d dcb = +1
///   d rhodot / d dv    = -u^T,   d rhodot / d dcd = +1
///   d rhodot / d dr    = -(w - (u.w) u)^T / range - u^T Omega_ie      (line-of-sight rotation and
///                                                                   the Earth-rate term)
/// u points from the receiver to the (Sagnac-rotated) satellite. The dependence of the Sagnac
/// rotation C_s on the receiver position (via the light time) is neglected: relative effect
/// <= omega_ie |r_ej_e| / c ~ 7e-6 on the position columns.

#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"

#include <Eigen/Core>

namespace navmc::filter {

using StateRow = Eigen::Matrix<double, 1, state::kNx>;

/// Prediction and Jacobian rows for one satellite.
struct SatellitePrediction {
  double pseudorange = 0.0;       ///< rho_hat (m)
  double pseudorange_rate = 0.0;  ///< rhodot_hat (m/s)
  StateRow H_pseudorange = StateRow::Zero();       ///< d rho / d dx
  StateRow H_pseudorange_rate = StateRow::Zero();  ///< d rhodot / d dx
};

/// @param[in] sat    satellite position/velocity at transmission (ECEF at t_tx, m, m/s)
/// @param[in] nav    receiver (IMU = antenna) estimate at reception (ECEF)
/// @param[in] clock  receiver clock estimate (m, m/s)
SatellitePrediction predict_satellite(const SatelliteObservation& sat, const NavState& nav,
                                      const ClockState& clock);

/// Satellites predict_satellites() handles in one call.
inline constexpr int kPredictionBlock = 16;

/// predict_satellite() for n <= kPredictionBlock satellites at once (bitwise the same results:
/// predict_satellite() is this with n = 1): each stage of the light-time solution of
/// line_of_sight() runs across all satellites, so their square roots and divisions overlap
/// instead of forming one long dependency chain per satellite. A satellite whose light time has
/// not converged after one step (not seen for GNSS geometry) falls back to the scalar form on
/// line_of_sight().
/// @param[in]  sats   n observations
/// @param[in]  n      0 <= n <= kPredictionBlock (else std::invalid_argument)
/// @param[out] out    n predictions
void predict_satellites(const SatelliteObservation* sats, int n, const NavState& nav,
                        const ClockState& clock, SatellitePrediction* out);

}  // namespace navmc::filter
