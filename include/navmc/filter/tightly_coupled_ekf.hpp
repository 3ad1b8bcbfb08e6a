#pragma once
/// @file
/// Tightly coupled, closed-loop, 17-state error-state EKF (GPS pseudorange + pseudorange rate,
/// Groves ch. 14.3). Conventions: error_state_core.hpp (dx = x_hat - x, psi convention, z =
/// predicted - measured) and tc_measurement_model.hpp (H rows).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/error_state_core.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/ins/nav_state.hpp"

namespace navmc::filter {

/// The 1-sigma values the filter's measurement model assigns to one satellite's observation:
/// the configured absolute value (FilterConfig::pseudorange_sigma, pseudorange_rate_sigma) when
/// set, else the observation's own, tracking-only or receiver-reported per
/// FilterConfig::measurement_sigma. R = sigma^2 times the variance scale. One definition for the
/// filter and for linear covariance analysis (src/lincov/), which must use the filter's R.
struct MeasurementSigmas {
  double pseudorange;       ///< m
  double pseudorange_rate;  ///< m/s
};
inline MeasurementSigmas measurement_sigmas(const FilterConfig& cfg, const SatelliteObservation& sat) {
  const bool tracking = cfg.measurement_sigma == MeasurementSigma::kTracking;
  return {cfg.pseudorange_sigma > 0.0 ? cfg.pseudorange_sigma
          : tracking                  ? sat.sigma_pseudorange_tracking
                                      : sat.sigma_pseudorange,
          cfg.pseudorange_rate_sigma > 0.0 ? cfg.pseudorange_rate_sigma : sat.sigma_pseudorange_rate};
}

class TightlyCoupledEkf {
 public:
  /// @param[in] cfg              validated here (throws std::invalid_argument)
  /// @param[in] earth            Earth model; must outlive the filter
  /// @param[in] initial_estimate navigation estimate at t0 (ECEF)
  /// @param[in] initial_biases   bias estimates (body; m/s^2, rad/s)
  /// @param[in] initial_clock    clock estimate (m, m/s)
  /// @param[in] P0               initial error covariance (17x17, SPD),
  ///                             e.g. cfg.initial_covariance()
  TightlyCoupledEkf(const FilterConfig& cfg, const EarthModel& earth,
                    const NavState& initial_estimate, const InertialBiases& initial_biases,
                    const ClockState& initial_clock, const state::StateCov& P0);

  /// Mechanization on bias-corrected increments and covariance propagation.
  /// @param[in] measured raw IMU increments (rad, m/s, body), dt > 0
  void propagate(const ImuIncrement& measured) { core_.propagate(measured); }

  /// Sequential update with every satellite of the epoch: for each satellite its pseudorange, then
  /// (if cfg.use_pseudorange_rate) its rate. R = sigma^2 * variance scale from the observation.
  /// Any number of satellites; 0 is a no-op (performed = false). The epoch is assumed to be at the
  /// filter's current time (no time alignment is done here).
  /// @throws std::invalid_argument if a used sigma is not finite and > 0
  UpdateResult update(const GnssEpoch& epoch);

  /// Bring P up to the navigation time (only matters with covariance_interval_steps > 1).
  void flush_covariance() { core_.flush_covariance(); }

  const NavState& nav() const { return core_.nav(); }
  const InertialBiases& biases() const { return core_.biases(); }
  const ClockState& clock() const { return core_.clock(); }
  const state::StateCov& P() const { return core_.P(); }
  double covariance_time() const { return core_.covariance_time(); }
  const FilterHealth& health() const { return core_.health(); }
  const FilterConfig& config() const { return core_.config(); }
  /// Gate threshold on nu^2 / S (+inf when off), chi-square(1) quantile of gate_probability.
  double gate_threshold() const { return core_.gate_threshold(); }

 private:
  ErrorStateCore<state::kNx> core_;
};

}  // namespace navmc::filter
