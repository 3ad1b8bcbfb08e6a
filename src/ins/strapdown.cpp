/// @file
/// Strapdown mechanization in ECEF and its exact inverse.
///
/// Forward update, state (r, v, C) = (r_eb_e, v_eb_e, C_b_e) at t- -> t+ = t- + dt, with the
/// increments (dtheta, dv) = (dtheta_ib_b, dv_ib_b) resolved in the body frame at t-
/// (navmc::ImuIncrement: coning- and sculling-compensated), alpha = omega_ie * dt,
/// Omega = skew(omega_ie_e):
///
///   (A) attitude, Groves (5.73) precise form:
///         C+ = orth( C_earth(alpha) * C- * exp_so3(dtheta) )
///       exact when dtheta is the rotation vector of b(t+) relative to b(t-) in inertial space.
///   (B) specific-force increment in e. dv_b = int C_b(t)_b(t-) f_ib_b dt already carries the body
///       rotation within the interval, so only the e-frame rotation is left; resolving it at mid
///       interval is second order, Groves (5.84)-(5.85) without the body-rotation factor:
///         dv_e = C_earth(alpha / 2) * C- * dv_b
///       (a raw, uncompensated increment would instead need the mid-interval body attitude
///        C- * exp_so3(dtheta / 2); the two agree to second order; this file follows the
///        ImuIncrement contract).
///   (C) velocity, Groves (5.36) with the Coriolis term taken at the interval mean velocity
///       (trapezoidal, second order) and gravity at the predicted mid point:
///         g = gravity_ecef(r- + v- * dt / 2)
///         (I + Omega dt) v+ = (I - Omega dt) v- + dv_e + g dt
///       solved in closed form ((I + Omega dt) is a rotation-like 2x2 block in x-y).
///   (D) position, trapezoidal rule, Groves (5.38):
///         r+ = r- + (v- + v+) * dt / 2
///
/// Inverse (strapdown_increment), given both end states:
///   dtheta = log_so3( C-^T * C_earth(alpha)^T * C+ )                     inverts (A)
///   dv_b   = C-^T * C_earth(alpha / 2)^T *
///            ( (I + Omega dt) v+ - (I - Omega dt) v- - g(r- + v- dt / 2) dt )   inverts (B), (C)
/// (D) has no free input; truth positions must satisfy it to O(dt^3) (see strapdown_inverse.hpp).

#include <cmath>
#include <stdexcept>

#include "navmc/attitude/rotation.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/ins/strapdown_inverse.hpp"

namespace navmc {

Eigen::Matrix3d earth_rotation_dcm(double alpha) {
  double s, c;
  sin_cos(alpha, s, c);  // alpha ~ 7e-7 rad at 100 Hz: series, no libm call
  Eigen::Matrix3d C;
  C << c, s, 0.0,
      -s, c, 0.0,
      0.0, 0.0, 1.0;
  return C;
}

namespace {

// C_earth(alpha) * M for the z-rotation of earth_rotation_dcm, without a 3x3 product: only the
// x and y rows mix.
Eigen::Matrix3d earth_rotate_rows(double s, double c, const Eigen::Matrix3d& M) {
  Eigen::Matrix3d R;
  R.row(0) = c * M.row(0) + s * M.row(1);
  R.row(1) = c * M.row(1) - s * M.row(0);
  R.row(2) = M.row(2);
  return R;
}

}  // namespace

NavState strapdown_update(const EarthModel& earth, const NavState& prev, const ImuIncrement& imu) {
  const double dt = imu.dt;
  const double alpha = earth.omega_ie() * dt;
  double s1, c1, s2, c2;  // of alpha and alpha / 2 (series branch: alpha ~ 7e-7 rad at 100 Hz)
  sin_cos(alpha, s1, c1);
  sin_cos(0.5 * alpha, s2, c2);

  NavState next;
  next.t = prev.t + dt;
  // (C_earth C-) exp(dtheta), in this order: it is the exact inverse of strapdown_increment's
  // product order, so a stationary INS reproduces its truth to ~1e-17 rad over 600 s.
  next.C_b_e = orthonormalize(earth_rotate_rows(s1, c1, prev.C_b_e) * exp_so3(imu.dtheta_ib_b));

  const Eigen::Vector3d dv_b_e = prev.C_b_e * imu.dv_ib_b;
  const Eigen::Vector3d dv_e(c2 * dv_b_e.x() + s2 * dv_b_e.y(), c2 * dv_b_e.y() - s2 * dv_b_e.x(),
                             dv_b_e.z());
  const Eigen::Vector3d r_mid = prev.r_eb_e + 0.5 * dt * prev.v_eb_e;
  const Eigen::Vector3d g_e = earth.gravity_ecef(r_mid);

  // rhs = (I - Omega dt) v- + dv_e + g dt, with Omega v = omega_ie z x v = (-w vy, w vx, 0).
  const Eigen::Vector3d& v = prev.v_eb_e;
  const Eigen::Vector3d rhs(v.x() + alpha * v.y() + dv_e.x() + g_e.x() * dt,
                            v.y() - alpha * v.x() + dv_e.y() + g_e.y() * dt,
                            v.z() + dv_e.z() + g_e.z() * dt);
  // (I + Omega dt)^-1 = [[1, a], [-a, 1]] / (1 + a^2) in x-y, identity in z.
  const double k = 1.0 / (1.0 + alpha * alpha);
  next.v_eb_e = Eigen::Vector3d(k * (rhs.x() + alpha * rhs.y()), k * (rhs.y() - alpha * rhs.x()),
                                rhs.z());

  next.r_eb_e = prev.r_eb_e + 0.5 * dt * (prev.v_eb_e + next.v_eb_e);
  return next;
}

ImuIncrement strapdown_increment(const EarthModel& earth, const NavState& prev,
                                 const NavState& next) {
  const double dt = next.t - prev.t;
  if (!(dt > 0.0)) {
    throw std::invalid_argument("strapdown_increment: next.t must be greater than prev.t");
  }
  const double alpha = earth.omega_ie() * dt;

  ImuIncrement imu;
  imu.t = next.t;
  imu.dt = dt;
  const Eigen::Matrix3d C_rel = prev.C_b_e.transpose() * earth_rotation_dcm(alpha).transpose() * next.C_b_e;
  imu.dtheta_ib_b = log_so3(C_rel);

  const Eigen::Vector3d r_mid = prev.r_eb_e + 0.5 * dt * prev.v_eb_e;
  const Eigen::Vector3d g_e = earth.gravity_ecef(r_mid);
  const Eigen::Vector3d& vm = prev.v_eb_e;
  const Eigen::Vector3d& vp = next.v_eb_e;
  // (I + Omega dt) v+ - (I - Omega dt) v- = (v+ - v-) + Omega dt (v+ + v-).
  const Eigen::Vector3d vs = vp + vm;
  const Eigen::Vector3d dv_e(vp.x() - vm.x() - alpha * vs.y() - g_e.x() * dt,
                             vp.y() - vm.y() + alpha * vs.x() - g_e.y() * dt,
                             vp.z() - vm.z() - g_e.z() * dt);
  imu.dv_ib_b = prev.C_b_e.transpose() * (earth_rotation_dcm(0.5 * alpha).transpose() * dv_e);
  return imu;
}

}  // namespace navmc
