// Attitude conventions and properties. Convention tests pin meanings by hand-checkable cases;
// property tests sweep many rotations including identity, 1e-8 rad, near pi, exactly pi and gimbal lock.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "navmc/attitude/rotation.hpp"
#include "navmc/random/philox_stream.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

using units::kDeg;
constexpr double kPi = std::numbers::pi;
constexpr double kTight = 1e-12;  // rounding level of 3x3 double products

TEST(RotationConvention, YawPlus90PointsBodyXEast) {
  const Eigen::Matrix3d C_b_n = euler_to_dcm({0.0, 0.0, 90.0 * kDeg});
  EXPECT_LT((C_b_n * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kTight);
}

TEST(RotationConvention, PitchPlus90PointsBodyXUp) {
  const Eigen::Matrix3d C_b_n = euler_to_dcm({0.0, 90.0 * kDeg, 0.0});
  EXPECT_LT((C_b_n * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 0, -1)).norm(), kTight);
}

TEST(RotationConvention, RollPlus90PointsBodyYDown) {
  const Eigen::Matrix3d C_b_n = euler_to_dcm({90.0 * kDeg, 0.0, 0.0});
  EXPECT_LT((C_b_n * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, 0, 1)).norm(), kTight);
}

TEST(RotationConvention, ZYXOrderIsYawThenPitchThenRoll) {
  const Euler e{0.3, -0.2, 1.1};
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((euler_to_dcm(e) - expected).norm(), kTight);
}

TEST(RotationConvention, QuaternionMapsLikeDcm) {
  // Eigen's Hamilton quaternion q_b_n acts like C_b_n: v_n = q_b_n * v_b.
  const Eigen::Matrix3d C = euler_to_dcm({0.1, 0.2, -2.0});
  const Eigen::Quaterniond q(C);
  const Eigen::Vector3d v_b(1.0, -2.0, 0.5);
  EXPECT_LT((q * v_b - C * v_b).norm(), kTight);
  // q and -q are the same rotation.
  const Eigen::Quaterniond mq(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((mq.toRotationMatrix() - C).norm(), kTight);
}

TEST(RotationConvention, ExpOfZAxisRotatesXTowardY) {
  const Eigen::Matrix3d C = exp_so3({0.0, 0.0, kPi / 2});
  EXPECT_LT((C * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kTight);
}

TEST(Skew, IsCrossProduct) {
  const Eigen::Vector3d a(1.0, -2.0, 3.0), b(-0.5, 4.0, 2.0);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), kTight);
  EXPECT_LT((skew(a) + skew(a).transpose()).norm(), 0.0 + 1e-300);
}

std::vector<Eigen::Vector3d> rotation_vectors() {
  std::vector<Eigen::Vector3d> v = {
      Eigen::Vector3d::Zero(),
      Eigen::Vector3d(1e-8, 0, 0),
      Eigen::Vector3d(1e-8, -2e-8, 3e-9),
      Eigen::Vector3d(0, 0, 1e-5),
      Eigen::Vector3d(0.3, -0.2, 0.1),
      Eigen::Vector3d(0, kPi - 1e-6, 0),
      Eigen::Vector3d(kPi - 1e-9, 0, 0),
      Eigen::Vector3d(0, 0, kPi),
      Eigen::Vector3d(1, 1, 1).normalized() * (kPi - 1e-3),
  };
  const PhiloxStream s(42, 0, NoiseSource::kTrajectory);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d axis(s.uniform(3 * i) - 0.5, s.uniform(3 * i + 1) - 0.5, s.uniform(3 * i + 2) - 0.5);
    v.push_back(axis.normalized() * kPi * s.uniform(1000 + i));
  }
  return v;
}

TEST(So3, ExpIsOrthonormalWithUnitDeterminant) {
  for (const auto& phi : rotation_vectors()) {
    const Eigen::Matrix3d C = exp_so3(phi);
    EXPECT_LT((C * C.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-14);
  }
}

TEST(So3, LogInvertsExpIncludingNearPi) {
  for (const auto& phi : rotation_vectors()) {
    const Eigen::Matrix3d C = exp_so3(phi);
    const Eigen::Vector3d back = log_so3(C);
    // Compare rotations (at exactly pi, phi and -phi are the same rotation).
    EXPECT_LT((exp_so3(back) - C).norm(), 1e-12) << phi.transpose();
    if (phi.norm() < kPi - 1e-3) {
      EXPECT_LT((back - phi).norm(), 1e-12) << phi.transpose();
    }
    EXPECT_LE(back.norm(), kPi + 1e-12);
  }
}

TEST(So3, SmallAngleMatchesFirstOrder) {
  const Eigen::Vector3d phi(1e-8, -3e-8, 2e-8);
  // The neglected second-order term is |phi|^2 / 2 ~ 1e-15.
  EXPECT_LT((exp_so3(phi) - (Eigen::Matrix3d::Identity() + skew(phi))).norm(), 1e-14);
  EXPECT_LT((log_so3(exp_so3(phi)) - phi).norm(), 1e-22);
}

TEST(So3, AgreesWithEigenAngleAxis) {
  for (const auto& phi : rotation_vectors()) {
    if (phi.norm() == 0.0) continue;
    const Eigen::Matrix3d ref = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_LT((exp_so3(phi) - ref).norm(), 1e-14);
  }
}

TEST(Euler, RoundTripAwayFromGimbalLock) {
  for (double r : {-179.0, -45.0, 0.0, 30.0, 180.0})
    for (double p : {-89.0, -10.0, 0.0, 60.0, 89.0})
      for (double y : {-180.0, -90.0, 0.0, 45.0, 179.0}) {
        const Euler e{r * kDeg, p * kDeg, y * kDeg};
        const Euler back = dcm_to_euler(euler_to_dcm(e));
        EXPECT_LT((euler_to_dcm(back) - euler_to_dcm(e)).norm(), 1e-12);
        EXPECT_NEAR(wrap_pi(back.roll - e.roll), 0.0, 1e-9);
        EXPECT_NEAR(back.pitch, e.pitch, 1e-9);
        EXPECT_NEAR(wrap_pi(back.yaw - e.yaw), 0.0, 1e-9);
      }
}

TEST(Euler, GimbalLockKeepsTheRotation) {
  for (double p : {90.0, -90.0}) {
    const Euler e{0.4, p * kDeg, 1.2};
    const Euler back = dcm_to_euler(euler_to_dcm(e));
    EXPECT_EQ(back.roll, 0.0);
    EXPECT_NEAR(back.pitch, p * kDeg, 1e-6);
    EXPECT_LT((euler_to_dcm(back) - euler_to_dcm(e)).norm(), 1e-9);
  }
}

TEST(Orthonormalize, RemovesSmallDrift) {
  Eigen::Matrix3d C = exp_so3({0.2, 0.5, -1.0});
  C(0, 1) += 1e-7;
  C(2, 2) -= 2e-7;
  const Eigen::Matrix3d D = orthonormalize(C);
  // One correction step squares the drift: (2e-7)^2 times a small constant.
  EXPECT_LT((D * D.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((D - C).norm(), 1e-6);
}

TEST(WrapPi, IntervalIsHalfOpen) {
  EXPECT_DOUBLE_EQ(wrap_pi(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_pi(-kPi), kPi);
  EXPECT_NEAR(wrap_pi(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(wrap_pi(-0.2), -0.2, 0.0);
}

}  // namespace
}  // namespace navmc
