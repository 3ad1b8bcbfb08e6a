// Strapdown mechanization: conventions, exact inversion, an independent high-rate reference, and
// the short-term accelerometer-bias response.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ins_test_util.hpp"
#include "navmc/attitude/rotation.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/ins/strapdown_inverse.hpp"
#include "navmc/trajectory/stationary_trajectory.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

using units::kDeg;

const EarthModel& earth() { return EarthModel::wgs84(); }

TEST(StrapdownTest, EarthRotationDcmTurnsInertialVectorsBackwards) {
  // The e frame turns eastwards (+z) w.r.t. i, so an inertially fixed x axis, seen in e a quarter
  // turn later, lies along -y.
  const Eigen::Vector3d x = earth_rotation_dcm(units::kPi / 2) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.x(), 0.0, 1e-15);
  EXPECT_NEAR(x.y(), -1.0, 1e-15);
  EXPECT_NEAR(x.z(), 0.0, 1e-15);
}

TEST(StrapdownTest, StationaryIncrementsAreEarthRateAndGravity) {
  StationaryConfig cfg;
  cfg.lat = 45.0 * kDeg;
  cfg.lon = 10.0 * kDeg;
  cfg.height = 300.0;
  cfg.roll = 3.0 * kDeg;
  cfg.pitch = -2.0 * kDeg;
  cfg.yaw = 120.0 * kDeg;
  cfg.duration = 1.0;
  const Trajectory traj = generate_stationary(earth(), cfg);
  const NavState& s = traj.states.front();
  // The body turns with the Earth at omega_b = C_b_e^T omega_ie_e while sensing the constant
  // f_b = -C_b_e^T g, so the increments resolved at the interval start are
  // dtheta = omega_b dt and dv = int_0^dt exp([omega_b x] s) ds f_b = f_b dt + omega_b x f_b dt^2/2
  // (+ O(omega^2 dt^3) ~ 1e-19 m/s): the rotation term is 3.6e-8 m/s here.
  const Eigen::Vector3d omega_b = s.C_b_e.transpose() * earth().omega_ie_e();
  const Eigen::Vector3d f_b = -s.C_b_e.transpose() * earth().gravity_ecef(s.r_eb_e);
  const Eigen::Vector3d dtheta = omega_b * traj.dt;
  const Eigen::Vector3d dv = f_b * traj.dt + 0.5 * traj.dt * traj.dt * omega_b.cross(f_b);
  for (const ImuIncrement& d : traj.imu) {
    EXPECT_LT((d.dtheta_ib_b - dtheta).norm(), 1e-15);
    EXPECT_LT((d.dv_ib_b - dv).norm(), 1e-12);
  }
}

TEST(StrapdownTest, StationaryInsStaysPut) {
  StationaryConfig cfg;
  cfg.lat = -33.0 * kDeg;
  cfg.lon = 151.0 * kDeg;
  cfg.duration = 600.0;
  const Trajectory traj = generate_stationary(earth(), cfg);
  NavState ins = traj.states.front();
  double max_pos = 0.0;
  double max_att = 0.0;
  for (std::size_t k = 0; k < traj.imu.size(); ++k) {
    ins = strapdown_update(earth(), ins, traj.imu[k]);
    const test::NedError e = test::ned_error(earth(), ins, traj.states[k + 1]);
    max_pos = std::max(max_pos, e.dr_n.norm());
    max_att = std::max(max_att, e.attitude);
  }
  std::printf("stationary 600 s, free inertial: max position error %.3g m, attitude %.3g rad\n",
              max_pos, max_att);
  // Rounding only (about 1e-9 m per step in r ~ 6e6 m), amplified <2x by the vertical channel.
  // Attitude: at most a few ulp (2.2e-16) of rotation per step, 60 000 steps -> < 5e-11 rad
  // (an FMA build cancels to ~1e-17 rad, a portable SSE2 build accumulates ~4e-12 rad); a
  // wrong Earth-rate term would give ~7e-5 rad/s * 600 s = 0.04 rad.
  EXPECT_LT(max_pos, 1e-5);
  EXPECT_LT(max_att, 60000 * 4 * 2.2e-16);
}

