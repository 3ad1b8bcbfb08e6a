#pragma once
/// @file
/// The campaign results file's schema (montecarlo/SCHEMA.md), shared by the writer
/// (montecarlo/src/results_*.cpp) and every reader (analysis/src/campaign_file.cpp): the format
/// name and version, the name, type and first version of every attribute and dataset, the
/// vocabulary stored in the file, and the checks a reader applies (typed attribute reads that
/// name what is missing, dataset shape and type validation). A change of the layout is made here,
/// in the writer and in SCHEMA.md together, and moves kFormatMinor (added objects) or
/// kFormatMajor (anything a reader of the old layout would misread).

#include "navmc/montecarlo/h5.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace navmc::mc::schema {

inline constexpr const char* kFormatName = "navmc-campaign";
inline constexpr int kFormatMajor = 1;
/// 1.1: showcase truth/estimate, GPS-epoch whiteness, matched_model;
/// 1.2: per-run GPS-denial window (run_denial_start_s/end_s), eff_denial_kind;
/// 1.3: large-error runs stay ok and in the statistics (run_large_error, run_large_error_time_s,
///      eff_large_error_position_m, statistics_exclude_large_errors); input_files, input_digests.
inline constexpr int kFormatMinor = 3;
inline constexpr std::size_t kReasonBytes = 128;  ///< fixed length of run_reason strings

/// A file that does not follow the schema; the message names the file, the object and what is
/// wrong (missing, wrong type, expected vs found shape).
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- group names ----
inline constexpr const char* kCellsGroup = "cells";
inline constexpr const char* kStatsGroup = "stats";
/// "cell_0007": the group of cell `index` below kCellsGroup.
std::string cell_group_name(int index);

// ---- attributes ----
enum class AttrType { kString, kStrings, kF64, kF64s, kI64, kI64s, kU64 };
struct AttrDef {
  const char* name;
  AttrType type;
  int since_minor;  ///< first minor version of format 1 that writes it (0: every file)
};

