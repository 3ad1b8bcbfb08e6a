#pragma once
/// @file
/// IMU error model: the configuration that the IMU simulator uses to corrupt true increments and
/// that the filter uses to build its process noise. All fields are SI; every term is off (zero) by
/// default. Human units appear only in grade files (imu/imu_grade.hpp).
///
/// Per interval k of length dt (Groves (4.16)-(4.17), written for increments):
///   dv_meas     = (I + S_a + M_a) dv_true + b_a(k) dt + n_a(k)
///   dtheta_meas = (I + S_g + M_g) dtheta_true + G_g dv_true + b_g(k) dt + n_g(k)
/// followed by quantization with residual carry-over. S = diag(scale factor), M = off-diagonal
/// cross-coupling (misalignment + non-orthogonality), G_g = gyro g-sensitivity, n = white noise
/// with std density * sqrt(dt), b(k) = fixed + turn-on + Gauss-Markov(k) + random-walk(k).

#include <Eigen/Core>

#include <optional>
#include <string>

namespace navmc {

/// Error terms of one sensor triad (three accelerometers or three gyros), body axes x, y, z.
/// "Unit" below means m/s^2 for accelerometers and rad/s for gyros; "LSB unit" means m/s for
/// accelerometers (velocity increment) and rad for gyros (angle increment).
struct InertialSensorErrors {
  /// Constant bias, identical in every run (unit).
  Eigen::Vector3d fixed_bias = Eigen::Vector3d::Zero();
  /// 1-sigma of the run-to-run (turn-on) bias, drawn once per run (unit).
  Eigen::Vector3d turn_on_bias_sigma = Eigen::Vector3d::Zero();
  /// White-noise amplitude spectral density: velocity random walk (m/s^2/sqrt(Hz)) or angle
  /// random walk (rad/s/sqrt(Hz) = rad/sqrt(s)). Allan deviation at tau: density / sqrt(tau).
  Eigen::Vector3d white_noise_density = Eigen::Vector3d::Zero();
  /// Stationary 1-sigma of the first-order Gauss-Markov in-run bias (unit).
  Eigen::Vector3d gauss_markov_sigma = Eigen::Vector3d::Zero();
  /// Correlation time of the Gauss-Markov bias (s), > 0. Irrelevant while its sigma is zero.
  Eigen::Vector3d gauss_markov_tau = Eigen::Vector3d::Constant(3600.0);
  /// Bias random-walk amplitude (m/s^2/sqrt(s) or rad/s/sqrt(s)); bias variance grows as q^2 t.
  Eigen::Vector3d bias_random_walk = Eigen::Vector3d::Zero();
  /// Constant scale-factor error per axis (dimensionless; 1 ppm = 1e-6).
  Eigen::Vector3d scale_factor = Eigen::Vector3d::Zero();
  /// 1-sigma of the per-run scale-factor error, added to scale_factor (dimensionless).
  Eigen::Vector3d scale_factor_sigma = Eigen::Vector3d::Zero();
  /// Constant cross-coupling matrix M (small angles, rad); the diagonal must be zero
  /// (scale factors live in scale_factor).
  Eigen::Matrix3d misalignment = Eigen::Matrix3d::Zero();
  /// 1-sigma of each of the six off-diagonal elements of M drawn per run (rad).
  double misalignment_sigma = 0.0;
  /// Quantization step of the output increment (LSB unit); 0 disables quantization.
  double quantization = 0.0;

  /// Driving-noise PSD of the Gauss-Markov bias, 2 sigma^2 / tau (unit^2/s): the continuous
  /// model db/dt = -b/tau + w with E[w w] = q delta(t) has stationary variance q tau / 2.
  Eigen::Vector3d gauss_markov_psd() const {
    return (2.0 * gauss_markov_sigma.array().square() / gauss_markov_tau.array()).matrix();
  }

  /// Error message naming the field and unit, prefixed by `prefix` (e.g. "accel"); nullopt if ok.
  std::optional<std::string> validate(const std::string& prefix, const std::string& unit,
                                      const std::string& lsb_unit) const;

  bool operator==(const InertialSensorErrors&) const = default;  ///< field-wise (scenario equality tests)
};

/// Complete IMU error model.
struct ImuErrorModel {
  InertialSensorErrors accel;  ///< accelerometer triad (unit m/s^2, LSB m/s)
  InertialSensorErrors gyro;   ///< gyro triad (unit rad/s, LSB rad)
  /// Constant gyro g-sensitivity G_g: gyro bias per specific force, (rad/s) / (m/s^2).
  Eigen::Matrix3d gyro_g_sensitivity = Eigen::Matrix3d::Zero();
  /// 1-sigma of each of the nine elements of G_g drawn per run, (rad/s) / (m/s^2).
  double gyro_g_sensitivity_sigma = 0.0;

  /// nullopt if every field is finite and in range, else a message naming the field and unit.
  std::optional<std::string> validate() const;

  bool operator==(const ImuErrorModel&) const = default;  ///< field-wise (scenario equality tests)
};

/// Stochastic parameters of the model in the form a Kalman filter needs for Q and P0
/// (per axis, body frame). Built from the same ImuErrorModel as the simulation.
struct ImuNoisePsd {
  Eigen::Vector3d accel_white;        ///< accelerometer white-noise PSD S_ra ((m/s^2)^2/Hz)
  Eigen::Vector3d gyro_white;         ///< gyro white-noise PSD S_rg ((rad/s)^2/Hz = rad^2/s)
  Eigen::Vector3d accel_bias_rw;      ///< accel bias random-walk PSD S_bad (m^2/s^5)
  Eigen::Vector3d gyro_bias_rw;       ///< gyro bias random-walk PSD S_bgd (rad^2/s^3)
  Eigen::Vector3d accel_gm_sigma;     ///< accel Gauss-Markov stationary sigma (m/s^2)
  Eigen::Vector3d accel_gm_tau;       ///< accel Gauss-Markov correlation time (s)
  Eigen::Vector3d gyro_gm_sigma;      ///< gyro Gauss-Markov stationary sigma (rad/s)
  Eigen::Vector3d gyro_gm_tau;        ///< gyro Gauss-Markov correlation time (s)
  /// Initial uncertainty of the total random accel bias: sqrt(turn_on^2 + gm_sigma^2) (m/s^2).
  /// The fixed bias and scale/misalignment terms are deterministic and not included.
  Eigen::Vector3d accel_bias_initial_sigma;
  /// Initial uncertainty of the total random gyro bias: sqrt(turn_on^2 + gm_sigma^2) (rad/s).
  Eigen::Vector3d gyro_bias_initial_sigma;
};

/// Filter-side view of `model` (see ImuNoisePsd).
ImuNoisePsd imu_noise_psd(const ImuErrorModel& model);

}  // namespace navmc
