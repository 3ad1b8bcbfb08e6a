#pragma once
/// @file
/// Linearised INS error dynamics in ECEF and their discretisation (the propagation half of the
/// filters; the measurement half is in tc_measurement_model.hpp).
///
/// Error convention (state_layout.hpp): dx = x_hat - x, C_hat_b_e = (I - [psi x]) C_b_e.
/// IMU model: measured = true + bias + white noise, the filter mechanises
/// f_hat = f_meas - b_hat_a = f - dba + w_a and omega_hat = omega - dbg + w_g. Derived from
/// the ECEF mechanization (Groves 5.27-5.38); compare Groves (14.48)-(14.50), whose signs differ
/// because of his opposite attitude-error and bias-error conventions:
///
///   d(dr)/dt  =  dv
///   d(dv)/dt  =  Gamma dr  - 2 Omega_ie dv  + [(C_b_e f_ib_b) x] psi  - C_b_e dba  + C_b_e w_a
///   d(psi)/dt = -Omega_ie psi                                         + C_b_e dbg  - C_b_e w_g
///   d(dba)/dt = -dba / tau_a  + w_ba      (Gauss-Markov; 0 for random walk)
///   d(dbg)/dt = -dbg / tau_g  + w_bg
///   d(dcb)/dt =  dcd + w_f,   d(dcd)/dt = w_g_clk
///
/// Gamma = d g / d r is the gradient of normal gravity (gravitation + centrifugal), taken by
/// central differences of EarthModel::gravity_ecef (step 10 m; error < 1e-12 1/s^2). A
/// point-mass gradient would be ~1.6 % off in single entries (J2), which the Jacobian test
/// resolves.
/// The filters cache Gamma and re-evaluate it after 1 km of motion (relative change < 5e-4).
///
/// Discretisation over T (one IMU step or N accumulated steps):
///   Phi = I + F T + (F T)^2 / 2
///   Q_d = Qc T + A T^2/2 + (F A + A F^T) T^3/6,  A = F Qc + Qc F^T
/// i.e. the Taylor series of the Van Loan integral int_0^T e^{F s} Qc e^{F^T s} ds to third order
/// (exact for the clock block: Q11 = S_f T + S_g T^3/3, Q12 = S_g T^2/2, Q22 = S_g T).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/state_layout.hpp"

#include <Eigen/Core>

namespace navmc::filter {

/// Quantities the error dynamics are linearised about, averaged over the propagation interval.
struct LinearizationPoint {
  Eigen::Vector3d r_eb_e = Eigen::Vector3d::Zero();     ///< position (m, ECEF)
  Eigen::Matrix3d C_b_e = Eigen::Matrix3d::Identity();  ///< mean body-to-ECEF attitude (-)
  Eigen::Vector3d f_ib_e = Eigen::Vector3d::Zero();     ///< mean bias-corrected specific force,
                                                        ///< resolved in e (m/s^2)
  Eigen::Matrix3d gravity_gradient = Eigen::Matrix3d::Zero();  ///< d g / d r at r_eb_e (1/s^2)
};

/// Gravity gradient d g_b_e / d r_eb_e (1/s^2) by central differences of earth.gravity_ecef
/// (six evaluations, step 10 m).
/// @param[in] earth   Earth model
/// @param[in] r_eb_e  position (m, ECEF), outside the focal disc
Eigen::Matrix3d gravity_gradient(const EarthModel& earth, const Eigen::Vector3d& r_eb_e);

/// Caches gravity_gradient() and refreshes it when the position moved more than kRefreshDistance.
class GravityGradientCache {
 public:
  static constexpr double kRefreshDistance = 1000.0;  ///< m; Gamma changes ~5e-7 relative per m
  const Eigen::Matrix3d& at(const EarthModel& earth, const Eigen::Vector3d& r_eb_e);

 private:
  Eigen::Matrix3d gamma_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r_ = Eigen::Vector3d::Zero();
  bool valid_ = false;
};

/// Continuous-time system matrix F (17x17, 1/s) of the error state (see file comment);
/// Gamma is taken from lp.gravity_gradient.
state::StateCov error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                               const LinearizationPoint& lp);

/// Continuous-time process-noise PSD matrix Qc = G Q G^T (17x17), scaled by
/// cfg.process_noise_scale. Constant: the white-noise PSDs are isotropic, so C_b_e drops out
/// (C S I C^T = S I).
state::StateCov continuous_process_noise(const FilterConfig& cfg);

/// Discrete transition and process noise of an N-state linear system over T.
template <int N>
struct Discretized {
  Eigen::Matrix<double, N, N> Phi;  ///< transition matrix
  Eigen::Matrix<double, N, N> Qd;   ///< discrete process noise covariance
};

/// Second-order Phi and third-order Q_d over T (s), see file comment. Instantiated for N = 15, 17.
template <int N>
Discretized<N> discretize(const Eigen::Matrix<double, N, N>& F,
                          const Eigen::Matrix<double, N, N>& Qc, double T);

/// P <- Phi P Phi^T + Q_d over T (s) with exactly the Phi and Q_d of
/// discretize(error_dynamics(cfg, earth, lp), continuous_process_noise(cfg), T) (equal up to
/// rounding), evaluated on the 3x3 block structure instead of dense N x N products:
///   - Phi = [[Phi_nn, Phi_nr], [0, Phi_rr]] with n = (dr, dv, psi), r = (dba, dbg[, clock]):
///     Phi_rr is diagonal but for the 2x2 clock block, Phi_nn / Phi_nr have 11 non-zero 3x3
///     blocks (Phi_pos,bg = 0; psi row only psi and dbg);
///   - X = [Phi_nn Phi_nr] P (9 x N), P'_nn = X Phi_n^T, P'_nr = X_r Phi_rr^T,
///     P'_rr = Phi_rr P_rr Phi_rr^T; Q_d from closed-form blocks (Qc diagonal and isotropic per
///     block, see the derivation in process_model.cpp).
/// About 2 400 multiply-adds instead of ~15 000 for the dense form; no heap allocation.
/// P must be symmetric (it is read as row-major); the result is exactly symmetric.
/// @param[in]     cfg    filter configuration (bias models, PSDs, process_noise_scale)
/// @param[in]     earth  Earth model (rotation rate)
/// @param[in]     lp     linearization point (mean attitude, specific force in e, gravity gradient)
/// @param[in]     T      propagation interval (s), > 0
/// @param[in,out] P      covariance (N = 17 with clock, 15 without)
template <int N>
void propagate_covariance(const FilterConfig& cfg, const EarthModel& earth,
                          const LinearizationPoint& lp, double T, Eigen::Matrix<double, N, N>& P);

}  // namespace navmc::filter