/// Attributes of the root group.
namespace root {
inline constexpr AttrDef kFormat{"format", AttrType::kString, 0};
inline constexpr AttrDef kFormatVersion{"format_version", AttrType::kI64s, 0};
inline constexpr AttrDef kNavmcVersion{"navmc_version", AttrType::kString, 0};
inline constexpr AttrDef kGitRevision{"git_revision", AttrType::kString, 0};
inline constexpr AttrDef kHdf5Version{"hdf5_version", AttrType::kString, 0};
inline constexpr AttrDef kCampaignName{"campaign_name", AttrType::kString, 0};
inline constexpr AttrDef kCampaignDescription{"campaign_description", AttrType::kString, 0};
inline constexpr AttrDef kCampaignFile{"campaign_file", AttrType::kString, 0};
inline constexpr AttrDef kCampaignText{"campaign_text", AttrType::kString, 0};
inline constexpr AttrDef kScenarioText{"scenario_text", AttrType::kString, 0};
/// Files the campaign read (scenario, grade, profile, almanac, RINEX nav) and their SHA-256.
inline constexpr AttrDef kInputFiles{"input_files", AttrType::kStrings, 3};
inline constexpr AttrDef kInputDigests{"input_digests", AttrType::kStrings, 3};
inline constexpr AttrDef kCampaignSeed{"campaign_seed", AttrType::kU64, 0};
inline constexpr AttrDef kRunsPerCell{"runs_per_cell", AttrType::kI64, 0};
inline constexpr AttrDef kNCells{"n_cells", AttrType::kI64, 0};
inline constexpr AttrDef kStore{"store", AttrType::kString, 0};
inline constexpr AttrDef kGridFactors{"grid_factors", AttrType::kStrings, 0};
inline constexpr AttrDef kVaryingFactors{"varying_factors", AttrType::kStrings, 0};
inline constexpr AttrDef kRng{"rng", AttrType::kString, 0};
inline constexpr AttrDef kRngAddressing{"rng_addressing", AttrType::kString, 0};
inline constexpr AttrDef kStateNames{"state_names", AttrType::kStrings, 0};
inline constexpr AttrDef kStateUnits{"state_units", AttrType::kStrings, 0};
inline constexpr AttrDef kStateFrame{"state_frame", AttrType::kString, 0};
inline constexpr AttrDef kErrorDefinition{"error_definition", AttrType::kString, 0};
inline constexpr AttrDef kNedNames{"ned_names", AttrType::kStrings, 0};
inline constexpr AttrDef kNedUnits{"ned_units", AttrType::kStrings, 0};
inline constexpr AttrDef kNeesBlocks{"nees_blocks", AttrType::kStrings, 0};
inline constexpr AttrDef kNeesBlockDof{"nees_block_dof", AttrType::kI64s, 0};
inline constexpr AttrDef kNeesConvention{"nees_convention", AttrType::kString, 0};
inline constexpr AttrDef kInnovationKinds{"innovation_kinds", AttrType::kStrings, 0};
inline constexpr AttrDef kEventBits{"event_bits", AttrType::kStrings, 0};
inline constexpr AttrDef kStatisticsRuns{"statistics_runs", AttrType::kString, 0};
inline constexpr AttrDef kState{"state", AttrType::kString, 0};
inline constexpr AttrDef kRunsCompleted{"runs_completed", AttrType::kI64, 0};
inline constexpr AttrDef kStartTime{"start_time", AttrType::kString, 0};
inline constexpr AttrDef kEndTime{"end_time", AttrType::kString, 0};
inline constexpr AttrDef kHost{"host", AttrType::kString, 0};
inline constexpr AttrDef kThreads{"threads", AttrType::kI64, 0};
inline constexpr AttrDef kSessions{"sessions", AttrType::kI64, 0};
// Build identity (results are bitwise reproducible only for the same build; SCHEMA.md).
inline constexpr AttrDef kBuildCompiler{"build_compiler", AttrType::kString, 3};
inline constexpr AttrDef kBuildFlags{"build_flags", AttrType::kString, 3};
inline constexpr AttrDef kBuildIsa{"build_isa", AttrType::kString, 3};
inline constexpr AttrDef kBuildNative{"build_native", AttrType::kI64, 3};
/// Empty for a file from one build; otherwise the one-line identity of every build combined.
inline constexpr AttrDef kMixedBuilds{"mixed_builds", AttrType::kStrings, 3};
// The runs this file owns: (cell c, run r) with ((c R + r) / shard_block_runs) % shard_count
// == shard_index - 1 (1-based shard_index; 1 of 1 = every run).
inline constexpr AttrDef kShardIndex{"shard_index", AttrType::kI64, 3};
inline constexpr AttrDef kShardCount{"shard_count", AttrType::kI64, 3};
inline constexpr AttrDef kShardBlockRuns{"shard_block_runs", AttrType::kI64, 3};
}  // namespace root
/// Every root attribute, in the order above.
const std::vector<AttrDef>& root_attrs();
/// The root attributes that identify the build (compared by merge and --resume).
const std::vector<AttrDef>& build_identity_attrs();
/// Root attributes that describe one file or session rather than the campaign: timing and host,
/// state, the runs it owns, the campaign path as typed. Merge compares every other root
/// attribute between its inputs (campaign text, seed, input digests, ... whatever the format
/// adds), and the build identity under its own rule.
bool is_per_file_root_attr(std::string_view name);

