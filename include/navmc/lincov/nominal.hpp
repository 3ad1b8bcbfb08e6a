#pragma once
/// @file
/// The nominal pass of linear covariance analysis: everything LinCov needs from the truth of a
/// prepared scenario, computed once and shared by every LinCov pass (the budget's per-source
/// passes reuse it).
///
/// - Trajectory: the scenario's truth. Per GPS interval the linearisation point the filter would
///   form from it (mean attitude, mean specific force in e, gravity gradient; as
///   ErrorStateCore::flush_covariance() does, but from the true increments), plus the
///   attitude-weighted sums of the true increments that the scale-factor, misalignment and
///   g-sensitivity columns need.
/// - GPS: the receiver of run 0 is simulated (GnssSimulator, campaign seed, run index 0) and only
///   its satellite set, order, geometry, C/N0 and reported sigmas are kept, never its noise
///   values. Outages, partial outages, jamming and loss of lock are deterministic functions of
///   the geometry and the schedule and apply as in every Monte Carlo run. Random choices of the
///   receiver (outage rule "random", dropout_probability > 0) differ from run to run; LinCov uses
///   run 0's realisation (a documented limitation).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/gnss/gps_error_sources.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/run/single_run.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace navmc::lincov {

/// One satellite measurement of the nominal pass.
struct NominalSatellite {
  SatelliteObservation obs;  ///< set, geometry and reported sigmas of run 0 (noise-free values)
  double tracking_var_rho = 0.0;   ///< true white code-noise variance (m^2); 0 if noise is off
  double tracking_var_rate = 0.0;  ///< true white rate-noise variance (m^2/s^2)
  /// d rho / d x_s for each correlated source s with unit-variance state x_s: sign * F(el) sigma
  /// (m); 0 for a disabled source.
  std::array<double, kGpsErrorSourceCount> slant{};
};

/// The IMU interval that ends at a GPS epoch.
struct NominalInterval {
  double T = 0.0;                      ///< length (s); 0 for the first epoch
  filter::LinearizationPoint lp;       ///< mean attitude and specific force of the truth
  /// Column 3 i + j: sum over the IMU steps of C_mid(:, i) dv_ib_b(j) (m/s, e-frame);
  /// divided by T it is the derivative of the e-frame specific-force error w.r.t. element
  /// (i, j) of (S_a + M_a) and of the gyro's G_g (with the sign of its row in psi).
  Eigen::Matrix<double, 3, 9> sum_C_dv = Eigen::Matrix<double, 3, 9>::Zero();
  /// Same with dtheta_ib_b (rad): columns of (S_g + M_g).
  Eigen::Matrix<double, 3, 9> sum_C_dtheta = Eigen::Matrix<double, 3, 9>::Zero();
  /// Per body axis i: sum over the steps of C_mid(:, i) C_mid(:, i)^T dt (s). The white noise of
  /// axis i with PSD S_i adds S_i times this to the e-frame velocity (attitude) noise: the mean
  /// attitude of a turning interval is no rotation, so C_mean diag(S) C_mean^T would be off.
  std::array<Eigen::Matrix3d, 3> sum_CC_dt = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                              Eigen::Matrix3d::Zero()};
};

struct NominalEpoch {
  double t = 0.0;                  ///< (s since run start)
  std::int64_t index = 0;          ///< GPS epoch index
  std::uint32_t events = 0;        ///< GnssEventFlags of run 0
  bool record = false;             ///< a Monte Carlo run records this epoch
  NavState truth;                  ///< true state at t
  NominalInterval interval;        ///< the interval since the previous epoch
  std::vector<NominalSatellite> sats;  ///< delivered measurements, in the filter's order
};

struct NominalPass {
  std::vector<NominalEpoch> epochs;
  /// Per PRN (index 0..kMaxPrn) the last epoch index at which it delivers a measurement, -1 if
  /// never: a range-error state is dropped after its last use (exact: it is never observed again).
  std::vector<std::int64_t> last_observed;
  double gps_interval = 0.1;  ///< 1 / GPS rate (s)
};

/// Build the nominal pass of `prep` (see file comment).
/// @throws std::invalid_argument for a scenario LinCov cannot analyse (message names the key)
NominalPass build_nominal(const PreparedScenario& prep, const EarthModel& earth = EarthModel::wgs84());

}  // namespace navmc::lincov
