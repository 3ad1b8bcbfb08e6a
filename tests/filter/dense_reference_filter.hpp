#pragma once
/// @file
/// Dense textbook reference of the 17-state tightly coupled EKF (Eigen::MatrixXd, explicit
/// formulas, batch update) used to cross-check the production filter (fixed-size, sequential
/// scalar Joseph updates). Written independently of src/filter: its own F, Qc, H.
///
///   propagation: x_hat via strapdown_update on bias-corrected increments (same as production),
///                F per Groves-style ECEF error dynamics, Phi = I + F T + (F T)^2/2 and
///                Q_d = Qc T + (F Qc + Qc F^T) T^2/2 + (F (F Qc + Qc F^T) + (F Qc + Qc F^T) F^T) T^3/6
///                (or Van Loan's exact block exponential), P = Phi P Phi^T + Q_d.
///   update:      z = h(x_hat) - y, S = H P H^T + R, K = P H^T S^-1, dx = K z,
///                P = (I - K H) P (I - K H)^T + K R K^T, NIS = z^T S^-1 z, then feedback.
/// Augmented layouts (FilterConfig accel_scale_factor / gyro_scale_factor estimated): the 17
/// states, then ds_a, then ds_g (state::Layout::tightly_coupled_augmented() order), with their
/// own textbook terms: mechanization on (meas - b dt) / (1 + s) per axis, F(v, ds_a) =
/// -C diag(f_b), F(psi, ds_g) = +C diag(omega_b), -beta on the diagonal, driving PSD in Qc,
/// zero H columns, feedback s -= ds. Misalignment blocks (accel_misalignment /
/// gyro_misalignment) follow, six states each (xy, xz, yx, yz, zx, zy): mechanization on
/// (I + diag(s) + M)^-1 (meas - b dt) by an LU solve, F(v, m_rc) = -C E_rc f_b,
/// F(psi, m_rc) = +C E_rc omega_b (E_rc the unit matrix of element (r, c)), feedback m -= dm.
/// Library target navmc_dense_reference (also linked by the benchmarks).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"

#include <Eigen/Core>

#include <vector>

namespace navmc::filter::reference {

/// How the reference discretises the continuous model.
enum class Discretisation { kTaylor, kVanLoan };

/// Textbook F (17x17) at position r_eb_e (m), mean attitude C_b_e and specific force f_ib_e (m/s^2,
/// ECEF); gravity gradient by central differences of earth.gravity_ecef if numeric_gravity_gradient.
Eigen::MatrixXd dense_error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                     const Eigen::Vector3d& r_eb_e, const Eigen::Matrix3d& C_b_e,
                                     const Eigen::Vector3d& f_ib_e, bool numeric_gravity_gradient);

/// Textbook Qc (17x17).
Eigen::MatrixXd dense_process_noise(const FilterConfig& cfg);

/// State dimension of cfg's layout: 17 plus 3 per estimated scale-factor triad, 6 per misalignment block.
int dense_state_count(const FilterConfig& cfg);

/// Textbook F and Qc of cfg's (possibly augmented) layout; f_b, omega_b: mean corrected specific
/// force (m/s^2) and rate (rad/s), body.
Eigen::MatrixXd dense_augmented_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                         const Eigen::Vector3d& r_eb_e, const Eigen::Matrix3d& C_b_e,
                                         const Eigen::Vector3d& f_b, const Eigen::Vector3d& omega_b,
                                         bool numeric_gravity_gradient);
Eigen::MatrixXd dense_augmented_process_noise(const FilterConfig& cfg);

/// Van Loan (1978): exp([[-F, Qc], [0, F^T]] T) = [[., Phi^-1 Qd], [0, Phi^T]].
void van_loan(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Qc, double T, Eigen::MatrixXd& Phi,
              Eigen::MatrixXd& Qd);

/// Batch TC measurement model: rows ordered as the production filter orders them (per satellite:
/// pseudorange, then rate if use_rate).
struct DenseMeasurements {
  Eigen::VectorXd z;      ///< h(x_hat) - y
  Eigen::MatrixXd H;      ///< m x 17
  Eigen::VectorXd R;      ///< diagonal of R
};
DenseMeasurements dense_tc_measurements(const FilterConfig& cfg, const GnssEpoch& epoch,
                                        const NavState& nav, const ClockState& clock);

class DenseReferenceTc {
 public:
  DenseReferenceTc(const FilterConfig& cfg, const EarthModel& earth, const NavState& nav0,
                   const InertialBiases& biases0, const ClockState& clock0,
                   const Eigen::MatrixXd& P0, Discretisation disc = Discretisation::kTaylor,
                   const Eigen::Vector3d& s_a0 = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& s_g0 = Eigen::Vector3d::Zero(),
                   const Eigen::Matrix3d& m_a0 = Eigen::Matrix3d::Zero(),
                   const Eigen::Matrix3d& m_g0 = Eigen::Matrix3d::Zero());

  /// One IMU step with covariance propagation over that step.
  void propagate(const ImuIncrement& measured);

  /// Batch update with all rows, or only those with keep[i] (same order as dense_tc_measurements)
  /// when keep is non-empty. Returns the batch NIS of the used rows.
  double update(const GnssEpoch& epoch, const std::vector<bool>& keep = {});

  const NavState& nav() const { return nav_; }
  const InertialBiases& biases() const { return biases_; }
  const ClockState& clock() const { return clock_; }
  const Eigen::Vector3d& accel_scale_factor() const { return s_a_; }
  const Eigen::Vector3d& gyro_scale_factor() const { return s_g_; }
  const Eigen::Matrix3d& accel_misalignment() const { return m_a_; }
  const Eigen::Matrix3d& gyro_misalignment() const { return m_g_; }
  const Eigen::MatrixXd& P() const { return P_; }
  /// Error-state correction dx of the last update (before feedback).
  const Eigen::VectorXd& last_correction() const { return dx_; }

 private:
  FilterConfig cfg_;
  const EarthModel* earth_;
  NavState nav_;
  InertialBiases biases_;
  ClockState clock_;
  Eigen::Vector3d s_a_, s_g_;
  Eigen::Matrix3d m_a_, m_g_;
  int n_;
  Eigen::MatrixXd P_;
  Eigen::VectorXd dx_;
  Discretisation disc_;
};

}  // namespace navmc::filter::reference