/// Attributes of a cell group (besides one per varying factor, named by the factor's key).
namespace cell {
inline constexpr AttrDef kIndex{"index", AttrType::kI64, 0};
inline constexpr AttrDef kName{"name", AttrType::kString, 0};
inline constexpr AttrDef kFactors{"factors", AttrType::kStrings, 0};
inline constexpr AttrDef kRuns{"runs", AttrType::kI64, 0};
inline constexpr AttrDef kNStates{"n_states", AttrType::kI64, 0};
inline constexpr AttrDef kCoupling{"eff_coupling", AttrType::kString, 0};
inline constexpr AttrDef kImuGrade{"eff_imu_grade", AttrType::kString, 0};
inline constexpr AttrDef kFilterImuGrade{"eff_filter_imu_grade", AttrType::kString, 0};
inline constexpr AttrDef kTrajectory{"eff_trajectory", AttrType::kString, 0};
inline constexpr AttrDef kImuRateHz{"eff_imu_rate_hz", AttrType::kF64, 0};
inline constexpr AttrDef kGpsRateHz{"eff_gps_rate_hz", AttrType::kF64, 0};
inline constexpr AttrDef kEveryNGpsEpochs{"eff_every_n_gps_epochs", AttrType::kI64, 0};
inline constexpr AttrDef kRecordIntervalS{"eff_record_interval_s", AttrType::kF64, 0};
/// Written only by cells recorded at IMU steps (`record.every_n_imu_steps`), hence not in
/// cell_attrs(): its absence means GPS-epoch records.
inline constexpr AttrDef kEveryNImuSteps{"eff_every_n_imu_steps", AttrType::kI64, 3};
inline constexpr AttrDef kFullCovariance{"eff_full_covariance", AttrType::kI64, 0};
inline constexpr AttrDef kRScale{"eff_r_scale", AttrType::kF64, 0};
inline constexpr AttrDef kQScale{"eff_q_scale", AttrType::kF64, 0};
inline constexpr AttrDef kOutageStartS{"eff_outage_start_s", AttrType::kF64s, 0};
inline constexpr AttrDef kOutageLengthS{"eff_outage_length_s", AttrType::kF64s, 0};
inline constexpr AttrDef kOutageKind{"eff_outage_kind", AttrType::kStrings, 0};
inline constexpr AttrDef kJammingTimeS{"eff_jamming_time_s", AttrType::kF64s, 0};
inline constexpr AttrDef kJammingJsDb{"eff_jamming_js_db", AttrType::kF64s, 0};
inline constexpr AttrDef kMatchedModel{"matched_model", AttrType::kI64, 1};
inline constexpr AttrDef kMatchedModelReason{"matched_model_reason", AttrType::kString, 1};
inline constexpr AttrDef kDenialKind{"eff_denial_kind", AttrType::kString, 2};
inline constexpr AttrDef kLargeErrorPositionM{"eff_large_error_position_m", AttrType::kF64, 3};
inline constexpr AttrDef kExcludeLargeErrors{"statistics_exclude_large_errors", AttrType::kI64, 3};
/// `[filter.initial_error]` in key units, 20 values in kInitialErrorComponents order; NaN = drawn
/// from P0 (every value NaN: nothing fixed).
inline constexpr AttrDef kInitialError{"eff_initial_error", AttrType::kF64s, 3};
/// The cell's state vocabulary (its filter's Layout, navmc/filter/layout.hpp): the states of
/// the filter that produced the cell, first `n_states` columns of the [.., 17] datasets. The root
/// attributes of the same names keep the base 17-state vocabulary for 1.0-1.2 readers.
inline constexpr AttrDef kCellStateNames{"state_names", AttrType::kStrings, 3};
inline constexpr AttrDef kCellStateUnits{"state_units", AttrType::kStrings, 3};
inline constexpr AttrDef kCellNeesBlocks{"nees_blocks", AttrType::kStrings, 3};
inline constexpr AttrDef kCellNeesBlockDof{"nees_block_dof", AttrType::kI64s, 3};
}  // namespace cell
/// Components of `eff_initial_error` (key and component, in the key's unit).
inline constexpr std::array<const char*, 20> kInitialErrorComponents = {
    "position_ned_m.n", "position_ned_m.e", "position_ned_m.d", "velocity_ned_mps.n", "velocity_ned_mps.e",
    "velocity_ned_mps.d", "attitude_ned_deg.n", "attitude_ned_deg.e", "attitude_ned_deg.d", "attitude_rpy_deg.roll",
    "attitude_rpy_deg.pitch", "attitude_rpy_deg.yaw", "accel_bias_ug.x", "accel_bias_ug.y", "accel_bias_ug.z",
    "gyro_bias_dph.x", "gyro_bias_dph.y", "gyro_bias_dph.z", "clock_bias_m", "clock_drift_mps"};
/// Every cell attribute, in the order above.
const std::vector<AttrDef>& cell_attrs();

/// Attributes of datasets.
namespace dsattr {
inline constexpr const char* kUnits = "units";
inline constexpr const char* kDescription = "description";
inline constexpr const char* kFrame = "frame";
inline constexpr const char* kComponents = "components";
inline constexpr const char* kComponentUnits = "component_units";
inline constexpr const char* kColumns = "columns";
inline constexpr const char* kBlocks = "blocks";
inline constexpr const char* kKinds = "kinds";
inline constexpr const char* kLagsGpsEpochs = "lags_gps_epochs";
inline constexpr const char* kRuns = "runs";
}  // namespace dsattr

/// `eff_denial_kind`: the kinds of scheduled GPS denial of a cell, in schedule order joined by
/// '+' ("full", "partial-3", "jamming", "full+jamming"), or "none". `outage_kinds` are the
/// `eff_outage_kind` entries; `jamming`: the jammer's J/S profile rises above 0 dB somewhere.
std::string denial_kind(const std::vector<std::string>& outage_kinds, bool jamming);
inline constexpr const char* kNoDenial = "none";
inline constexpr const char* kJammingDenial = "jamming";

