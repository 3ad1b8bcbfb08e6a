#pragma once
/// @file
/// The generic tightly coupled EKF: any layout beyond the fast 17-state one (tightly_coupled_ekf.hpp),
/// dense but bounded. The state is the 17 states of state_layout.hpp followed by the optional
/// blocks of state::Layout::tightly_coupled_augmented() (accelerometer and gyro scale factors,
/// accelerometer and gyro misalignments). Storage is Eigen with a compile-time maximum dimension (kMaxAugmentedStates), so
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
/// Misalignments (error dm = m_hat - m, the off-diagonal elements of M, measured =
/// (I + S + M) true + b + n): with misalignment states a triad is corrected by the full matrix,
///   f_hat = (I + S_hat_a + M_hat_a)^-1 (f_meas - b_hat_a)   (likewise omega_hat),
/// so f_hat - f = -(I + S_hat + M_hat)^-1 (dS f + dM f + db) and, to first order at small
/// S, M, d(f_hat - f)/d(m_xy) = -e_x f_y: the columns
///   d(dv)/d(dm_a_xy) = -C_b_e e_x f_y,   d(psi)/d(dm_g_xy) = +C_b_e e_x omega_y
/// (the scale-factor columns are the x = y case). Feedback m_hat -= dm; H columns 0.
///
/// Per-satellite range errors (FilterConfig::range_errors, nuisance states): a separate block r
/// after the dense core c above, one state per tracked satellite and modelled source, with
/// diagonal dynamics phi = exp(-T / tau) and Q_r = sigma^2 (1 - phi^2) (exact for the GM
/// process), so over T: P_cc' = Phi P_cc Phi^T + Q_d, P_cr' = Phi P_cr diag(phi),
/// P_rr' = (phi phi^T) o P_rr + Q_r; no (n_c + n_r)^3 product. Their H entries are
/// pseudorange_sign F(el) (gps_error_sources.hpp SlantMap, el as reported by the receiver), zero
/// for the pseudorange rate (the simulated rates carry no range-error derivative). A satellite's
/// states enter at r_hat = 0, P = sigma^2, uncorrelated, when it is first tracked, and leave
/// after hold_s untracked. Common-scope sources: none in the table today (all per satellite).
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
#include "navmc/filter/range_error_model.hpp"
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

  /// Most satellites with range-error states at once (a further one is refused: std::runtime_error).
  static constexpr int kMaxRangeSatellites = 24;
  /// Range-error estimate (source's configured units, m) and its 1-sigma of satellite `prn`,
  /// source `source`; false if the satellite has no states or the source is not modelled.
  bool range_error(int prn, GpsErrorSource source, double& estimate, double& sigma) const;
  /// Satellites that hold range-error states now.
  int range_satellites() const;
  /// The joint covariance [[P_cc, P_cr], [P_rc, P_rr]] over the core and the occupied range-error
  /// slots (slot-major, sources in table order; for tests, allocates).
  Eigen::MatrixXd joint_covariance() const;
  /// Index of (prn, source) in joint_covariance(), -1 if absent.
  int joint_index(int prn, GpsErrorSource source) const;

 private:
  void check_health(bool factorize);
  static constexpr int kMaxRangeStates = kMaxRangeSatellites * static_cast<int>(kGpsErrorSourceCount);
  using RangeVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRangeStates, 1>;
  // One scalar with core row H and, for slot >= 0, the range-error entries h_r (one per source).
  ScalarInnovation process_scalar(const AugRow& H, double z, double R, int slot, const double* h_r);
  void feed_back();
  // Range-error block (augmented_range_errors.cpp).
  void setup_range_block();
  void propagate_range_block(const AugMat& Phi, double T);
  void admit_satellites(const GnssEpoch& epoch);
  int slot_of(int prn) const;
  int range_column(int slot, int src) const { return slot * n_src_ + src; }
  int n_range() const { return n_slots_ * n_src_; }
  double range_prediction(int slot, double elevation, double* h_r) const;

  FilterConfig cfg_;
  const EarthModel* earth_;
  state::Layout layout_;
  int n_ = 0;
  int i_sa_ = -1;  // offset of the accel scale-factor block, -1 if absent
  int i_sg_ = -1;  // gyro
  int i_ma_ = -1;  // accel misalignment block, -1 if absent
  int i_mg_ = -1;  // gyro misalignment
  AugmentedOffsets off_;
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
  // and, with misalignment states, C e_x dv_y and C e_x dtheta_y (AugmentedLinearization::C_M_f).
  Eigen::Matrix<double, 3, 6> acc_C_M_dv_ = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Matrix<double, 3, 6> acc_C_M_dtheta_ = Eigen::Matrix<double, 3, 6>::Zero();
  double acc_T_ = 0.0;
  int acc_steps_ = 0;

  // Range-error block: modelled sources (table index, sign, map, sigma, tau), slots (one per
  // satellite, lowest free first; n_slots_ = highest occupied + 1), estimates, P_cr and P_rr at
  // their full size, allocated once.
  using RangeSource = RangeErrorSourceModel;
  struct Slot {
    int prn = 0;  // 0 = free
    double last_tracked = 0.0;
  };
  int n_src_ = 0;
  std::array<RangeSource, kGpsErrorSourceCount> src_{};
  std::array<Slot, kMaxRangeSatellites> slots_{};
  int n_slots_ = 0;
  Eigen::VectorXd r_hat_, dx_r_;
  Eigen::MatrixXd P_cr_, P_rr_, work_;
};

}  // namespace navmc::filter
