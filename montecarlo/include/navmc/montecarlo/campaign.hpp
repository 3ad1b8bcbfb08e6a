#pragma once
/// @file
/// A Monte Carlo campaign: a base scenario, a grid of factors whose Cartesian product (minus
/// excluded combinations) gives the cells, and N seeded runs per cell.
///
/// Campaign file (TOML; every key is listed in montecarlo/campaigns/README.md):
///
///   name = "grade-outage-sweep"      # required
///   description = "..."              # optional
///   seed = 1                         # campaign seed (>= 0), overrides the scenario's
///   runs = 200                       # runs per cell (>= 1)
///   store = "full"                   # "full" (per-run histories) | "summary" (statistics only)
///   scenario_file = "base.toml"      # either this (resolved against this file's directory) ...
///   [scenario]                       # ... or a scenario table exactly as parse_scenario_table reads
///   [grid]                           # factors: a scalar (one level) or a non-empty array
///   imu_grade = ["tactical", "industrial-mems"]
///   outage_s = [0, 4, 30]
///   [[exclude]]                      # cells matching every key of one table are dropped
///   coupling = "loose"
///   [output]                         # record decimation, covariance, compression
///
/// Common random numbers: every cell uses the campaign seed and run indices 0..runs-1, so run i
/// of every cell draws the same random streams for the same noise sources.

#include "navmc/montecarlo/input_files.hpp"
#include "navmc/run/scenario.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace navmc::mc {

/// Largest number of runs per cell. Run indices address the random streams with 32 bits, and
/// the results file keeps every per-run dataset's chunk count far below HDF5's 2^32 limit
/// (one run per history chunk); 1e8 runs of one cell are more than any campaign needs.
inline constexpr std::uint32_t kMaxRunsPerCell = 100'000'000;

enum class StoreMode { kFull, kSummary };
const char* to_string(StoreMode m);

/// Factors, in the order they are applied to the base scenario (apply_cell_factors()).
enum class FactorId : int {
  kTrajectory = 0,   ///< `trajectory`: "base" | "default" | path of a profile CSV
  kImuGrade,         ///< `imu_grade`: built-in grade name or grade file (*.toml)
  kGpsRate,          ///< `gps_rate_hz` (Hz)
  kOutageStart,      ///< `outage_start_s` (s since run start)
  kOutageLength,     ///< `outage_s` (s), 0 = no outage
  kOutageKind,       ///< `outage_kind`: "full" | "partial-K" | "jamming"
  kJammingPeak,      ///< `jamming_peak_js_db` (dB)
  kJammingRamp,      ///< `jamming_ramp_s` (s)
  kCoupling,         ///< `coupling`: "tight" | "loose" | "ins-only"
  kRScale,           ///< `r_scale` (-): filter pseudorange and rate variance multiplier
  kQScale,           ///< `q_scale` (-): filter process-noise multiplier
  kFilterStates,     ///< `filter_states`: "none" | state blocks joined by '+' (augmented filter)
  kCount
};

/// TOML key of a factor (e.g. "outage_s").
const char* factor_key(FactorId id);
/// True for factors whose levels are numbers (the others are strings).
bool factor_is_numeric(FactorId id);

/// One level of a factor. Numeric factors use `number`; `text` is always set (for names).
struct FactorLevel {
  std::string text;
  double number = 0.0;
  bool operator==(const FactorLevel& o) const { return text == o.text && number == o.number; }
};

/// A factor of the grid and its levels in file order.
struct Factor {
  FactorId id = FactorId::kTrajectory;
  std::vector<FactorLevel> levels;
  bool varies() const { return levels.size() > 1; }
};

/// Record and storage settings (`[output]`).
struct OutputOptions {
  /// `every_n_gps_epochs`: record decimation in GPS epochs (overrides the scenario's).
  std::optional<int> every_n_gps_epochs;
  /// `record_interval_s` (s): record decimation in seconds, converted per cell with its GPS
  /// rate (must be a whole number of GPS epochs); excludes every_n_gps_epochs.
  std::optional<double> record_interval;
  std::optional<bool> full_covariance;  ///< `full_covariance`: store P per record (store = full)
  int compression_level = 1;            ///< `compression_level`: deflate 0 (off) .. 9
  bool innovations = true;              ///< `innovations`: store per-satellite innovations
  /// `trajectory_runs`: store truth and estimate histories (`truth_states`, `estimate_states`)
  /// of the first K runs of every cell, for "estimated vs true" figures; 0 disables.
  int trajectory_runs = 1;
  /// `exclude_large_error_runs`: leave runs flagged large-error (position error above the
  /// scenario's record.large_error_position_m) out of the statistics. Off by default: a large
  /// error is a result, and dropping it biases every RMS towards the survivors. When on, the file
  /// records it and the report counts the excluded runs beside each statistic.
  bool exclude_large_error_runs = false;
  /// `lincov`: store each cell's LinCov prediction (lincov/lincov.hpp) in `cells/cell_NNNN/lincov`
  /// when the file is created; `navmc analyze` then compares the ensemble RMS with it.
  bool lincov = false;

  /// Message naming the `[output]` key that is out of range, if any.
  std::optional<std::string> validate() const;
};

/// One cell: its factor levels and the scenario they produce.
struct Cell {
  int index = 0;                   ///< position in the expanded grid (after exclusions)
  std::string name;                ///< "key=value, key=value" of the varying factors ("base" if none)
  std::vector<int> level;          ///< level index per Campaign::factors entry
  Scenario scenario;               ///< base scenario with the factors applied
};

