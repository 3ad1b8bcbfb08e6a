#pragma once
/// @file
/// Linear covariance analysis (LinCov) of the navigation filter as configured, along the nominal
/// (truth) trajectory: one deterministic pass that propagates the second-moment matrix of
///   z = [eps; u; r]
///   eps : the filter's estimation error in its own layout (state_layout.hpp: what a Monte Carlo
///         run records as `error`, x_hat - x, closed loop),
///   u   : the truth IMU error components the filter does not represent exactly (constant or
///         Gauss-Markov bias components whose dynamics differ from the filter's bias model,
///         scale factors, cross-coupling, g-sensitivity), each a scalar with diagonal dynamics,
///   r   : per satellite and correlated GPS source a unit-variance Gauss-Markov state x (the
///         simulator's own process, gps_error_sources.hpp), present from its first measurement
///         to its last (LinCov knows the schedule, so dropping it afterwards is exact); with the
///         augmented filter's range-error states also, per satellite and modelled source, the
///         error e = r_hat - c x of the filter's state (c the truth sigma, 0 if the truth has no
///         such state; filter/range_error_model.hpp), added when the filter admits the satellite
///         (e = -c x then, P_f row sigma_f^2 and uncorrelated), retired after range_error_hold_s
///         untracked as the filter does, dropped with x after the last measurement (after it,
///         neither reaches the recorded states). e' = phi_f e + (phi_f - phi_t) c x - c w, and the
///         pseudorange row gets h_r on e and h_r c - slant on x (0 when the models match),
/// beside the filter's own covariance P_f (Maybeck vol. 1 ch. 6, Gelb ch. 7: covariance
/// analysis of a suboptimal filter; second moments rather than covariances, so deterministic
/// terms enter as m m^T and the result is what an ensemble RMS shows).
///
/// Dynamics (bias error eps_b = b_hat - b_true, b_true = sum_c b_c, b_c' = -beta_c b_c + w_c,
/// the filter's estimate b_hat' = -beta_f b_hat):
///   eps' = F_f eps + F_fu u + G w
///   eps_b' = -beta_f eps_b + sum_c (beta_c - beta_f) b_c - sum_c w_c
///   dv'  gets + C_b_e (S_a + M_a) f_ib_b,  psi' gets - C_b_e ((S_g + M_g) omega_ib_b + G_g f_ib_b)
/// with F_f = filter::error_dynamics() of the filter's configuration; a bias component whose
/// column (beta_c - beta_f) vanishes needs no u state (its initial value and driving noise go
/// straight into eps_b). The IMU white noise, bias driving noise and receiver clock noise use the
/// truth's PSDs (the filter's Q only enters P_f); the white noise of body axis i enters as S_i times
/// the interval mean of C_b_e(:, i) C_b_e(:, i)^T over the IMU steps (NominalInterval::sum_CC_dt).
/// Discretisation: once per GPS interval, Phi = I + F T + (F T)^2 / 2 and the third-order Q_d of
/// process_model.hpp on [eps; noisy u], exact exp(-T / tau) for the diagonal u and r dynamics;
/// P_f goes through filter::propagate_covariance() with the same linearisation point, so for a
/// matched model the eps block equals P_f to rounding.
/// Update: every scalar measurement the filter would process, in its order (tightly coupled:
/// per satellite pseudorange then rate), with the gain of the filter's own P_f:
///   K = P_f h^T / (h P_f h^T + R_f),  eps+ = eps - K (h eps + h_r r - v),
///   C+ = A C A^T + K R_true K^T,  A = I - [K; 0] [h, 0, h_r]
/// (P_f by the rank-one form P - P h^T h P / S, equal to the filter's Joseph form for its own gain). No
/// innovation gating (LinCov has no innovations).
///
/// Loosely coupled filter: the fix error is A e, A = (G^T W G)^-1 G^T W of the epoch at the truth
/// (lsq_gain()), e the slant GPS error states and the epoch's tracking noise, which enters as
/// temporary states because the fix mixes it into all six whitened scalars (whitened_fix_rows(),
/// R_f = A W^-1 A^T as the run's fix covariance); < 4 satellites or no solution: no update.
/// filter.init = "lsq": position, velocity (and clock) errors at t = 0 are the t = 0 fix's A e,
/// correlated with the GPS error states and with the t = 0 update's noise (kept as states until
/// that update). `[filter.initial_error]`: the fixed components are a deterministic mean m(0)
/// (replacing the P0 draw; a fixed bias error is b_hat - b_true, independent of the truth bias),
/// propagated as m' = Phi m, m+ = A m; LinCovRecord keeps the mean beside the second moment.
/// The fix and the NED attitude view are linearised at the truth (second-order differences).
/// Plugging in other filter layouts: the eps part is addressed only through state::kStateBlocks
/// offsets, F_f/H/P_f come from the filter's builders; an augmented layout needs (1) its F_f and
/// its propagate/update of P_f, (2) the truth counterpart of each new state (the u or r state it
/// estimates, so that eps = x_hat - x and F_fu gets the filter-model difference), (3) its H
/// columns. The scale-factor blocks are part of eps; the range-error channels live in r (their
/// number changes with the satellites) and P_f holds them after the n_f core states.

