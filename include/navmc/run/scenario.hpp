#pragma once
/// @file
/// A scenario: everything one seeded run needs — truth trajectory, IMU and GPS error models, the
/// filter and what to record. Read from TOML by parse_scenario_*(); `default_scenario()` is the
/// built-in flight used when no file is given.

#include "navmc/config/toml_table.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/gnss/gnss_config.hpp"
#include "navmc/imu/imu_error_model.hpp"
#include "navmc/trajectory/segment_trajectory.hpp"
#include "navmc/trajectory/stationary_trajectory.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace navmc {


enum class Coupling { kTight, kLoose, kInsOnly };
enum class TrajectorySource { kSegments, kProfile, kStationary };
/// How the filter's initial estimate is obtained.
enum class InitMode {
  kTruthPlusP0,   ///< truth + an error drawn from P0 (Monte Carlo consistency from t = 0)
  kLeastSquares,  ///< position/clock and velocity/drift from the first least-squares GPS fix,
                  ///< attitude = truth + an error drawn from P0 (a coarse alignment)
};

const char* to_string(Coupling c);
const char* to_string(TrajectorySource s);
const char* to_string(InitMode m);

struct TrajectorySpec {
  TrajectorySource source = TrajectorySource::kSegments;  ///< key `trajectory.source`
  SegmentTrajectoryConfig segments;                         ///< keys of `[trajectory]` (segments)
  StationaryConfig stationary;                              ///< keys of `[trajectory]` (stationary)
  std::string profile_file;  ///< key `trajectory.profile_file`, resolved against the scenario dir

  bool operator==(const TrajectorySpec&) const = default;
};

/// Fixed initial estimation errors (`[filter.initial_error]`), estimate minus truth at t = 0.
/// A block that is not given is drawn from P0 as usual (the draw itself is unchanged, so giving
/// one block does not change the others). With `filter.init = "lsq"` the least-squares fix still
/// replaces position, velocity and clock.
struct InitialErrorSpec {
  std::optional<Eigen::Vector3d> position_ned;  ///< key `position_ned_m` (m, N/E/D at the truth)
  std::optional<Eigen::Vector3d> velocity_ned;  ///< key `velocity_ned_mps` (m/s, N/E/D)
  /// key `attitude_ned_deg` (stored in rad): the attitude error state psi resolved about N/E/D,
  /// C_hat_b_e = exp(-[psi x]) C_b_e (the recorded `att_*` convention, state_layout.hpp).
  std::optional<Eigen::Vector3d> attitude_ned;
  /// key `attitude_rpy_deg` (stored in rad): estimated roll, pitch, yaw minus the true ones
  /// (Euler z-y-x w.r.t. NED). Exclusive with attitude_ned.
  std::optional<Eigen::Vector3d> attitude_rpy;
  std::optional<Eigen::Vector3d> accel_bias;  ///< key `accel_bias_ug` (stored in m/s^2, body)
  std::optional<Eigen::Vector3d> gyro_bias;   ///< key `gyro_bias_dph` (stored in rad/s, body)
  std::optional<double> clock_bias;           ///< key `clock_bias_m` (m)
  std::optional<double> clock_drift;          ///< key `clock_drift_mps` (m/s)

  /// Whether any block is fixed.
  bool any() const {
    return position_ned || velocity_ned || attitude_ned || attitude_rpy || accel_bias || gyro_bias ||
           clock_bias || clock_drift;
  }
  bool operator==(const InitialErrorSpec&) const = default;
};

/// What a run stores per recorded epoch.
struct RecordOptions {
  int every_n_gps_epochs = 10;   ///< key `record.every_n_gps_epochs`: decimation (10 = 1 Hz at 10 Hz GPS)
  /// key `record.every_n_imu_steps` (>= 1; 0 = off): record every n-th IMU step instead of every
  /// n-th GPS epoch (1 = the IMU rate), for short runs. Exclusive with `every_n_gps_epochs` in a
  /// file; when set, `every_n_gps_epochs` is ignored. Between GPS epochs the truth receiver clock
  /// is the last epoch's propagated deterministically (montecarlo/SCHEMA.md, "IMU-rate records").
  int every_n_imu_steps = 0;
  bool full_covariance = false;  ///< key `record.full_covariance`: keep the whole P per record
  /// key `record.large_error_position_m`: a run whose true position error exceeds this at some
  /// GPS epoch is flagged `large_error` (m). A large error is a result, not a failure: the run
  /// continues and stays in every statistic unless the campaign excludes such runs explicitly
  /// (`[output] exclude_large_error_runs`). Only a numerical failure (non-finite state or P, P
  /// not positive semi-definite) ends a run early, as "diverged".
  double large_error_position = 1.0e4;

  bool operator==(const RecordOptions&) const = default;
};

/// A scenario's `[filter]` table as written, and the directory its relative paths resolve
/// against: what rederive_filter() re-reads.
struct FilterKeys {
  TomlTable table;
  std::string base_dir;
};

