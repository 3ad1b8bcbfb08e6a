#pragma once
/// @file
/// Configuration of the navigation filters (tightly coupled, loosely coupled, INS-only).
/// Plain aggregate, SI units throughout; the TOML loader converts human units into these fields.

#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/gps_error_sources.hpp"
#include "navmc/units.hpp"

#include <optional>
#include <string>

namespace navmc::filter {

/// Stochastic model of one inertial sensor bias triad (same parameters on all three axes).
enum class BiasModel {
  kGaussMarkov,  ///< first-order Gauss-Markov: b' = -b / tau + w, E[w w] = 2 sigma^2 / tau
  kRandomWalk,   ///< random walk: b' = w, E[w w] = rw_psd
  kRandomConstant,  ///< random constant: b' = 0 (no driving noise; only P0 spreads it)
};

/// Which receiver-reported 1-sigma the tightly coupled filter's R is built from.
enum class MeasurementSigma {
  kReceiver,  ///< SatelliteObservation::sigma_pseudorange: what the receiver reports (tracking or UERE)
  kTracking,  ///< SatelliteObservation::sigma_pseudorange_tracking: the white tracking noise only,
              ///< right for a filter whose states model the correlated range errors
};

/// Bias process of one sensor triad. Only the fields of the selected model are used.
struct BiasProcess {
  BiasModel model = BiasModel::kGaussMarkov;
  double sigma = 0.0;   ///< GM steady-state 1-sigma (m/s^2 for accelerometers, rad/s for gyros)
  double tau = 3600.0;  ///< GM correlation time (s), > 0
  double rw_psd = 0.0;  ///< RW white-noise PSD ((m/s^2)^2/s accel, (rad/s)^2/s gyro)

  bool operator==(const BiasProcess&) const = default;

  /// Continuous-time driving-noise PSD of the bias state (unit^2/s): 2 sigma^2 / tau, rw_psd or 0.
  double driving_psd() const;
  /// Mean-dynamics coefficient of b' = -beta b: 1 / tau for GM, 0 for RW and RC (1/s).
  double beta() const;
};

/// A scale-factor triad the augmented filter (augmented_tc_ekf.hpp) estimates: three states
/// ds = s_hat - s (-, body axes), the same model on all three axes. The fast 15/17-state filters
/// have no such states and refuse a configuration that asks for them.
/// The same struct describes a misalignment block (MisalignmentStates): six states
/// dm = m_hat - m (rad), the off-diagonal elements of the triad's cross-coupling matrix M;
/// there `process` sigma and `initial_sigma` are in rad and rw_psd in rad^2/s.
struct ScaleFactorStates {
  bool estimated = false;  ///< add the three states to the filter
  /// Process of the scale-factor error: random constant (no driving noise) or Gauss-Markov
  /// (sigma = steady-state 1-sigma (-), tau (s)) or random walk (rw_psd, 1/s).
  BiasProcess process{BiasModel::kRandomConstant, 0.0, 3600.0, 0.0};
  double initial_sigma = 0.0;  ///< P0 1-sigma per axis (-), > 0 when estimated

  bool operator==(const ScaleFactorStates&) const = default;
};

/// A misalignment block of the augmented filter: the six off-diagonal elements of a triad's
/// cross-coupling matrix M (imu_error_model.hpp: measured = (I + S + M) true, M(x, y) couples the
/// true axis y into the measured axis x), rad, same fields as ScaleFactorStates.
using MisalignmentStates = ScaleFactorStates;

/// Per-satellite range-error states of the augmented filter: for every tracked satellite one
/// state per modelled correlated source (gps_error_sources.hpp), in the source's configured units
/// (zenith delay for iono/tropo, the range error for the satellite clock, the value scaled by
/// 1/sin(el) for multipath): a first-order Gauss-Markov process of stationary 1-sigma `sigma` and
/// correlation time `tau`, entering the pseudorange as pseudorange_sign F(el) x (the source's
/// SlantMap). Nuisance states: not recorded, not in the recorded NEES.
struct RangeErrorStates {
  bool estimated = false;
  /// The modelled sources, indexed by GpsErrorSource (enabled = modelled; sigma m, tau s).
  std::array<GaussMarkovConfig, kGpsErrorSourceCount> sources{};
  /// A satellite's states are kept this long after it was last tracked (s), >= 0. Dropping them
  /// during an outage would throw away the correlation the states carry (iono tau 1800 s): when
  /// the satellite returns, its old estimate is still good, a re-added state starts from the
  /// stationary P0 and the filter forgets what it knew.
  double hold_s = 600.0;

  bool operator==(const RangeErrorStates&) const = default;
  /// Number of modelled sources (enabled with sigma > 0).
  int source_count() const {
    int n = 0;
    for (const GaussMarkovConfig& g : sources) n += g.enabled && g.sigma > 0.0 ? 1 : 0;
    return n;
  }
};

/// Initial 1-sigma uncertainties per state block (isotropic within a block).
struct InitialSigmas {
  double position = 10.0;        ///< per axis (m)
  double velocity = 0.1;         ///< per axis (m/s)
  double attitude = 1.0e-3;      ///< per axis (rad)
  double accel_bias = 1.0e-3;    ///< per axis (m/s^2)
  double gyro_bias = 5.0e-6;     ///< per axis (rad/s)
  double clock_bias = 100.0;     ///< receiver clock bias c*dt (m)
  double clock_drift = 10.0;     ///< receiver clock drift c*ddt (m/s)