// ---- datasets of a cell ----
/// Axes: R runs, E epochs (extendible), K showcase runs, W the dataset's width; kinds = 3
/// innovation kinds, lags = 10 GPS-epoch lags.
enum class Shape {
  kRun,          ///< [R]
  kRunEpoch,     ///< [R, E]
  kRunEpochW,    ///< [R, E, W]
  kRunEpochCov,  ///< [R, E, W, W]
  kEpoch,        ///< [E]
  kEpochW,       ///< [E, W]
  kInnovations,  ///< [M] rows (extendible)
  kSlots,        ///< [2, E, W]
  kSlotIndex,    ///< [2]
  kRunKind,      ///< [R, kinds]
  kRunKindLag,   ///< [R, kinds, lags]
  kShowcase,     ///< [K, E, W]
};
enum class Fill { kNaN, kZero, kMinus1 };
enum class Element { kF64, kI64, kI32, kI16, kI8, kU8, kU32, kReason, kInnovation };
/// When a dataset is in a cell (besides since_minor).
enum class Presence {
  kAlways,
  kFullStore,       ///< store = "full"
  kFullCovariance,  ///< store = "full" and eff_full_covariance = 1
  kInnovations,     ///< store = "full" and [output] innovations (not recorded in the file: optional)
  kShowcase,        ///< [output] trajectory_runs > 0 (optional)
};
/// Widths that follow the cell's recorded layout (CellExtent::states, ::blocks): DatasetDef::width
/// of the state datasets (error, sigma, covariance, stats/error_*), the block-NEES datasets, and
/// the accumulator (mc::AccLayout of those).
inline constexpr int kStatesWidth = -1;
inline constexpr int kBlocksWidth = -2;
inline constexpr int kAccumulatorWidth = -3;
struct DatasetDef {
  const char* name;  ///< path below the cell group ("stats/..." in the statistics group)
  Shape shape;
  int width;         ///< W of kRunEpochW, kRunEpochCov, kEpochW, kSlots, kShowcase (or k*Width above)
  Element element;
  Fill fill;
  const char* units;  ///< "" without a `units` attribute
  const char* description;
  Presence presence;
  int since_minor;
};

