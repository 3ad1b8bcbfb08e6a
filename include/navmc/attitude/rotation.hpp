#pragma once
/// @file
/// Rotation helpers. Conventions, fixed once for the whole project:
/// - DCMs are named C_from_to and map coordinates: v_to = C_from_to * v_from (Groves).
/// - Quaternions are Eigen's Hamilton quaternions, q_b_n ≡ C_b_n: v_n = q_b_n * v_b.
///   q and -q are the same rotation.
/// - Euler angles are z-y-x (yaw, pitch, roll) of body w.r.t. NED:
///   C_b_n = Rz(yaw) * Ry(pitch) * Rx(roll), with R* active rotations about n axes.
///   Body axes: x forward, y right, z down. Yaw +90 deg points body-x east.
/// - Rotation vectors (axis * angle, rad) use the SO(3) exponential: exp_so3(phi) rotates by |phi|
///   about phi/|phi|, i.e. exp_so3(phi) = I + sin|phi|/|phi| [phi x] + (1-cos|phi|)/|phi|^2 [phi x]^2.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace navmc {

/// Euler angles (rad), z-y-x sequence of body w.r.t. NED.
struct Euler {
  double roll = 0.0;   ///< rotation about body x (rad), (-pi, pi]
  double pitch = 0.0;  ///< rotation about body y (rad), [-pi/2, pi/2]
  double yaw = 0.0;    ///< heading, rotation about NED down (rad), (-pi, pi]
};

/// sin(x) and cos(x) (x in rad). For |x| < 1e-3 — Earth rotation over one IMU step or one light
/// time, ~1e-6 rad — the Taylor series to x^7 / x^6 (truncation < 1e-22 relative, i.e. below
/// rounding) replaces the libm call, which costs ~20 ns; libm otherwise.
/// Largest |x| (rad) for which sin_cos() uses sin_cos_series().
inline constexpr double kSinCosSeriesMax = 1e-3;

/// The series branch of sin_cos() for |x| < kSinCosSeriesMax, for a double or, element-wise, an
/// Eigen array (the same operations in the same order, so both give bitwise the same values).
/// Horner form with the coefficients as constants: a division by 6.0 is not turned into a
/// multiplication (it would round differently), and five chained divisions cost more than the
/// polynomial.
template <typename T>
inline void sin_cos_series(const T& x, T& s, T& c) {
  constexpr double s3 = -1.0 / 6.0, s5 = 1.0 / 120.0, s7 = -1.0 / 5040.0;
  constexpr double c2 = -0.5, c4 = 1.0 / 24.0, c6 = -1.0 / 720.0;
  const T x2 = x * x;
  s = x + x * x2 * (s3 + x2 * (s5 + x2 * s7));
  c = 1.0 + x2 * (c2 + x2 * (c4 + x2 * c6));
}

inline void sin_cos(double x, double& s, double& c) {
  if (x < kSinCosSeriesMax && x > -kSinCosSeriesMax) {
    sin_cos_series(x, s, c);
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

/// Skew-symmetric (cross-product) matrix: skew(a) * b = a x b.
Eigen::Matrix3d skew(const Eigen::Vector3d& a);

/// SO(3) exponential of a rotation vector (rad). Taylor series below 0.05 rad (exact to rounding).
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi);

/// SO(3) logarithm: rotation vector (rad) with |phi| in [0, pi]. Accurate near 0 and near pi.
Eigen::Vector3d log_so3(const Eigen::Matrix3d& C);

/// DCM C_b_n from Euler angles.
Eigen::Matrix3d euler_to_dcm(const Euler& e);

/// Euler angles from C_b_n. At gimbal lock (|pitch| = pi/2) roll is set to 0 and yaw carries the
/// whole rotation about the vertical.
Euler dcm_to_euler(const Eigen::Matrix3d& C_b_n);

/// Re-orthonormalise a DCM that has drifted by rounding (nearest rotation via SVD-free symmetric
/// correction C (3 I - C^T C) / 2, accurate for small drift).
Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& C);

/// Wrap an angle to (-pi, pi].
double wrap_pi(double angle);

}  // namespace navmc