#include "navmc/lincov/nominal.hpp"
#include "navmc/lincov/source_groups.hpp"
#include "navmc/run/scenario.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace navmc::lincov {

/// Second moments at one record epoch of the nominal pass.
struct LinCovRecord {
  double t = 0.0;                       ///< (s since run start)
  std::size_t epoch = 0;                ///< index into NominalPass::epochs
  /// E[eps eps^T] (n_f x n_f), state_layout units: variance + mean mean^T, what an ensemble
  /// mean square shows
  Eigen::MatrixXd error_moment;
  /// E[eps] (n_f): the deterministic part (fixed initial errors, fixed IMU errors) propagated by
  /// the same linear maps without noise; error_moment - mean mean^T is the covariance
  Eigen::VectorXd error_mean;
  Eigen::MatrixXd filter_covariance;    ///< P_f (n_f x n_f)
};

struct LinCovResult {
  int n_states = 17;                    ///< n_f: 17 (tight) or 15 (loose, INS-only), plus the augmented filter's scale-factor and misalignment blocks (run/recorded_states.hpp layout)
  std::vector<LinCovRecord> records;    ///< record epochs of the Monte Carlo runs (same times)
  int max_augmented_states = 0;         ///< largest dim(u) + dim(r) seen (for reports, bench)
};

/// Whether LinCov can analyse `s`; the message names the key it does not support.
std::optional<std::string> lincov_unsupported(const Scenario& s);

/// One LinCov pass over `nominal` of the scenario `s` with the truth sources in `sources` on (the
/// others contribute nothing; P_f and the gains never depend on it). `imu_axis` 0..2 keeps only
/// that body axis (the row of the component) of the per-axis IMU groups (splits_by_axis()); -1 all.
/// @throws std::invalid_argument with lincov_unsupported()'s message
LinCovResult run_lincov(const Scenario& s, const NominalPass& nominal,
                        const SourceMask& sources = all_sources(),
                        const EarthModel& earth = EarthModel::wgs84(), int imu_axis = -1);

/// NED view of one record (the units and components of EpochRecord: m, m/s, deg; attitude as
/// roll/pitch/yaw differences, linearised: d(euler) = -J(euler)^-1 C_n_e^T psi with J the
/// Euler-rate matrix of z-y-x angles).
struct NedMoments {
  Eigen::Matrix<double, 9, 9> error;   ///< E[e e^T] of (pos NED, vel NED, roll/pitch/yaw)
  Eigen::Matrix<double, 9, 9> filter;  ///< the same map applied to P_f
  Eigen::Matrix<double, 9, 1> mean;    ///< E[e] (the map applied to error_mean)
};

/// The 9 x n_f map from the filter error to (pos NED, vel NED, rpy in deg) at `truth`.
Eigen::Matrix<double, 9, Eigen::Dynamic> ned_map(const NavState& truth, int n_states,
                                                 const EarthModel& earth = EarthModel::wgs84());
NedMoments ned_moments(const LinCovRecord& r, const NavState& truth,
                       const EarthModel& earth = EarthModel::wgs84());

}  // namespace navmc::lincov