TEST(StrapdownTest, InverseThenForwardReproducesVelocityAndAttitude) {
  NavState a;
  a.t = 10.0;
  a.r_eb_e = earth().geodetic_to_ecef(Geodetic{0.7, -1.2, 9000.0});
  a.v_eb_e = Eigen::Vector3d(120.0, -80.0, 35.0);
  a.C_b_e = exp_so3(Eigen::Vector3d(0.3, -1.1, 2.0));
  NavState b;
  b.t = 10.0025;  // 400 Hz
  b.v_eb_e = a.v_eb_e + Eigen::Vector3d(0.01, 0.02, -0.03);
  b.r_eb_e = a.r_eb_e + 0.5 * (b.t - a.t) * (a.v_eb_e + b.v_eb_e);
  b.C_b_e = earth_rotation_dcm(earth().omega_ie() * (b.t - a.t)) * a.C_b_e *
            exp_so3(Eigen::Vector3d(1e-3, -2e-3, 5e-4));
  const ImuIncrement d = strapdown_increment(earth(), a, b);
  EXPECT_NEAR((d.dtheta_ib_b - Eigen::Vector3d(1e-3, -2e-3, 5e-4)).norm(), 0.0, 1e-15);
  const NavState c = strapdown_update(earth(), a, d);
  EXPECT_DOUBLE_EQ(c.t, b.t);
  EXPECT_LT((c.v_eb_e - b.v_eb_e).norm(), 1e-12);
  EXPECT_LT((c.r_eb_e - b.r_eb_e).norm(), 1e-8);
  EXPECT_LT(log_so3(b.C_b_e.transpose() * c.C_b_e).norm(), 1e-15);
  EXPECT_THROW(strapdown_increment(earth(), b, a), std::invalid_argument);
}

TEST(StrapdownTest, ConstantBodyRateMatchesAnalyticAttitude) {
  // C_b_e(t) = C_earth(omega_ie t) C_b_e(0) exp_so3(omega t) for a constant rate about a fixed
  // body axis (no coning): the attitude update is exact, only rounding accumulates.
  const Eigen::Vector3d omega(0.2, -0.5, 0.9);  // rad/s
  const double dt = 0.01;
  NavState ins;
  ins.r_eb_e = earth().geodetic_to_ecef(Geodetic{0.5, 0.1, 100.0});
  ins.C_b_e = exp_so3(Eigen::Vector3d(-0.4, 0.3, 1.0));
  const Eigen::Matrix3d C0 = ins.C_b_e;
  ImuIncrement d;
  d.dt = dt;
  d.dtheta_ib_b = omega * dt;
  d.dv_ib_b = Eigen::Vector3d(0.0, 0.0, -9.8 * dt);
  const int n = 10000;
  for (int k = 0; k < n; ++k) ins = strapdown_update(earth(), ins, d);
  const double t = n * dt;
  const Eigen::Matrix3d C_ref = earth_rotation_dcm(earth().omega_ie() * t) * C0 * exp_so3(omega * t);
  const double err = log_so3(C_ref.transpose() * ins.C_b_e).norm();
  std::printf("constant body rate, 100 s: attitude error %.3g rad\n", err);
  EXPECT_LT(err, 1e-11);
}

