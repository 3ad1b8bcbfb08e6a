#include "navmc/imu/imu_error_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace navmc {
namespace {

TEST(ImuErrorModel, DefaultIsAllZeroAndValid) {
  const ImuErrorModel m;
  EXPECT_FALSE(m.validate().has_value());
  EXPECT_TRUE(m.accel.white_noise_density.isZero(0.0));
  EXPECT_TRUE(m.gyro.turn_on_bias_sigma.isZero(0.0));
  EXPECT_EQ(m.accel.quantization, 0.0);
  EXPECT_TRUE(m.gyro_g_sensitivity.isZero(0.0));
}

/// validate() must reject `m` with a message containing every string in `words`.
void expect_rejected(const ImuErrorModel& m, std::initializer_list<const char*> words) {
  const std::optional<std::string> msg = m.validate();
  ASSERT_TRUE(msg.has_value());
  for (const char* w : words) EXPECT_NE(msg->find(w), std::string::npos) << *msg << " / " << w;
}

TEST(ImuErrorModel, ValidateNamesFieldAndUnit) {
  ImuErrorModel m;
  m.accel.turn_on_bias_sigma[1] = -1.0;
  expect_rejected(m, {"accel.turn_on_bias_sigma[1]", "m/s^2"});

  m = ImuErrorModel{};
  m.gyro.gauss_markov_tau[2] = 0.0;
  expect_rejected(m, {"gyro.gauss_markov_tau[2]", "(s)"});

  m = ImuErrorModel{};
  m.gyro.white_noise_density[0] = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(m, {"gyro.white_noise_density", "rad/s/sqrt(Hz)"});

  m = ImuErrorModel{};
  m.accel.bias_random_walk[0] = -1e-5;
  expect_rejected(m, {"accel.bias_random_walk", "m/s^2/sqrt(s)"});

  m = ImuErrorModel{};
  m.accel.misalignment(1, 1) = 1e-3;
  expect_rejected(m, {"accel.misalignment", "diagonal"});

  m = ImuErrorModel{};
  m.gyro.quantization = -1.0;
  expect_rejected(m, {"gyro.quantization", "rad per LSB"});

  m = ImuErrorModel{};
  m.gyro_g_sensitivity_sigma = -1.0;
  expect_rejected(m, {"gyro_g_sensitivity_sigma", "(rad/s)/(m/s^2)"});

  m = ImuErrorModel{};
  m.accel.scale_factor_sigma[2] = -1e-6;
  expect_rejected(m, {"accel.scale_factor_sigma", "dimensionless"});
}

TEST(ImuErrorModel, NoisePsdForTheFilter) {
  ImuErrorModel m;
  m.accel.white_noise_density = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  m.gyro.white_noise_density = Eigen::Vector3d::Constant(1e-4);
  m.accel.bias_random_walk = Eigen::Vector3d::Constant(2e-5);
  m.gyro.bias_random_walk = Eigen::Vector3d::Constant(3e-7);
  m.accel.turn_on_bias_sigma = Eigen::Vector3d::Constant(3e-3);
  m.accel.gauss_markov_sigma = Eigen::Vector3d::Constant(4e-3);
  m.accel.gauss_markov_tau = Eigen::Vector3d::Constant(200.0);
  m.gyro.gauss_markov_sigma = Eigen::Vector3d::Constant(1e-5);
  m.gyro.gauss_markov_tau = Eigen::Vector3d::Constant(50.0);
  const ImuNoisePsd p = imu_noise_psd(m);
  EXPECT_DOUBLE_EQ(p.accel_white[2], 9e-6);
  EXPECT_DOUBLE_EQ(p.gyro_white[0], 1e-8);
  EXPECT_DOUBLE_EQ(p.accel_bias_rw[1], 4e-10);
  EXPECT_DOUBLE_EQ(p.gyro_bias_rw[1], 9e-14);
  EXPECT_DOUBLE_EQ(p.accel_gm_tau[0], 200.0);
  EXPECT_DOUBLE_EQ(p.gyro_gm_sigma[0], 1e-5);
  EXPECT_DOUBLE_EQ(p.accel_bias_initial_sigma[0], 5e-3);  // sqrt(3^2 + 4^2) mm/s^2
  EXPECT_DOUBLE_EQ(p.gyro_bias_initial_sigma[0], 1e-5);
  // GM driving PSD 2 sigma^2 / tau: stationary variance q tau / 2 = sigma^2.
  EXPECT_DOUBLE_EQ(m.accel.gauss_markov_psd()[0] * 200.0 / 2.0, 16e-6);
}

}  // namespace
}  // namespace navmc
