#pragma once
/// @file
/// Error-state layout of the tightly coupled filter; the single place these offsets are defined.
///
/// Error convention (Groves ch. 14, ECEF), x_hat = estimate, x = truth:
///   dr  = r_hat_eb_e - r_eb_e                       (m, ECEF)
///   dv  = v_hat_eb_e - v_eb_e                       (m/s, ECEF)
///   psi : C_hat_b_e = (I - [psi x]) C_b_e           (rad, ECEF-resolved attitude error)
///   dba = b_hat_a - b_a                             (m/s^2, body)
///   dbg = b_hat_g - b_g                             (rad/s, body)
///   dcb = c*dt_hat_rx - c*dt_rx                     (m)
///   dcd = c*ddt_hat_rx - c*ddt_rx                   (m/s)

#include <Eigen/Core>

namespace navmc::state {

inline constexpr int kPos = 0;        ///< position error, 3 (m)
inline constexpr int kVel = 3;        ///< velocity error, 3 (m/s)
inline constexpr int kAtt = 6;        ///< attitude error, 3 (rad)
inline constexpr int kBa = 9;         ///< accelerometer bias error, 3 (m/s^2)
inline constexpr int kBg = 12;        ///< gyro bias error, 3 (rad/s)
inline constexpr int kClkBias = 15;   ///< receiver clock bias error, 1 (m)
inline constexpr int kClkDrift = 16;  ///< receiver clock drift error, 1 (m/s)
inline constexpr int kNx = 17;        ///< tightly coupled state dimension
inline constexpr int kNxInertial = 15;  ///< loosely coupled / INS-only dimension (no clock)

using StateVec = Eigen::Matrix<double, kNx, 1>;
using StateCov = Eigen::Matrix<double, kNx, kNx>;

}  // namespace navmc::state