struct Campaign {
  std::string name;
  std::string description;
  std::string file_path;      ///< as given (the `name` argument when parsed from a string)
  std::string text;           ///< full campaign file text
  std::string scenario_text;  ///< text of `scenario_file` ("" when [scenario] is inline)
  std::string scenario_file;  ///< resolved path of `scenario_file` ("" when [scenario] is inline)
  /// Every file the campaign reads with its SHA-256 (campaign_input_paths()), filled by
  /// parse_campaign_file(); empty when parsed from stored text (parse_campaign_string()).
  std::vector<InputFile> input_files;
  std::string base_dir;       ///< directory relative paths are resolved against
  std::uint64_t seed = 1;
  std::uint32_t runs = 1;
  StoreMode store = StoreMode::kFull;
  Scenario base;
  std::vector<Factor> factors;  ///< factors given in [grid], in application order
  OutputOptions output;
  std::vector<Cell> cells;      ///< expanded grid in row-major order over `factors`

  /// Factors with more than one level (these name the cells).
  std::vector<const Factor*> varying_factors() const;
};

/// Parse and expand a campaign file and digest every input file it reads (input_files).
/// @throws ConfigError naming the file, line and key (or path)
Campaign parse_campaign_file(const std::string& path);
/// Parse and expand campaign text; `name` stands for the file in messages, `base_dir` resolves
/// relative paths. `scenario_text`, when given, is the text of the `scenario_file` the campaign
/// names, used instead of reading that file (re-evaluating a results file, which stores both
/// texts). @throws ConfigError
Campaign parse_campaign_string(const std::string& text, const std::string& name,
                               const std::string& base_dir,
                               const std::optional<std::string>& scenario_text = std::nullopt);

// ---- Factor application: one small function per factor (documented in campaigns/README.md). ----

/// `trajectory`: "base" keeps the base scenario's; "default" uses the built-in 6-minute flight
/// (default_flight()); anything else is a Groves-format profile CSV (resolved against `base_dir`).
/// @throws ConfigError if the profile file does not exist
void apply_trajectory(Scenario& s, const std::string& value, const std::string& base_dir);
/// `imu_grade`: sets the truth IMU model and re-derives the filter (rederive_filter()): every key
/// the base scenario's `[filter]` table sets wins (`filter.imu_grade`: a deliberate mismatch),
/// every other model is matched to this grade. Applied before the factors that change the filter
/// (r_scale, q_scale, filter_states), whose changes it would otherwise undo.
void apply_imu_grade(Scenario& s, const std::string& grade, const std::string& base_dir);
/// `gps_rate_hz`: GPS measurement rate (Hz); imu_rate / gps_rate must be an integer.
void apply_gps_rate(Scenario& s, double rate_hz);

/// The outage window built from the outage factors.
struct OutageSpec {
  double start = 0.0;            ///< (s)
  double length = 0.0;           ///< (s); 0 = no outage
  std::string kind = "full";     ///< "full" | "partial-K" | "jamming"
  double jamming_peak_db = 50.0; ///< J/S at the plateau (dB)
  double jamming_ramp = 10.0;    ///< ramp duration before and after the plateau (s)
};
/// Outage factors: replaces the scenario's outages and jamming profile by one event.
///  - length 0: no outage and no jammer;
///  - "full": every satellite removed for start <= t < start + length;
///  - "partial-K": only the K highest-elevation satellites (chosen at the outage start) kept;
///  - "jamming": a broadband jammer (q_factor 2) with J/S (zenith-referred) rising linearly from
///    0 dB at start - ramp to `jamming_peak_db` at start, constant until start + length, and
///    falling linearly to 0 dB at start + length + ramp. At the default 50 dB peak every
///    satellite's C/N0 is far below the 28 dB-Hz loss threshold on the plateau; tracking is lost
///    a little before `start` (during the ramp, low satellites first) and regained during the
///    down-ramp plus the receiver's reacquisition delay, so the denial is somewhat longer than
///    `length` and the ramps add C/N0-dependent noise.
/// @throws ConfigError if the kind is unknown
void apply_outage(Scenario& s, const OutageSpec& spec);
/// `coupling`: "tight" | "loose" | "ins-only".
void apply_coupling(Scenario& s, const std::string& coupling);
/// `r_scale`: multiplies the filter's pseudorange and pseudorange-rate variance scales (-).
void apply_r_scale(Scenario& s, double scale);
/// `q_scale`: multiplies the filter's process-noise scale (-).
void apply_q_scale(Scenario& s, double scale);
/// `filter_states`: the optional state blocks of the augmented filter, "none" (the 17-state
/// filter) or names of `[filter] states` joined by '+' (e.g. "range_errors+scale_factors"). Each
/// block gets the model `[filter] states` gives it without further keys: scale factors random
/// constant with P0 from the filter IMU's per-run scale-factor distribution, range errors the
/// scenario's [gnss] sources with R the tracking noise. The base scenario must set no optional
/// states itself (checked when the campaign is read).
/// @throws ConfigError for an unknown block name, a block with nothing to model, or optional
/// states without tight coupling
void apply_filter_states(Scenario& s, const std::string& states);
/// The blocks a `filter_states` level names. @throws ConfigError for an unknown or repeated name
struct FilterStateBlocks {
  bool accel_scale_factor = false;
  bool gyro_scale_factor = false;
  bool accel_misalignment = false;
  bool gyro_misalignment = false;
  bool range_errors = false;
};
FilterStateBlocks parse_filter_states(const std::string& states);

/// Apply the factor levels `level` (one per campaign.factors entry) and the output options to
/// the base scenario, in FactorId order. @throws ConfigError naming the factor key
Scenario apply_cell_factors(const Campaign& campaign, const std::vector<int>& level);

}  // namespace navmc::mc
