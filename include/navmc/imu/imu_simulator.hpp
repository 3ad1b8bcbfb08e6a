#pragma once
/// @file
/// IMU measurement simulator: corrupts true ImuIncrements with an ImuErrorModel.
///
/// Reproducibility contract (every draw is a pure function of (campaign seed, run index, source,
/// substream, sample index); sample k = the k-th increment passed to measure(), from 0):
///   source               substream  index          use
///   kImuAccelTurnOn      0          axis           accel turn-on bias
///   kImuGyroTurnOn       0          axis           gyro turn-on bias
///   kImuScaleMisalign    0 accel,   axis           scale factor of axis
///                        1 gyro     3 + j          off-diagonal j of M, order (0,1) (0,2) (1,0)
///                                                  (1,2) (2,0) (2,1)
///   kImuGSensitivity     0          3 * row + col  element of G_g
///   kImuAccelWhite       0          3 k + axis     white noise of interval k
///   kImuGyroWhite        0          3 k + axis     white noise of interval k
///   kImuAccelMarkov      0          3 k + axis     GM driving noise, interval k -> k + 1
///                        1          axis           initial GM value (stationary draw)
///   kImuGyroMarkov       0 / 1      as accel
///   kImuAccelRandomWalk  0          3 k + axis     random-walk step, interval k -> k + 1
///   kImuGyroRandomWalk   0          3 k + axis     as accel
/// Terms whose sigma is zero draw nothing, and switching one term on does not change any other.
///
/// Bias timing: the bias b(k) is held constant over interval k (its value at the start of the
/// interval); between intervals the Gauss-Markov part uses the exact discretization
///   x(k+1) = exp(-dt_k/tau) x(k) + sigma sqrt(1 - exp(-2 dt_k/tau)) w(k),
/// valid for any (even varying) IMU rate, and the random walk x(k+1) = x(k) + q sqrt(dt_k) w(k).
/// The piecewise-constant approximation of the bias within one interval errs by O(dt/tau).

#include "navmc/imu/imu_error_model.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/random/philox_stream.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace navmc {

/// Per-run constant errors after the per-run draws.
struct ImuRunErrors {
  /// I + S_a + M_a: maps true to measured velocity increment (dimensionless).
  Eigen::Matrix3d accel_matrix = Eigen::Matrix3d::Identity();
  /// I + S_g + M_g: maps true to measured angle increment (dimensionless).
  Eigen::Matrix3d gyro_matrix = Eigen::Matrix3d::Identity();
  /// G_g, (rad/s) / (m/s^2).
  Eigen::Matrix3d gyro_g_sensitivity = Eigen::Matrix3d::Zero();
  /// Fixed + turn-on accel bias, body axes (m/s^2).
  Eigen::Vector3d accel_bias_constant = Eigen::Vector3d::Zero();
  /// Fixed + turn-on gyro bias, body axes (rad/s).
  Eigen::Vector3d gyro_bias_constant = Eigen::Vector3d::Zero();
};

/// Draw the per-run constant errors of `model` for (campaign_seed, run_index).
/// @throws std::invalid_argument if model.validate() fails.
ImuRunErrors draw_imu_run_errors(const ImuErrorModel& model, std::uint64_t campaign_seed,
                                 std::uint32_t run_index);

/// Streaming IMU simulator for one run. Feed the true increments in time order; each call to
/// measure() returns the measured increment and advances the sample index by one.
/// Cost per sample: a few 3x3 products plus 3 normals per active stochastic term.
class ImuSimulator {
 public:
  /// @throws std::invalid_argument if model.validate() fails.
  ImuSimulator(const ImuErrorModel& model, std::uint64_t campaign_seed, std::uint32_t run_index);

  /// Measured increment for the true increment `truth` (same t and dt; body frame b).
  /// @param[in] truth true increment; truth.dt > 0 (s), dtheta_ib_b (rad), dv_ib_b (m/s).
  ImuIncrement measure(const ImuIncrement& truth);

  /// Total accel bias b_a (m/s^2, body axes) applied over the interval of the last measure()
  /// call; before the first call, the bias that the first interval will use.
  const Eigen::Vector3d& accel_bias() const { return b_a_; }
  /// Total gyro bias b_g (rad/s, body axes), same timing as accel_bias().
  const Eigen::Vector3d& gyro_bias() const { return b_g_; }
  /// The per-run constant errors in use.
  const ImuRunErrors& run_errors() const { return run_; }
  /// Index of the next sample to be measured.
  std::uint64_t sample_index() const { return k_; }

 private:
  static constexpr std::size_t kBlock = 256;  // samples per batched normal draw
  struct Source {
    PhiloxStream stream;
    bool active = false;
    std::array<double, 3 * kBlock> buf{};
  };
  void refill(std::uint64_t k);
  void update_dt_constants(double dt);
  Eigen::Vector3d normals3(const Source& s) const;

  ImuErrorModel model_;
  ImuRunErrors run_;
  Source accel_white_, gyro_white_, accel_gm_, gyro_gm_, accel_rw_, gyro_rw_;
  std::uint64_t k_ = 0;
  std::uint64_t block_start_ = ~std::uint64_t{0};

  Eigen::Vector3d gm_a_ = Eigen::Vector3d::Zero();  // Gauss-Markov states (m/s^2, rad/s)
  Eigen::Vector3d gm_g_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rw_a_ = Eigen::Vector3d::Zero();  // random-walk states
  Eigen::Vector3d rw_g_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_g_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d quant_residual_v_ = Eigen::Vector3d::Zero();  // carry-over (m/s)
  Eigen::Vector3d quant_residual_theta_ = Eigen::Vector3d::Zero();  // carry-over (rad)

  // Constants that depend only on dt, cached for the last dt seen.
  double cached_dt_ = -1.0;
  double sqrt_dt_ = 0.0;
  Eigen::Vector3d phi_a_, phi_g_;        // exp(-dt/tau)
  Eigen::Vector3d drive_a_, drive_g_;    // sigma sqrt(1 - exp(-2 dt/tau))
  Eigen::Vector3d white_a_, white_g_;    // density sqrt(dt)
  Eigen::Vector3d rw_step_a_, rw_step_g_;  // q sqrt(dt)
};

/// Result of simulating a whole run at once.
struct ImuSimulation {
  std::vector<ImuIncrement> measured;      ///< one per true increment
  std::vector<Eigen::Vector3d> accel_bias; ///< b_a over interval k (m/s^2, body)
  std::vector<Eigen::Vector3d> gyro_bias;  ///< b_g over interval k (rad/s, body)
  ImuRunErrors run_errors;                 ///< per-run constants
};

/// Convenience wrapper: run an ImuSimulator over `truth`.
ImuSimulation simulate_imu(const ImuErrorModel& model, std::span<const ImuIncrement> truth,
                           std::uint64_t campaign_seed, std::uint32_t run_index);

}  // namespace navmc