// Independent reference: a body turning at a constant rate omega_b with constant specific force
// f_b. Its exact IMU increments are analytic,
//   dtheta = omega dt,  dv = J f,  J = int_0^dt exp([omega x] s) ds
//          = dt I + (1 - cos th) / w^2 [omega x] + (dt - sin th / w) / w^2 [omega x]^2,
// th = w dt, w = |omega|, and C_b_e(t) = C_earth(omega_ie t) C_b_e(0) exp(omega t) is analytic, so
// r'' = C_b_e(t) f + g(r) - 2 Omega_ie r' can be integrated by RK4 at 10 kHz without the
// mechanization. The 100 Hz INS must agree to its own truncation error.
TEST(StrapdownTest, AgreesWithIndependentHighRateIntegration) {
  const Eigen::Vector3d omega(0.15, -0.25, 0.4);  // rad/s
  const Eigen::Vector3d f_b(1.5, -0.8, -9.0);     // m/s^2
  const double dt = 0.01;
  const double T = 60.0;
  NavState s0;
  s0.r_eb_e = earth().geodetic_to_ecef(Geodetic{45.0 * kDeg, 7.0 * kDeg, 2000.0});
  s0.v_eb_e = EarthModel::C_n_e(45.0 * kDeg, 7.0 * kDeg) * Eigen::Vector3d(150.0, 50.0, 0.0);
  s0.C_b_e = EarthModel::C_n_e(45.0 * kDeg, 7.0 * kDeg) * euler_to_dcm(Euler{0.1, 0.05, 0.3});

  const double w = omega.norm();
  const double th = w * dt;
  const Eigen::Matrix3d W = skew(omega);
  const Eigen::Matrix3d J = dt * Eigen::Matrix3d::Identity() + (1.0 - std::cos(th)) / (w * w) * W +
                            (dt - std::sin(th) / w) / (w * w) * W * W;
  ImuIncrement d;
  d.dt = dt;
  d.dtheta_ib_b = omega * dt;
  d.dv_ib_b = J * f_b;

  NavState ins = s0;
  const int n = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k < n; ++k) ins = strapdown_update(earth(), ins, d);

  auto C_at = [&](double t) -> Eigen::Matrix3d {
    return earth_rotation_dcm(earth().omega_ie() * t) * s0.C_b_e * exp_so3(omega * t);
  };
  const Eigen::Vector3d w_ie = earth().omega_ie_e();
  auto accel = [&](double t, const Eigen::Vector3d& r, const Eigen::Vector3d& v) -> Eigen::Vector3d {
    return C_at(t) * f_b + earth().gravity_ecef(r) - 2.0 * w_ie.cross(v);
  };
  const double h = 1e-4;
  Eigen::Vector3d r = s0.r_eb_e;
  Eigen::Vector3d v = s0.v_eb_e;
  const int m = static_cast<int>(std::lround(T / h));
  for (int k = 0; k < m; ++k) {
    const double t = k * h;
    const Eigen::Vector3d k1r = v;
    const Eigen::Vector3d k1v = accel(t, r, v);
    const Eigen::Vector3d k2r = v + 0.5 * h * k1v;
    const Eigen::Vector3d k2v = accel(t + 0.5 * h, r + 0.5 * h * k1r, k2r);
    const Eigen::Vector3d k3r = v + 0.5 * h * k2v;
    const Eigen::Vector3d k3v = accel(t + 0.5 * h, r + 0.5 * h * k2r, k3r);
    const Eigen::Vector3d k4r = v + h * k3v;
    const Eigen::Vector3d k4v = accel(t + h, r + h * k3r, k4r);
    r += h / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  const double dr = (ins.r_eb_e - r).norm();
  const double dv = (ins.v_eb_e - v).norm();
  const double datt = log_so3(C_at(T).transpose() * ins.C_b_e).norm();
  std::printf("independent RK4 (10 kHz) vs 100 Hz INS after %.0f s: %.3g m, %.3g m/s, %.3g rad "
              "(distance flown %.0f m)\n", T, dr, dv, datt, (r - s0.r_eb_e).norm());
  // Measured 8e-5 m, 8e-9 m/s; bounds ~10x that. Resolving dv with the mid-interval body attitude
  // (wrong for these rotation-compensated increments) would be off by omega x f dt^2 / 2 ~ 2e-4
  // m/s per step and fail by orders of magnitude.
  EXPECT_LT(dr, 1e-3);
  EXPECT_LT(dv, 1e-7);
  EXPECT_LT(datt, 1e-11);
}

// Stationary, level, heading north, accelerometer bias b on body x. For t << Schuler period
// (84 min) the north position error is b t^2 / 2 (Groves (5.x) error growth; relative deviation
// (w_s t)^2 / 12 ~ 5e-4 at 60 s). The vertical channel is held to truth (hold_vertical).
TEST(StrapdownTest, AccelerometerBiasGivesHalfBTSquared) {
  StationaryConfig cfg;
  cfg.lat = 45.0 * kDeg;
  cfg.duration = 1.0;
  const Trajectory traj = generate_stationary(earth(), cfg);
  const NavState truth = traj.states.front();
  const double b = 1e-3;  // m/s^2 (~100 ug)
  ImuIncrement d = traj.imu.front();
  d.dv_ib_b.x() += b * d.dt;
  NavState ins = truth;
  double worst_rel = 0.0;
  for (int k = 1; k <= 6000; ++k) {
    ins = strapdown_update(earth(), ins, d);
    ins.t = k * d.dt;
    test::hold_vertical(earth(), ins, truth);
    const double t = k * d.dt;
    if (k % 1000 == 0) {
      const test::NedError e = test::ned_error(earth(), ins, truth);
      const double expected = 0.5 * b * t * t;
      worst_rel = std::max(worst_rel, std::abs(e.dr_n.x() / expected - 1.0));
      EXPECT_NEAR(e.dr_n.x(), expected, 0.01 * expected) << "t = " << t << " s";
      EXPECT_LT(std::abs(e.dr_n.y()), 0.01 * expected) << "t = " << t << " s";
    }
  }
  std::printf("bias %.0e m/s^2: north error vs b t^2/2 over 10..60 s, worst relative deviation "
              "%.2e\n", b, worst_rel);
}

}  // namespace
}  // namespace navmc
