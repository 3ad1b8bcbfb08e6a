#pragma once
/// @file
/// Closed-loop error-state Kalman filter core shared by the tightly coupled (17 states),
/// loosely coupled and INS-only (15 states) filters: bias-corrected strapdown mechanization,
/// covariance propagation, sequential scalar Joseph-form updates and feedback.
///
/// Error convention (state_layout.hpp): dx = x_hat - x; C_hat_b_e = (I - [psi x]) C_b_e.
/// Measurement convention: for a measurement y = h(x) + v, the filter forms
///   z = h(x_hat) - y  ~=  H dx - v,   H = d h / d dx   (Jacobian w.r.t. the error state),
/// so H is the plain derivative of the measurement function (e.g. d rho / d dr = -u^T, d rho /
/// d dcb = +1) and the innovation z - H dx is PREDICTED minus MEASURED.
/// Feedback after each epoch (then dx = 0):
///   r -= dr, v -= dv, C_b_e = orth(exp_so3(psi) C_hat_b_e), b_a -= dba, b_g -= dbg,
///   clock bias -= dcb, drift -= dcd.
///
/// Propagation and update are separate member functions so either can be optimised on its own;
/// no heap allocation per IMU step.

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/ins/nav_state.hpp"

#include <Eigen/Core>

namespace navmc::filter {

/// Chi-square(1) gate threshold on nu^2 / S for acceptance probability p (0 -> gating off, returns
/// +infinity). Boost.Math quantile.
double chi_square_gate_threshold(double probability);

template <int Nx>
class ErrorStateCore {
  static_assert(Nx == state::kNx || Nx == state::kNxInertial, "17 (TC) or 15 (LC / INS-only)");

 public:
  static constexpr bool kHasClock = (Nx == state::kNx);
  using Vec = Eigen::Matrix<double, Nx, 1>;
  using Cov = Eigen::Matrix<double, Nx, Nx>;
  using Row = Eigen::Matrix<double, 1, Nx>;

  /// @param[in] cfg       filter configuration (validated here; throws std::invalid_argument)
  /// @param[in] earth     Earth model; must outlive the filter
  /// @param[in] nav0      initial navigation estimate (ECEF)
  /// @param[in] biases0   initial bias estimates (body)
  /// @param[in] clock0    initial clock estimate (m, m/s); ignored for 15 states
  /// @param[in] P0        initial error covariance (symmetric positive definite)
  ErrorStateCore(const FilterConfig& cfg, const EarthModel& earth, const NavState& nav0,
                 const InertialBiases& biases0, const ClockState& clock0, const Cov& P0);

  /// Mechanise one IMU interval on bias-corrected increments (dv - b_a dt, dtheta - b_g dt),
  /// propagate the bias/clock means, and propagate P every covariance_interval_steps steps.
  /// @param[in] measured  raw IMU increments (rad, m/s, body); dt > 0 (else std::invalid_argument)
  void propagate(const ImuIncrement& measured);

  /// Propagate P over the IMU steps accumulated since the last covariance propagation (no-op if
  /// none). Called automatically before every update.
  void flush_covariance();

  /// Start a measurement epoch: flush the covariance, set dx = 0. Returns false if diverged.
  bool begin_update();

  /// One sequential scalar update of the error state with the measurement row H (1 x Nx),
  /// z = h(x_hat) - y (evaluated at the epoch's prior nominal state) and noise variance R.
  /// Joseph form. Gate: reject if nu^2 / S > gate threshold.
  ScalarInnovation process_scalar(const Row& H, double z, double R);

  /// End a measurement epoch: feed dx back into the nominal state, reset dx, symmetrise P and
  /// check health (finite, LLT, position-sigma bound).
  void finish_update();

  const NavState& nav() const { return nav_; }
  const InertialBiases& biases() const { return biases_; }
  /// Clock estimate (m, m/s); always zero for the 15-state filters.
  const ClockState& clock() const { return clock_; }
  /// Error covariance as of the last covariance propagation (see covariance_time()).
  const Cov& P() const { return P_; }
  /// Time (s) P refers to; differs from nav().t while IMU steps are pending (interval > 1).
  double covariance_time() const { return P_time_; }
  const FilterHealth& health() const { return health_; }
  const FilterConfig& config() const { return cfg_; }
  const EarthModel& earth() const { return *earth_; }
  /// Gate threshold on nu^2 / S (+inf when gating is off).
  double gate_threshold() const { return gate_threshold_; }

 private:
  void check_health(bool factorize);
  void set_failure(FilterStatus s, const char* reason);

  FilterConfig cfg_;
  const EarthModel* earth_;
  NavState nav_;
  InertialBiases biases_;
  ClockState clock_;
  Cov P_;
  Vec dx_ = Vec::Zero();
  Cov Qc_;
  double gate_threshold_;
  double P_time_;
  FilterHealth health_;
  GravityGradientCache gravity_gradient_;

  // Covariance-propagation accumulators since the last flush.
  int acc_steps_ = 0;
  double acc_T_ = 0.0;
  Eigen::Vector3d acc_C_dv_ = Eigen::Vector3d::Zero();  // sum of C_mid (dv - b_a dt) (m/s, e)
  Eigen::Matrix3d acc_C_dt_ = Eigen::Matrix3d::Zero();  // sum of C_mid dt (s)
  // Gauss-Markov mean decay exp(-dt / tau) cached for the last IMU interval seen.
  double decay_dt_ = -1.0;
  double decay_a_ = 1.0;
  double decay_g_ = 1.0;
};

extern template class ErrorStateCore<state::kNx>;
extern template class ErrorStateCore<state::kNxInertial>;

}  // namespace navmc::filter