struct Scenario {
  std::string name = "default";   ///< key `name`
  std::string description;        ///< key `description`
  std::uint64_t seed = 1;         ///< key `seed`: campaign seed (run index is separate)
  TrajectorySpec trajectory;
  double imu_rate_hz = 100.0;     ///< key `imu.rate_hz`
  std::string imu_grade = "tactical";  ///< key `imu.grade` or file name from `imu.grade_file`
  ImuErrorModel imu;                   ///< truth IMU error model
  GnssConfig gnss;                     ///< `[gnss]`, see gnss_config_toml.hpp
  Coupling coupling = Coupling::kTight;  ///< key `filter.coupling` = "tight" | "loose" | "ins-only"
  InitMode init = InitMode::kTruthPlusP0;  ///< key `filter.init` = "truth" | "lsq"
  /// key `filter.imu_grade`: built-in grade name or grade file (`*.toml`, resolved path) the
  /// filter assumes ("" = the truth's)
  std::string filter_imu_grade;
  filter::FilterConfig filter;   ///< derived by derive_filter_config(), then `[filter]` overrides
  InitialErrorSpec initial_error;  ///< `[filter.initial_error]`
  RecordOptions record;
  /// Advice about the configuration that is not an error (e.g. a filter bias P0 near zero), one
  /// line each; the CLI prints them to stderr, the library never prints.
  std::vector<std::string> warnings;
  /// The file and key lines it was parsed from (empty for a scenario built in code), so that
  /// checks after parsing (outage past the end of a profile) name the key's line.
  ConfigSource source;
  /// The `[filter]` table it was parsed from (null without one, or for a scenario built in code),
  /// so that a campaign factor changing the truth IMU keeps every key set there
  /// (rederive_filter()). Shared by copies; not compared by ==.
  std::shared_ptr<const FilterKeys> filter_keys;

  /// Checks everything that can be checked without building the trajectory.
  std::optional<std::string> validate() const;

  /// Equality of every model and setting; `source` (where it was read from) and `warnings`
  /// (derived from the rest) are not compared.
  bool operator==(const Scenario& o) const;
};

/// The filter configuration that matches the truth models: IMU noise PSDs and bias processes from
/// `filter_imu` (normally the truth IMU model), clock PSDs from the GPS receiver clock, P0 bias and
/// clock sigmas from the truth's initial distributions; position, velocity and attitude P0 from
/// `base.initial_sigma`; scales, gate and propagation interval from `base`.
filter::FilterConfig derive_filter_config(const ImuErrorModel& filter_imu, const GnssConfig& gnss,
                                          const filter::FilterConfig& base);

/// Re-derive s.filter (and s.filter_imu_grade, s.coupling, s.init, s.initial_error) after s.imu
/// changed, as if the scenario had been parsed with that truth IMU: every key of its `[filter]`
/// table (s.filter_keys) wins, every other model is the matched one derive_filter_config() gives
/// for the filter's IMU (`[filter] imu_grade`, else the new truth), scale-factor P0 included.
/// Without a table: derive_filter_config(filter_imu_model(s), s.gnss, s.filter). Not for
/// concurrent use on copies of one parsed scenario (the table records which keys were read).
/// @throws ConfigError naming the file, line and key (e.g. scale-factor states on a truth IMU
/// without a scale-factor error and no `*_scale_factor_sigma_ppm` key)
void rederive_filter(Scenario& s);

/// Built-in scenario: `montecarlo/scenarios/builtin.toml`, embedded in the library at build time
/// (the single source of the built-in defaults): a 6-minute generated flight (straight, turns,
/// climb, descent, acceleration) with the tactical IMU, nominal 24-satellite GPS at 10 Hz and a
/// 30 s full outage at 300 s, tightly coupled filter with the truth's noise models. Its
/// `filter_keys` is null: its `[filter]` keys are defaults, not a user's, so rederive_filter()
/// (campaign factor `imu_grade`) derives every model anew, keeping P0 position/velocity/attitude.
Scenario default_scenario();

/// The IMU model the filter assumes: the truth's, or the built-in grade / grade file named by
/// `filter_imu_grade`. @throws std::invalid_argument (unknown grade) or ConfigError (bad file)
ImuErrorModel filter_imu_model(const Scenario& s);

/// Advice about the effective configuration (Scenario::warnings): a filter bias P0 below
/// kNearZeroAccelBiasP0 / kNearZeroGyroBiasP0 in an aided filter. Recompute after changing the
/// scenario (campaign factors do).
std::vector<std::string> scenario_warnings(const Scenario& s);

/// The embedded text of `montecarlo/scenarios/builtin.toml`.
const char* builtin_scenario_text();

/// Filter bias P0 below these counts as "near zero" for the warning in Scenario::warnings: a
/// truth grade without a run-to-run bias distribution gives the derivation's floor, and a filter
/// that then cannot learn a bias (e.g. a fixed one) is a configuration mistake more often than not.
inline constexpr double kNearZeroAccelBiasP0 = 0.01 * units::kMicroG;      ///< (m/s^2)
inline constexpr double kNearZeroGyroBiasP0 = 1.0e-5 * units::kDegPerHour;  ///< (rad/s)

/// Parse a scenario file. Relative paths inside it (profile, almanac, grade file) are resolved
/// against the file's directory. @throws ConfigError naming the file, line and key
Scenario parse_scenario_file(const std::string& path);
/// Parse scenario text; `base_dir` resolves relative paths. @throws ConfigError
Scenario parse_scenario_string(const std::string& text, const std::string& name,
                               const std::string& base_dir);
/// Parse from an already opened table (used by campaign files). @throws ConfigError
Scenario parse_scenario_table(const TomlTable& table, const std::string& base_dir);

}  // namespace navmc
