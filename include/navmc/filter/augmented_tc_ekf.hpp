#pragma once
/// @file
/// The generic tightly coupled EKF: any layout beyond the fast 17-state one (tightly_coupled_ekf.hpp),
/// dense but bounded. The state is the 17 states of state_layout.hpp followed by the optional
/// blocks of state::Layout::tightly_coupled_augmented() (today: accelerometer and gyro scale
/// factors). Storage is Eigen with a compile-time maximum dimension (kMaxAugmentedStates), so
/// no step allocates; every block contributes its own F columns, Q, H columns, mean dynamics and
/// feedback (augmented_model.hpp).
///
/// Scale factors (error ds = s_hat - s, IMU model measured = (I + S) true + b + n,
/// imu_error_model.hpp) enter the mechanization as
///   f_hat = (I + S_hat_a)^-1 (f_meas - b_hat_a),  omega_hat = (I + S_hat_g)^-1 (omega_meas - b_hat_g)
/// so, to first order, f_hat - f = -dba - diag(f_ib_b) ds_a and omega_hat - omega =
/// -dbg - diag(omega_ib_b) ds_g, giving the F columns
///   d(dv)/d(ds_a) = -C_b_e diag(f_ib_b),   d(psi)/d(ds_g) = +C_b_e diag(omega_ib_b)
/// with the signs of process_model.hpp (F_v,ba = -C_b_e, F_psi,bg = +C_b_e).
/// Feedback: s_hat -= ds. The scale factors do not enter the GNSS measurements (H columns 0).
///
/// Algorithms: Phi = I + F T + (F T)^2/2, Q_d to third order (as discretize()), P = Phi P Phi^T
/// + Q_d dense; sequential scalar Joseph updates on the whole P. The results equal the dense
/// reference filter of tests/filter to rounding, and for the plain 17-state layout they equal
/// TightlyCoupledEkf to rounding (not bitwise: that class evaluates the same algebra in another
/// order).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/augmented_model.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/layout.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"

#include <Eigen/Core>

namespace navmc::filter {

class AugmentedTcEkf {
 public:
  /// @param[in] cfg     filter configuration (validated here; throws std::invalid_argument);
  ///                    its optional states define the layout
  /// @param[in] earth   Earth model; must outlive the filter
  /// @param[in] nav0, biases0, clock0, sf0  initial estimates
  /// @param[in] P0      initial covariance, layout().size() square, symmetric positive definite
  AugmentedTcEkf(const FilterConfig& cfg, const EarthModel& earth, const NavState& nav0,
                 const InertialBiases& biases0, const ClockState& clock0,
                 const ImuScaleFactors& sf0, const AugMat& P0);

  /// Diagonal P0 of cfg's layout: FilterConfig::initial_covariance() and each optional block's
  /// initial_sigma.
  static AugMat initial_covariance(const FilterConfig& cfg);
  /// The layout cfg's optional states give (state::Layout::tightly_coupled_augmented()).
  static state::Layout layout_of(const FilterConfig& cfg);

  /// Mechanise one IMU interval on the corrected increments, propagate the block means, and P
  /// every covariance_interval_steps steps. dt > 0 (else std::invalid_argument).
  void propagate(const ImuIncrement& measured);
  /// Propagate P over the pending IMU steps (no-op if none).
  void flush_covariance();
  /// One GNSS epoch: pseudoranges (and rates if cfg.use_pseudorange_rate), sequential scalar
  /// Joseph updates in the order of TightlyCoupledEkf::update(), then feedback.
  UpdateResult update(const GnssEpoch& epoch);

  const NavState& nav() const { return nav_; }
  const InertialBiases& biases() const { return biases_; }
  const ClockState& clock() const { return clock_; }
  const ImuScaleFactors& scale_factors() const { return sf_; }
  const AugMat& P() const { return P_; }
  int n_states() const { return n_; }
  const state::Layout& layout() const { return layout_; }
  double covariance_time() const { return P_time_; }
  const FilterHealth& health() const { return health_; }
  const FilterConfig& config() const { return cfg_; }
  double gate_threshold() const { return gate_threshold_; }

 private:
  void check_health(bool factorize);
  ScalarInnovation process_scalar(const AugRow& H, double z, double R);
  void feed_back();

  FilterConfig cfg_;
  const EarthModel* earth_;
  state::Layout layout_;
  int n_ = 0;
  int i_sa_ = -1;  // offset of the accel scale-factor block, -1 if absent
  int i_sg_ = -1;  // gyro
  NavState nav_;
  InertialBiases biases_;
  ClockState clock_;
  ImuScaleFactors sf_;
  AugMat P_;
  AugVec dx_;
  double gate_threshold_;
  double P_time_;
  FilterHealth health_;
  GravityGradientCache gravity_gradient_;
  // Accumulated linearisation since the last covariance propagation: sums over the steps of
  // C dv, C dt, C diag(dv_b), C diag(dtheta_b) (corrected increments, C the step's mean
  // attitude), and the interval.
  Eigen::Vector3d acc_C_dv_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d acc_C_dt_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d acc_C_diag_dv_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d acc_C_diag_dtheta_ = Eigen::Matrix3d::Zero();
  double acc_T_ = 0.0;
  int acc_steps_ = 0;
};

}  // namespace navmc::filter
