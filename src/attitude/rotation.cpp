#include "navmc/attitude/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace navmc {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a.z(), a.y(),
       a.z(), 0.0, -a.x(),
      -a.y(), a.x(), 0.0;
  return S;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double th2 = phi.squaredNorm();
  double A, B;  // sin(th)/th, (1 - cos(th))/th^2
  // Below 0.05 rad — every attitude increment of a 100 Hz IMU up to ~290 deg/s — the series to
  // th^8 is exact in double precision (next terms th^10/11! and th^10/12! < 3e-21), and saves
  // the sin/cos calls (~20 ns each) in every strapdown step. Constant coefficients in Horner
  // form: no square root and no division on this path.
  if (th2 < 0.05 * 0.05) {
    constexpr double a1 = -1.0 / 6.0, a2 = 1.0 / 120.0, a3 = -1.0 / 5040.0, a4 = 1.0 / 362880.0;
    constexpr double b0 = 0.5, b1 = -1.0 / 24.0, b2 = 1.0 / 720.0, b3 = -1.0 / 40320.0,
                     b4 = 1.0 / 3628800.0;
    A = 1.0 + th2 * (a1 + th2 * (a2 + th2 * (a3 + th2 * a4)));
    B = b0 + th2 * (b1 + th2 * (b2 + th2 * (b3 + th2 * b4)));
  } else {
    const double th = std::sqrt(th2);
    A = std::sin(th) / th;
    B = (1.0 - std::cos(th)) / th2;
  }
  // I + A S + B S^2 entry by entry (no 3x3 product): S^2 = phi phi^T - th^2 I, its diagonal
  // written as -(y^2 + z^2) etc. so that each diagonal entry rounds once near 1 (a stationary
  // INS then reproduces its truth to ~1e-17 rad over 600 s, strapdown.cpp).
  const double x = phi.x(), y = phi.y(), z = phi.z();
  const double xx = x * x, yy = y * y, zz = z * z;
  const double Bxy = B * x * y, Bxz = B * x * z, Byz = B * y * z;
  const double Ax = A * x, Ay = A * y, Az = A * z;
  Eigen::Matrix3d R;
  R << 1.0 - B * (yy + zz), Bxy - Az, Bxz + Ay,
       Bxy + Az, 1.0 - B * (xx + zz), Byz - Ax,
       Bxz - Ay, Byz + Ax, 1.0 - B * (xx + yy);
  return R;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& C) {
  const double tr = C.trace();
  const double cos_th = std::clamp(0.5 * (tr - 1.0), -1.0, 1.0);
  const Eigen::Vector3d vee(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));
  const double sin_th = 0.5 * vee.norm();
  const double th = std::atan2(sin_th, cos_th);
  if (th < 1e-4) {
    // th / (2 sin th) ~ 1/2 + th^2 / 12.
    return (0.5 + th * th / 12.0) * vee;
  }
  if (std::numbers::pi - th > 1e-4) {
    return th / (2.0 * sin_th) * vee;
  }
  // Near pi the antisymmetric part vanishes; recover the axis from the symmetric part
  // C + C^T = 2 cos(th) I + 2 (1 - cos th) n n^T, using the largest diagonal for stability.
  const Eigen::Matrix3d S = 0.5 * (C + C.transpose()) - cos_th * Eigen::Matrix3d::Identity();
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Eigen::Vector3d n = S.col(k) / std::sqrt(std::max(S(k, k), 1e-300));
  n.normalize();
  // Fix the sign of the axis from the (small) antisymmetric part when it is resolvable.
  if (n.dot(vee) < 0.0) n = -n;
  return th * n;
}

Eigen::Matrix3d euler_to_dcm(const Euler& e) {
  const double cr = std::cos(e.roll), sr = std::sin(e.roll);
  const double cp = std::cos(e.pitch), sp = std::sin(e.pitch);
  const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
  Eigen::Matrix3d C;  // C_b_n = Rz(yaw) Ry(pitch) Rx(roll), Groves (2.22) transposed
  C << cp * cy, -cr * sy + sr * sp * cy,  sr * sy + cr * sp * cy,
       cp * sy,  cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy,
      -sp,       sr * cp,                 cr * cp;
  return C;
}

Euler dcm_to_euler(const Eigen::Matrix3d& C) {
  Euler e;
  const double sp = std::clamp(-C(2, 0), -1.0, 1.0);
  e.pitch = std::asin(sp);
  // Gimbal lock: roll and yaw are coupled; put the whole vertical rotation into yaw.
  if (std::abs(sp) > 1.0 - 1e-12) {
    e.roll = 0.0;
    // With roll = 0, C(0,1) = -sin(yaw), C(1,1) = cos(yaw).
    e.yaw = std::atan2(-C(0, 1), C(1, 1));
  } else {
    e.roll = std::atan2(C(2, 1), C(2, 2));
    e.yaw = std::atan2(C(1, 0), C(0, 0));
  }
  return e;
}

Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& C) {
  return 0.5 * C * (3.0 * Eigen::Matrix3d::Identity() - C.transpose() * C);
}

double wrap_pi(double angle) {
  double a = std::remainder(angle, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace navmc
