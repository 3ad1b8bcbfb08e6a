#pragma once
/// @file
/// Navigation state and IMU increments shared by the trajectory generators, the IMU simulator,
/// the strapdown mechanization and the filters.

#include <Eigen/Core>

namespace navmc {

/// Kinematic state of the body frame b w.r.t. ECEF, resolved in ECEF.
struct NavState {
  double t = 0.0;                                   ///< time since run start (s)
  Eigen::Vector3d r_eb_e = Eigen::Vector3d::Zero(); ///< position of b w.r.t. e, in e (m)
  Eigen::Vector3d v_eb_e = Eigen::Vector3d::Zero(); ///< velocity of b w.r.t. e, in e (m/s)
  Eigen::Matrix3d C_b_e = Eigen::Matrix3d::Identity();  ///< attitude: v_e = C_b_e * v_b
};

/// IMU output over one sampling interval (t - dt, t]: integrated, coning- and
/// sculling-compensated increments as a strapdown IMU delivers them, resolved in the body frame at
/// the start of the interval.
struct ImuIncrement {
  double t = 0.0;                                         ///< end of the interval (s)
  double dt = 0.0;                                        ///< interval length (s)
  Eigen::Vector3d dtheta_ib_b = Eigen::Vector3d::Zero();  ///< attitude increment (rad)
  Eigen::Vector3d dv_ib_b = Eigen::Vector3d::Zero();      ///< specific-force velocity increment (m/s)
};

}  // namespace navmc