  bool operator==(const InitialSigmas&) const = default;
};

/// Filter settings. Defaults: tactical-grade IMU, low-quality TCXO, 100 Hz IMU / 10 Hz GNSS.
struct FilterConfig {
  /// Accelerometer white noise (velocity random walk) PSD, (m/s^2)^2/Hz, per axis.
  /// Default: VRW 0.03 m/s/sqrt(h) -> (0.03/60)^2.
  double accel_vrw_psd = (0.03 * units::kMPerSPerSqrtHour) * (0.03 * units::kMPerSPerSqrtHour);
  /// Gyro white noise (angle random walk) PSD, (rad/s)^2/Hz, per axis.
  /// Default: ARW 0.1 deg/sqrt(h) -> (0.1 deg / 60)^2.
  double gyro_arw_psd = (0.1 * units::kDegPerSqrtHour) * (0.1 * units::kDegPerSqrtHour);
  /// Accelerometer bias process. Default: GM 100 ug, 300 s.
  BiasProcess accel_bias{BiasModel::kGaussMarkov, 100.0 * units::kMicroG, 300.0, 0.0};
  /// Gyro bias process. Default: GM 1 deg/h, 300 s.
  BiasProcess gyro_bias{BiasModel::kGaussMarkov, 1.0 * units::kDegPerHour, 300.0, 0.0};
  /// Receiver clock white-frequency PSD S_f with c^2 folded in (m^2/s): S_f = c^2 h0 / 2.
  /// Two-state clock model (Brown & Hwang 4th ed. §9.3; docs/gnss-models.md#receiver-clock): Q11 = S_f T + S_g T^3/3, Q12 = S_g T^2/2, Q22 = S_g T.
  /// Default: low-quality TCXO, h0 = 2e-19 -> 8.988 e-3 m^2/s.
  double clock_sf = units::kSpeedOfLight * units::kSpeedOfLight * 2.0e-19 / 2.0;
  /// Receiver clock random-walk-frequency PSD S_g with c^2 folded in (m^2/s^3):
  /// S_g = c^2 2 pi^2 h-2.
  /// Default: low-quality TCXO, h-2 = 2e-20 -> 3.548e-2 m^2/s^3.
  double clock_sg =
      units::kSpeedOfLight * units::kSpeedOfLight * 2.0 * units::kPi * units::kPi * 2.0e-20;
  /// Initial 1-sigma per block (used by initial_covariance()).
  InitialSigmas initial_sigma{};
  /// Source of the pseudorange and pseudorange-rate 1-sigma when no absolute sigma is set
  /// (tightly coupled only; the loosely coupled fixes carry their own least-squares covariance).
  MeasurementSigma measurement_sigma = MeasurementSigma::kReceiver;
  /// Absolute pseudorange 1-sigma of R (m); 0 = take it from the observation (measurement_sigma).
  /// The variance scale below multiplies it too. Tightly coupled only.
  double pseudorange_sigma = 0.0;
  /// Absolute pseudorange-rate 1-sigma of R (m/s); 0 = from the observation. Tightly coupled only.
  double pseudorange_rate_sigma = 0.0;
  /// Multiplier on the receiver-reported pseudorange variance sigma^2 (-) (model-mismatch studies).
  double pseudorange_variance_scale = 1.0;
  /// Multiplier on the receiver-reported pseudorange-rate variance (-).
  double pseudorange_rate_variance_scale = 1.0;
  /// Multiplier on the whole continuous process-noise matrix Q (-).
  double process_noise_scale = 1.0;
  /// Innovation gate: probability of the chi-square(1) acceptance region per scalar measurement,
  /// in [0, 1). 0 disables gating (every measurement accepted). 0.999 -> |nu|/sqrt(S) <= 3.29.
  double gate_probability = 0.0;
  /// Process the pseudorange rates (tightly coupled) in addition to the pseudoranges.
  bool use_pseudorange_rate = true;
  /// Covariance propagation interval in IMU steps: 1 = every IMU step (most accurate); N > 1
  /// accumulates N steps (mean specific force and attitude) and propagates once over N dt.
  /// Pending steps are always flushed before a measurement update.
  int covariance_interval_steps = 1;
  /// Optional accelerometer / gyro scale-factor states (augmented filter only; off by default).
  ScaleFactorStates accel_scale_factor{};
  ScaleFactorStates gyro_scale_factor{};
  /// Optional accelerometer / gyro misalignment states (augmented filter only; off by default).
  MisalignmentStates accel_misalignment{};
  MisalignmentStates gyro_misalignment{};
  /// Optional per-satellite range-error states (augmented filter only; off by default).
  RangeErrorStates range_errors{};

  /// True if any optional state is on, i.e. only the augmented filter implements this model.
  bool has_augmented_states() const {
    return accel_scale_factor.estimated || gyro_scale_factor.estimated || accel_misalignment.estimated ||
           gyro_misalignment.estimated || range_errors.estimated;
  }

  /// nullopt if valid, else a message naming the field and its unit.
  std::optional<std::string> validate() const;

  bool operator==(const FilterConfig&) const = default;

  /// Diagonal P0 from initial_sigma (17x17; the loosely coupled filter takes the top-left 15x15).
  state::StateCov initial_covariance() const;
};

}  // namespace navmc::filter
