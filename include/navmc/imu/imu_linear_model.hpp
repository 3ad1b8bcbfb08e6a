#pragma once
/// @file
/// Linear description of the IMU error model (imu_error_model.hpp), for estimators and linear
/// covariance analysis: the model as a list of scalar components, each with its dynamics, the
/// PSD of its driving noise, its deterministic mean and the variance of its per-run random part.
/// Written from the same fields the simulator (imu_simulator.hpp) draws from:
///   measured f     = f + (S_a + M_a) f + b_a + n_a
///   measured omega = omega + (S_g + M_g) omega + G_g f + b_g + n_g
///   b = fixed + turn-on (constant) + Gauss-Markov (b' = -b / tau + w, q = 2 sigma^2 / tau,
///       stationary start) + random walk (b' = w, q = rw^2, starts at 0).
/// Quantization (bounded, non-accumulating with residual carry-over) has no linear component.

#include "navmc/imu/imu_error_model.hpp"

#include <vector>

namespace navmc {

enum class ImuTriad { kAccel, kGyro };

enum class ImuComponentKind {
  kBiasConstant,     ///< fixed + turn-on bias of one axis (unit)
  kBiasGaussMarkov,  ///< first-order Gauss-Markov bias of one axis (unit)
  kBiasRandomWalk,   ///< bias random walk of one axis (unit)
  kScaleFactor,      ///< diagonal element (row, row) of S (-)
  kMisalignment,     ///< off-diagonal element (row, col) of M (rad)
  kGSensitivity,     ///< element (row, col) of G_g ((rad/s)/(m/s^2)); triad = kGyro
};

/// One scalar error component. Its contribution to the measured rate of `triad`, row `row`:
/// the component itself (biases), times the true rate of axis `col` (S, M: f or omega of its own
/// triad) or times the true specific force of axis `col` (G_g).
struct ImuComponent {
  ImuTriad triad = ImuTriad::kAccel;
  ImuComponentKind kind = ImuComponentKind::kBiasConstant;
  int row = 0;                ///< body axis 0..2 of the measurement it corrupts
  int col = 0;                ///< body axis 0..2 of the rate it multiplies (= row for biases)
  double beta = 0.0;          ///< x' = -beta x + w (1/s): 1/tau for Gauss-Markov, else 0
  double driving_psd = 0.0;   ///< PSD of w (unit^2/s); 0 for constants
  double mean = 0.0;          ///< deterministic part (fixed bias, scale_factor, misalignment, G_g)
  double variance = 0.0;      ///< variance of the per-run random part at t = 0
};

/// Every non-zero component of `model` (a component with zero mean, variance and PSD is left
/// out), accel triad first, in the order biases (constant, GM, RW per axis), scale factors,
/// misalignments (row-major, off-diagonal), then g-sensitivity.
std::vector<ImuComponent> imu_linear_components(const ImuErrorModel& model);

}  // namespace navmc
