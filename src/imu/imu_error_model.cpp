#include "navmc/imu/imu_error_model.hpp"

#include <cmath>

#include <fmt/format.h>

namespace navmc {

namespace {

bool all_finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// Message for the first axis of `v` that is negative or not finite.
std::optional<std::string> check_non_negative(const Eigen::Vector3d& v, const std::string& name,
                                              const std::string& unit) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) {
      return fmt::format("{}[{}] = {} must be finite and >= 0 ({})", name, i, v[i], unit);
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> InertialSensorErrors::validate(const std::string& prefix,
                                                          const std::string& unit,
                                                          const std::string& lsb_unit) const {
  const std::string p = prefix + ".";
  if (!all_finite(fixed_bias)) return fmt::format("{}fixed_bias must be finite ({})", p, unit);
  if (auto m = check_non_negative(turn_on_bias_sigma, p + "turn_on_bias_sigma", unit)) return m;
  if (auto m = check_non_negative(white_noise_density, p + "white_noise_density",
                                  unit + "/sqrt(Hz)")) {
    return m;
  }
  if (auto m = check_non_negative(gauss_markov_sigma, p + "gauss_markov_sigma", unit)) return m;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(gauss_markov_tau[i]) || gauss_markov_tau[i] <= 0.0) {
      return fmt::format("{}gauss_markov_tau[{}] = {} must be finite and > 0 (s)", p, i,
                         gauss_markov_tau[i]);
    }
  }
  if (auto m = check_non_negative(bias_random_walk, p + "bias_random_walk", unit + "/sqrt(s)")) {
    return m;
  }
  if (!all_finite(scale_factor)) return p + "scale_factor must be finite (dimensionless)";
  if (auto m = check_non_negative(scale_factor_sigma, p + "scale_factor_sigma",
                                  "dimensionless")) {
    return m;
  }
  if (!misalignment.allFinite()) return p + "misalignment must be finite (rad)";
  if (misalignment.diagonal().cwiseAbs().maxCoeff() != 0.0) {
    return p + "misalignment must have a zero diagonal (rad); put scale factors in scale_factor";
  }
  if (!std::isfinite(misalignment_sigma) || misalignment_sigma < 0.0) {
    return fmt::format("{}misalignment_sigma = {} must be finite and >= 0 (rad)", p,
                       misalignment_sigma);
  }
  if (!std::isfinite(quantization) || quantization < 0.0) {
    return fmt::format("{}quantization = {} must be finite and >= 0 ({} per LSB)", p,
                       quantization, lsb_unit);
  }
  return std::nullopt;
}

std::optional<std::string> ImuErrorModel::validate() const {
  if (auto m = accel.validate("accel", "m/s^2", "m/s")) return m;
  if (auto m = gyro.validate("gyro", "rad/s", "rad")) return m;
  if (!gyro_g_sensitivity.allFinite()) {
    return std::string("gyro_g_sensitivity must be finite ((rad/s)/(m/s^2))");
  }
  if (!std::isfinite(gyro_g_sensitivity_sigma) || gyro_g_sensitivity_sigma < 0.0) {
    return fmt::format("gyro_g_sensitivity_sigma = {} must be finite and >= 0 ((rad/s)/(m/s^2))",
                       gyro_g_sensitivity_sigma);
  }
  return std::nullopt;
}

ImuNoisePsd imu_noise_psd(const ImuErrorModel& model) {
  ImuNoisePsd psd;
  psd.accel_white = model.accel.white_noise_density.array().square().matrix();
  psd.gyro_white = model.gyro.white_noise_density.array().square().matrix();
  psd.accel_bias_rw = model.accel.bias_random_walk.array().square().matrix();
  psd.gyro_bias_rw = model.gyro.bias_random_walk.array().square().matrix();
  psd.accel_gm_sigma = model.accel.gauss_markov_sigma;
  psd.accel_gm_tau = model.accel.gauss_markov_tau;
  psd.gyro_gm_sigma = model.gyro.gauss_markov_sigma;
  psd.gyro_gm_tau = model.gyro.gauss_markov_tau;
  psd.accel_bias_initial_sigma = (model.accel.turn_on_bias_sigma.array().square() +
                                  model.accel.gauss_markov_sigma.array().square())
                                     .sqrt()
                                     .matrix();
  psd.gyro_bias_initial_sigma = (model.gyro.turn_on_bias_sigma.array().square() +
                                 model.gyro.gauss_markov_sigma.array().square())
                                    .sqrt()
                                    .matrix();
  return psd;
}

}  // namespace navmc