/// Dataset names (paths below the cell group).
namespace ds {
inline constexpr const char* kRunDone = "run_done";
inline constexpr const char* kRunStatus = "run_status";
inline constexpr const char* kRunReason = "run_reason";
inline constexpr const char* kRunIndex = "run_index";
inline constexpr const char* kRunNStates = "run_n_states";
inline constexpr const char* kRunWallTimeS = "run_wall_time_s";
inline constexpr const char* kRunNEpochs = "run_n_epochs";
inline constexpr const char* kRunGpsEpochs = "run_gps_epochs";
inline constexpr const char* kRunUpdates = "run_updates";
inline constexpr const char* kRunMeasurements = "run_measurements";
inline constexpr const char* kRunRejected = "run_rejected";
inline constexpr const char* kRunMinSatellites = "run_min_satellites";
inline constexpr const char* kRunMaxSatellites = "run_max_satellites";
inline constexpr const char* kRunMeanSatellites = "run_mean_satellites";
inline constexpr const char* kRunFinalTimeS = "run_final_time_s";
inline constexpr const char* kRunFinalHorizontalErrorM = "run_final_horizontal_error_m";
inline constexpr const char* kRunMaxHorizontalErrorM = "run_max_horizontal_error_m";
inline constexpr const char* kRunRmsHorizontalErrorM = "run_rms_horizontal_error_m";
inline constexpr const char* kRunFinalNees = "run_final_nees";
inline constexpr const char* kRunDenialStartS = "run_denial_start_s";
inline constexpr const char* kRunDenialEndS = "run_denial_end_s";
inline constexpr const char* kRunLargeError = "run_large_error";
inline constexpr const char* kRunLargeErrorTimeS = "run_large_error_time_s";
inline constexpr const char* kRunInnovationStart = "run_innovation_start";
inline constexpr const char* kRunInnovationCount = "run_innovation_count";
inline constexpr const char* kRunWhitenessLagSum = "run_whiteness_lag_sum";
inline constexpr const char* kRunWhitenessLagCount = "run_whiteness_lag_count";
inline constexpr const char* kRunWhitenessSqSum = "run_whiteness_sq_sum";
inline constexpr const char* kRunWhitenessSqCount = "run_whiteness_sq_count";
inline constexpr const char* kTime = "time";
inline constexpr const char* kError = "error";
inline constexpr const char* kSigma = "sigma";
inline constexpr const char* kCovariance = "covariance";
inline constexpr const char* kNees = "nees";
inline constexpr const char* kNeesBlock = "nees_block";
inline constexpr const char* kNis = "nis";
inline constexpr const char* kNisDof = "nis_dof";
inline constexpr const char* kNSatellites = "n_satellites";
inline constexpr const char* kNRejected = "n_rejected";
inline constexpr const char* kEvents = "events";
inline constexpr const char* kPosErrorNed = "pos_error_ned";
inline constexpr const char* kVelErrorNed = "vel_error_ned";
inline constexpr const char* kAttErrorRpyDeg = "att_error_rpy_deg";
inline constexpr const char* kAttErrorNedDeg = "att_error_ned_deg";
inline constexpr const char* kInnovationOffset = "innovation_offset";
inline constexpr const char* kInnovationCount = "innovation_count";
inline constexpr const char* kInnovations = "innovations";
inline constexpr const char* kTruthStates = "truth_states";
inline constexpr const char* kEstimateStates = "estimate_states";
inline constexpr const char* kAccumulator = "stats/accumulator";
inline constexpr const char* kAccumulatorLastRun = "stats/accumulator_last_run";
inline constexpr const char* kCount = "stats/count";
inline constexpr const char* kErrorMean = "stats/error_mean";
inline constexpr const char* kErrorRms = "stats/error_rms";
inline constexpr const char* kErrorStd = "stats/error_std";
inline constexpr const char* kVarianceMean = "stats/variance_mean";
inline constexpr const char* kNeesMean = "stats/nees_mean";
inline constexpr const char* kNeesBlockMean = "stats/nees_block_mean";
inline constexpr const char* kNisMean = "stats/nis_mean";
inline constexpr const char* kNisSum = "stats/nis_sum";
inline constexpr const char* kNisDofSum = "stats/nis_dof_sum";
inline constexpr const char* kNedErrorMean = "stats/ned_error_mean";
inline constexpr const char* kNedErrorRms = "stats/ned_error_rms";
inline constexpr const char* kNedErrorStd = "stats/ned_error_std";
inline constexpr const char* kHorizontalErrorRms = "stats/horizontal_error_rms";
}  // namespace ds

/// Every dataset a cell may hold, in creation order.
const std::vector<DatasetDef>& cell_datasets();
/// The definition of dataset `name`. @throws std::logic_error for a name not in the schema
const DatasetDef& dataset(std::string_view name);
/// Whether the shape has the extendible epoch axis, and its index.
bool has_epoch_axis(Shape s);
int epoch_axis(Shape s);

/// Sizes of a cell's axes.
struct CellExtent {
  hsize_t runs = 0;           ///< R
  hsize_t epochs = 0;         ///< E
  hsize_t showcase_runs = 0;  ///< K
  /// Columns of the state and block-NEES datasets: recorded_width and recorded_block_width of
  /// the cell's layout (17 and 6 for every 1.0-1.2 file and every 15/17-state cell).
  hsize_t states = 17;
  hsize_t blocks = 6;
};
/// The W of dataset `d` in a cell of extent `e` (d.width, or the cell's width for k*Width).
hsize_t width_of(const DatasetDef& d, const CellExtent& e);
/// Extent a dataset of the cell has: its initial extent for a new cell (E = 0), and a reader's
/// expectation. kInnovations, whose length is not an axis of the cell, gives {0}.
std::vector<hsize_t> shape_of(const DatasetDef& d, const CellExtent& e);
/// Axis names of the dataset in a cell of extent `e`, e.g. "[runs, epochs, 17]".
std::string axes_of(const DatasetDef& d, const CellExtent& e = {});
/// @throws FormatError "<where>: dataset `<name>` has shape [..]; expected [..] ([axes])"
void check_shape(const DatasetDef& d, const std::vector<hsize_t>& found, const CellExtent& e,
                 const std::string& where);
/// Open dataset `d` of a cell group and check its element class and shape.
/// @throws FormatError naming where, the dataset and what is wrong (missing, type, shape)
h5::Id open_checked(const h5::Id& cell_group, const DatasetDef& d, const CellExtent& e,
                    const std::string& where);

