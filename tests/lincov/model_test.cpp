// Linear descriptions LinCov builds on, checked against the models they describe by numerical
// differentiation: the IMU error components against ImuSimulator, the NED/Euler map against
// dcm_to_euler of a perturbed attitude.
#include <gtest/gtest.h>

#include "navmc/attitude/rotation.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/imu/imu_linear_model.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/lincov/lincov.hpp"
#include "navmc/lincov/sampling_band.hpp"
#include "navmc/units.hpp"

#include <cmath>

namespace navmc::lincov {
namespace {

// Measured minus true rate (per second) of one IMU interval, from the component list.
void linear_error(const std::vector<ImuComponent>& comps, const ImuIncrement& truth, Eigen::Vector3d& df,
                  Eigen::Vector3d& dw) {
  const Eigen::Vector3d f = truth.dv_ib_b / truth.dt, w = truth.dtheta_ib_b / truth.dt;
  df.setZero();
  dw.setZero();
  for (const ImuComponent& c : comps) {
    Eigen::Vector3d& out = c.triad == ImuTriad::kAccel ? df : dw;
    const Eigen::Vector3d& rate = c.triad == ImuTriad::kAccel ? f : w;
    switch (c.kind) {
      case ImuComponentKind::kBiasConstant: out(c.row) += c.mean; break;
      case ImuComponentKind::kScaleFactor:
      case ImuComponentKind::kMisalignment: out(c.row) += c.mean * rate(c.col); break;
      case ImuComponentKind::kGSensitivity: out(c.row) += c.mean * f(c.col); break;
      default: break;
    }
  }
}

TEST(ImuLinearModel, ComponentsReproduceTheSimulatorsDeterministicErrors) {
  ImuErrorModel m;
  m.accel.fixed_bias = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  m.accel.scale_factor = Eigen::Vector3d(300e-6, -200e-6, 100e-6);
  m.accel.misalignment << 0, 1e-4, -2e-4, 3e-4, 0, 4e-4, -5e-4, 6e-4, 0;
  m.gyro.fixed_bias = Eigen::Vector3d(1e-5, 2e-5, -3e-5);
  m.gyro.scale_factor = Eigen::Vector3d(-100e-6, 250e-6, 50e-6);
  m.gyro.misalignment << 0, -1e-4, 2e-4, 1e-4, 0, -3e-4, 2e-4, 5e-4, 0;
  for (int i = 0; i < 9; ++i) m.gyro_g_sensitivity(i / 3, i % 3) = 1e-5 * (i - 4.5);
  const std::vector<ImuComponent> comps = imu_linear_components(m);
  EXPECT_EQ(comps.size(), 2u * (3 + 3 + 6) + 9u);
  ImuSimulator sim(m, 1, 0);
  ImuIncrement truth;
  truth.dt = 0.01;
  truth.t = 0.01;
  truth.dv_ib_b = Eigen::Vector3d(0.3, -0.2, -9.81) * truth.dt;
  truth.dtheta_ib_b = Eigen::Vector3d(0.1, -0.05, 0.2) * truth.dt;
  const ImuIncrement meas = sim.measure(truth);
  Eigen::Vector3d df, dw;
  linear_error(comps, truth, df, dw);
  const Eigen::Vector3d df_sim = (meas.dv_ib_b - truth.dv_ib_b) / truth.dt;
  const Eigen::Vector3d dw_sim = (meas.dtheta_ib_b - truth.dtheta_ib_b) / truth.dt;
  EXPECT_LT((df - df_sim).norm(), 1e-12 * df_sim.norm() + 1e-15);
  EXPECT_LT((dw - dw_sim).norm(), 1e-10 * dw_sim.norm() + 1e-15);
}

TEST(ImuLinearModel, StochasticComponentsCarryTheirSecondMoments) {
  ImuErrorModel m;
  m.accel.turn_on_bias_sigma = Eigen::Vector3d::Constant(1e-3);
  m.accel.gauss_markov_sigma = Eigen::Vector3d::Constant(2e-4);
  m.accel.gauss_markov_tau = Eigen::Vector3d::Constant(300.0);
  m.gyro.bias_random_walk = Eigen::Vector3d::Constant(1e-7);
  const std::vector<ImuComponent> comps = imu_linear_components(m);
  ASSERT_EQ(comps.size(), 9u);
  EXPECT_EQ(comps[1].kind, ImuComponentKind::kBiasGaussMarkov);
  EXPECT_DOUBLE_EQ(comps[1].beta, 1.0 / 300.0);
  EXPECT_DOUBLE_EQ(comps[1].driving_psd, 2.0 * 4e-8 / 300.0);
  EXPECT_DOUBLE_EQ(comps[0].variance, 1e-6);
  EXPECT_EQ(comps[6].kind, ImuComponentKind::kBiasRandomWalk);
  EXPECT_DOUBLE_EQ(comps[6].driving_psd, 1e-14);
}

TEST(NedMap, AttitudeRowsMatchEulerDifferencesOfAPerturbedAttitude) {
  const EarthModel& earth = EarthModel::wgs84();
  NavState x;
  x.r_eb_e = earth.geodetic_to_ecef({0.9, -0.02, 1000.0});
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(0.9, -0.02);
  x.C_b_e = C_n_e * euler_to_dcm({0.2, -0.3, 2.5});
  const auto M = ned_map(x, state::kNx);
  for (int j = 0; j < 3; ++j) {
    const double h = 1e-7;
    Eigen::Vector3d psi = Eigen::Vector3d::Zero();
    psi(j) = h;
    const Eigen::Matrix3d C_hat = exp_so3(-psi) * x.C_b_e;  // C_hat = (I - [psi x]) C to first order
    const Euler e = dcm_to_euler(C_n_e.transpose() * C_hat);
    const Euler t = dcm_to_euler(C_n_e.transpose() * x.C_b_e);
    const Eigen::Vector3d d(wrap_pi(e.roll - t.roll), e.pitch - t.pitch, wrap_pi(e.yaw - t.yaw));
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(M(6 + i, state::kAtt + j), d(i) / h / units::kDeg, 1e-5) << i << "," << j;
  }
}

TEST(SamplingBand, MatchesChiSquareQuantiles) {
  // chi2_100 quantiles at 0.025 / 0.975: 74.2219, 129.5612.
  const RmsBand b = rms_ratio_band(100, 0.05);
  EXPECT_NEAR(b.lo, std::sqrt(74.2219 / 100.0), 1e-5);
  EXPECT_NEAR(b.hi, std::sqrt(129.5612 / 100.0), 1e-5);
  // With a mean: the non-central band; the central one for mean 0, a point for sd 0, and it
  // contains sqrt(mean^2 + sd^2).
  EXPECT_DOUBLE_EQ(rms_band(0.0, 2.0, 50, 0.05).lo, rms_band(2.0, 50, 0.05).lo);
  EXPECT_DOUBLE_EQ(rms_band(-3.0, 0.0, 50, 0.05).hi, 3.0);
  const RmsBand nc = rms_band(3.0, 1.0, 50, 0.05);
  EXPECT_LT(nc.lo, std::sqrt(10.0));
  EXPECT_GT(nc.hi, std::sqrt(10.0));
  EXPECT_LT(nc.hi - nc.lo, rms_band(std::sqrt(10.0), 50, 0.05).hi - rms_band(std::sqrt(10.0), 50, 0.05).lo);
  EXPECT_THROW(rms_band(1.0, -1.0, 50, 0.05), std::invalid_argument);
  EXPECT_THROW(rms_band(1.0, 0, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace navmc::lincov
