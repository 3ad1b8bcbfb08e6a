#pragma once
/// @file
/// Configuration of the GPS measurement simulator. Fields are SI (rad, m, s); the TOML keys
/// (gnss_config_toml.hpp) carry the human unit and are named in every validate() message.

#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/constellation.hpp"
#include "navmc/gnss/gps_error_sources.hpp"
#include "navmc/gnss/gps_time.hpp"
#include "navmc/gnss/receiver_clock.hpp"
#include "navmc/units.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace navmc {

enum class ConstellationKind { kGps24, kWalker, kYuma, kSem, kRinexNav };

struct ConstellationConfig {
  ConstellationKind kind = ConstellationKind::kGps24;  ///< key `constellation`
  std::string almanac_file;  ///< key `almanac_file` (yuma/sem); relative paths as given
  /// key `rinex_nav_file` (constellation = "rinex"): RINEX 3 GPS navigation file; per PRN the
  /// record with Toe closest to start_time + epoch_offset (within 4 h), harmonic terms dropped
  /// (gnss/rinex_nav.hpp constellation_from_rinex_nav()). Relative paths as given.
  std::string rinex_nav_file;
  WalkerParams walker;       ///< table `[gnss.walker]`

  bool operator==(const ConstellationConfig&) const = default;  ///< field-wise (scenario equality tests)
};

enum class TrackingNoiseModel {
  kConstant,   ///< sigma = code_sigma / rate_sigma
  kElevation,  ///< sigma = code_sigma sqrt((1 + 1/sin el)/2) (RTKLIB shape, = code_sigma at zenith)
  kCn0,        ///< DLL/FLL thermal jitter from the (jammed) C/N0
};

struct TrackingConfig {
  bool noise_enabled = true;                        ///< key `tracking_noise`
  TrackingNoiseModel model = TrackingNoiseModel::kCn0;  ///< key `tracking_noise_model`
  double code_sigma = 1.0;      ///< key `code_sigma_m` (m), constant/elevation models
  double rate_sigma = 0.05;     ///< key `rate_sigma_mps` (m/s), constant/elevation models
  double cn0_zenith_dbhz = 45.0;    ///< key `cn0_zenith_dbhz`, unjammed C/N0 at zenith
  double antenna_rolloff_db = 4.0;  ///< key `antenna_rolloff_db`, gain loss zenith -> horizon
  double dll_bandwidth_hz = 1.0;    ///< key `dll_bandwidth_hz`
  double dll_spacing_chips = 1.0;   ///< key `dll_spacing_chips`
  double dll_integration = 0.02;    ///< key `dll_integration_ms` (s)
  double fll_bandwidth_hz = 2.0;    ///< key `fll_bandwidth_hz`
  double fll_integration = 0.005;   ///< key `fll_integration_ms` (s)
  double loss_threshold_dbhz = 28.0;        ///< key `loss_threshold_dbhz`: lost below this
  double reacquisition_hysteresis_db = 3.0; ///< key `reacquisition_hysteresis_db`
  double reacquisition_delay = 2.0;         ///< key `reacquisition_delay_s` (s) above threshold+hyst.