/// One row of `innovations`, packed as stored (8 bytes).
struct InnovationRecord {
  std::int16_t prn;
  std::uint8_t kind;      ///< index into innovation_kinds (filter::MeasurementKind)
  std::uint8_t accepted;  ///< 1 passed the gate
  float normalized;       ///< nu / sqrt(S) (-)
};
static_assert(sizeof(InnovationRecord) == 8);
/// The record's HDF5 type: the stored (little-endian) form or the in-memory form.
h5::Id innovation_type(bool stored_form);

/// Whether a completed run enters the cell's statistics (`stats/` and every ensemble statistic of
/// the analysis): every ok run, large-error runs included, unless the campaign excluded those
/// explicitly (`[output] exclude_large_error_runs`, attribute statistics_exclude_large_errors).
/// Diverged runs (numerical failure) and failed runs never do.
inline bool enters_statistics(int run_status, bool large_error, bool exclude_large_errors) {
  return run_status == 0 && !(exclude_large_errors && large_error);
}

// ---- vocabulary stored in the file (from the core's tables) ----
std::vector<std::string> state_names();       ///< state::kStateNames
std::vector<std::string> state_units();       ///< state::kStateUnits
std::vector<std::string> ned_names();         ///< kNedComponentNames
std::vector<std::string> ned_units();         ///< kNedComponentUnits
std::vector<std::string> nees_block_names();  ///< state::kBlockNames
std::vector<std::int64_t> nees_block_dof();   ///< state::kBlockNeesDof
std::vector<std::string> innovation_kinds();  ///< "pseudorange", "pseudorange_rate", "fix_component"
std::vector<std::string> event_bits();        ///< GnssEventFlags, "1 full outage", ...
std::vector<std::string> nav_component_names();  ///< kNavComponentNames
std::vector<std::string> nav_component_units();  ///< kNavComponentUnits
extern const char* const kStateFrameText;        ///< value of root `state_frame`
extern const char* const kErrorDefinitionText;  ///< value of root `error_definition`

// ---- typed attribute access ----
/// Writers: the value's type must be the attribute's (std::logic_error otherwise).
void put(const h5::Id& loc, const AttrDef& a, const std::string& value);
void put(const h5::Id& loc, const AttrDef& a, const char* value);
void put(const h5::Id& loc, const AttrDef& a, const std::vector<std::string>& value);
void put(const h5::Id& loc, const AttrDef& a, double value);
void put(const h5::Id& loc, const AttrDef& a, const std::vector<double>& value);
void put(const h5::Id& loc, const AttrDef& a, std::int64_t value);
void put(const h5::Id& loc, const AttrDef& a, const std::vector<std::int64_t>& value);
void put_u64(const h5::Id& loc, const AttrDef& a, std::uint64_t value);

/// Reads the schema attributes of one object (root or cell group) of a file of format
/// 1.`file_minor`, checking presence and type. Messages start with `where` (file and object).
class AttrReader {
 public:
  AttrReader(const h5::Id& loc, std::string where, int file_minor)
      : loc_(loc), where_(std::move(where)), minor_(file_minor) {}
  /// Whether a file of this minor version has the attribute (since_minor <= file minor).
  bool written(const AttrDef& a) const { return a.since_minor <= minor_; }
  /// The value of an attribute every file of this version has.
  /// @throws FormatError naming the attribute when it is missing or of another type
  template <typename T>
  T get(const AttrDef& a) const;
  /// nullopt when the file predates the attribute (an older minor version); otherwise get().
  template <typename T>
  std::optional<T> get_if_written(const AttrDef& a) const {
    if (!written(a)) return std::nullopt;
    return get<T>(a);
  }
  const std::string& where() const { return where_; }

 private:
  void check(const AttrDef& a, bool strings, bool scalar) const;
  const h5::Id& loc_;
  std::string where_;
  int minor_;
};
// The value types AttrReader reads (defined in results_schema.cpp).
template <> std::string AttrReader::get<std::string>(const AttrDef& a) const;
template <> std::vector<std::string> AttrReader::get<std::vector<std::string>>(const AttrDef& a) const;
template <> double AttrReader::get<double>(const AttrDef& a) const;
template <> std::vector<double> AttrReader::get<std::vector<double>>(const AttrDef& a) const;
template <> std::int64_t AttrReader::get<std::int64_t>(const AttrDef& a) const;
template <> std::vector<std::int64_t> AttrReader::get<std::vector<std::int64_t>>(const AttrDef& a) const;
template <> std::uint64_t AttrReader::get<std::uint64_t>(const AttrDef& a) const;

}  // namespace navmc::mc::schema