  bool operator==(const TrackingConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// One point of the jammer-to-signal profile. J/S is referred to a zenith satellite; the J/S of a
/// satellite at elevation el is js - G(el) (its weaker signal). Linear between points; no jammer
/// before the first or after the last point.
struct JammingPoint {
  double t = 0.0;      ///< time since run start (s)
  double js_db = 0.0;  ///< J/S (dB)

  bool operator==(const JammingPoint&) const = default;  ///< field-wise (scenario equality tests)
};

struct JammingConfig {
  std::vector<JammingPoint> profile;  ///< keys `[gnss.jamming] time_s = [...]`, `js_db = [...]`
  double q_factor = 2.0;              ///< key `q_factor` (1 CW, 1.5 matched, 2 broadband)

  bool operator==(const JammingConfig&) const = default;  ///< field-wise (scenario equality tests)
};

enum class OutageKind { kFull, kPartial };
enum class SelectionRule { kHighest, kRandom, kList };

/// A scheduled outage, active for epochs with start <= t < start + duration.
/// Partial: the satellites kept are chosen once, at the first epoch of the outage, among those
/// tracked then; afterwards only those (still tracked) remain.
struct OutageConfig {
  double start = 0.0;     ///< key `start_s` (s since run start)
  double duration = 0.0;  ///< key `duration_s` (s)
  OutageKind kind = OutageKind::kFull;            ///< key `kind` = "full" | "partial"
  int keep = 0;                                   ///< key `keep`: satellites kept (partial)
  SelectionRule rule = SelectionRule::kHighest;   ///< key `rule` = "highest" | "random" | "list"
  std::vector<int> prns;                          ///< key `prns` (rule "list")

  bool operator==(const OutageConfig&) const = default;  ///< field-wise (scenario equality tests)
};

struct ClockConfig {
  OscillatorModel oscillator = oscillator_preset(OscillatorPreset::kTcxo);  ///< key `clock`, overrides `clock_h0`, `clock_h_minus2`
  double initial_bias = 0.0;         ///< key `clock_initial_bias_m` (m), mean of c*dt_rx(0)
  double initial_drift = 0.0;        ///< key `clock_initial_drift_mps` (m/s), mean of c*ddt_rx(0)
  double initial_bias_sigma = 0.0;   ///< key `clock_initial_bias_sigma_m` (m)
  double initial_drift_sigma = 0.0;  ///< key `clock_initial_drift_sigma_mps` (m/s)
  bool enabled = true;               ///< key `clock_noise`: false gives a deterministic clock

  bool operator==(const ClockConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// What the receiver reports as the pseudorange 1-sigma (the filter's R comes from it).
enum class ReportedSigma {
  kTracking,  ///< tracking (white) noise only: exact for a filter that models every other term
  /// UERE: tracking noise plus the stationary slant sigmas of every enabled correlated error at
  /// this satellite's elevation, sigma^2 = s_track^2 + sum over sources (F(el) sigma)^2
  /// (slant_gauss_markov()), as a receiver's error budget would weight them (the filter does not
  /// estimate those errors).
  kUere,
};

struct GnssConfig {
  ConstellationConfig constellation;
  GpsTime start_time{2082, 147456.0};  ///< keys `start_week`, `start_tow_s`: GPST at t = 0
  double epoch_offset = 0.0;           ///< key `epoch_offset_s` (s): added to every orbit time
  double rate_hz = 10.0;               ///< key `gps_rate_hz`
  double elevation_mask = 10.0 * units::kDeg;  ///< key `elevation_mask_deg` (rad)
  TrackingConfig tracking;
  /// Correlated pseudorange errors, indexed by GpsErrorSource; keys and defaults per source in
  /// kGpsErrorSources (gps_error_sources.hpp): `sat_clock`, `sat_clock_sigma_m`, `sat_clock_tau_s`;
  /// `iono`, `iono_zenith_sigma_m`, `iono_tau_s`; `tropo`, `tropo_zenith_sigma_m`, `tropo_tau_s`;
  /// `multipath`, `multipath_sigma_m`, `multipath_tau_s`.
  std::array<GaussMarkovConfig, kGpsErrorSourceCount> errors = default_gps_errors();
  ClockConfig clock;
  JammingConfig jamming;
  std::vector<OutageConfig> outages;  ///< `[[gnss.outage]]`
  double dropout_probability = 0.0;   ///< key `dropout_probability` per satellite per epoch
  ReportedSigma reported_sigma = ReportedSigma::kTracking;  ///< key `reported_sigma` = "tracking" | "uere"

  GaussMarkovConfig& error(GpsErrorSource s) { return errors[static_cast<std::size_t>(s)]; }
  const GaussMarkovConfig& error(GpsErrorSource s) const { return errors[static_cast<std::size_t>(s)]; }

  /// Checks every field; the message names the TOML key and its unit.
  std::optional<std::string> validate() const;
  /// Checks that need the trajectory length (s): outages and jamming inside [0, duration].
  std::optional<std::string> validate_for_duration(double duration) const;
  /// validate_for_duration() with the TOML key (relative to `[gnss]`, e.g. "outage[0].start_s").
  std::optional<ConfigIssue> check_for_duration(double duration) const;
  /// IMU samples per GPS epoch, or an error if imu_rate_hz / rate_hz is not a positive integer.
  std::optional<std::string> validate_for_imu_rate(double imu_rate_hz) const;
  /// validate_for_imu_rate() with the TOML key ("gps_rate_hz").
  std::optional<ConfigIssue> check_for_imu_rate(double imu_rate_hz) const;
  /// imu_rate_hz / rate_hz rounded (call validate_for_imu_rate first).
  int imu_samples_per_epoch(double imu_rate_hz) const;

  bool operator==(const GnssConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// Build the configured constellation (reads the almanac file for yuma/sem).
Constellation make_constellation(const GnssConfig& config);

const char* to_string(ConstellationKind kind);
const char* to_string(TrackingNoiseModel model);

}  // namespace navmc
