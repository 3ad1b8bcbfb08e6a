#pragma once
/// @file
/// Read-only access to a campaign results file (HDF5) through its documented layout
/// (montecarlo/SCHEMA.md, format "navmc-campaign" 1.x; the names, types and versions come from
/// the schema module navmc/montecarlo/results_schema.hpp, which the writer uses too). Per-run
/// histories are read one run at a time (the writer's chunks hold one run each), so memory does
/// not grow with the number of runs; per-epoch statistics (`stats/`) are read whole (one row per
/// epoch).
///
/// Opening validates the file against the schema of its own minor version: every attribute and
/// dataset that version writes must be there with its type and shape; objects of later minor
/// versions are optional (absent in older files) and ignored in a file that predates them.
/// Every problem with the input is reported as AnalysisInputError with one clear message naming
/// the file and, where it applies, the cell, the attribute or dataset, and expected vs found
/// shape: not an HDF5 file, not a navmc campaign, unsupported format version, missing or
/// mistyped attribute or dataset, wrong shape, unknown cell name.

#include "navmc/run/innovation_whiteness.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace navmc::analysis {

/// Bad or unreadable input file (the message names the file and what is wrong).
class AnalysisInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a cell's GPS-denial window comes from (CellInfo::denial_window()).
enum class DenialSource {
  kNone,      ///< no window: the completed runs saw no denial, or nothing is scheduled
  kRuns,      ///< the completed runs' own windows (format >= 1.2)
  kSchedule,  ///< the schedule (older files, or no run completed yet)
};

/// Attributes of one cell (`/cells/cell_NNNN`).
struct CellInfo {
  std::string group;            ///< HDF5 path of the cell group
  int index = 0;
  std::string name;             ///< "key=value, ..." of the varying factors ("base" if none)
  int runs = 0;                 ///< runs per cell (slots; see done/status for completed ones)
  /// Recorded states (the NEES dof): 17 tight, 15 loose / INS-only, more for a tightly coupled
  /// filter with optional states (23 with scale factors).
  int n_states = 17;
  /// The cell's state vocabulary (format >= 1.3: the cell's `state_names`, `state_units`,
  /// `nees_blocks`, `nees_block_dof`; older files: the base state table cut to n_states).
  std::vector<std::string> state_names, state_units, nees_blocks;
  std::vector<std::int64_t> nees_block_dof;
  /// Columns of the cell's state datasets (error, sigma, stats/error_*: max(17, n_states), the
  /// clock NaN for 15 states) and of its block-NEES datasets (max(6, nees_blocks)).
  int width = 17;
  int block_width = 6;
  std::string coupling;         ///< "tight" | "loose" | "ins-only"
  std::string imu_grade;        ///< truth IMU grade
  std::string filter_imu_grade; ///< grade the filter assumes
  double r_scale = 1.0;         ///< filter pseudorange (and rate) variance scale (-)
  double q_scale = 1.0;         ///< filter process-noise scale (-)
  double record_interval = 1.0; ///< (s)
  std::vector<double> outage_start;   ///< scheduled outages: start (s)
  std::vector<double> outage_length;  ///< scheduled outages: length (s)
  std::vector<std::string> outage_kind;  ///< scheduled outages: "full" | "partial-K"
  std::vector<double> jamming_time;   ///< jammer J/S profile points: time (s)
  std::vector<double> jamming_js_db;  ///< jammer J/S profile points: J/S (dB)
  /// Kinds of scheduled denial, `eff_denial_kind` ("none", "full", "partial-3", "jamming",
  /// "full+jamming", ...); for files before 1.2 derived from the schedule the same way.
  std::string denial_kind;
  /// The cell's GPS-denial window [denial_start, denial_end) (s since run start; NaN when none):
  /// format >= 1.2: from the earliest start to the latest end of the windows of the completed
  /// runs (run_done = 1, any status; each run's window is the hull of its GPS epochs denied by a
  /// scheduled outage or by the jammer, SCHEMA.md); before 1.2, or while no run is complete, the
  /// hull of the scheduled outages (length > 0) and of the interval where the scheduled jammer's
  /// J/S is above 0 dB.
  double denial_start = std::numeric_limits<double>::quiet_NaN();
  double denial_end = std::numeric_limits<double>::quiet_NaN();
  DenialSource denial_source = DenialSource::kNone;
  std::vector<std::string> factors;   ///< varying factor keys
  std::vector<std::string> factor_values;  ///< their values as text, same order
  std::optional<bool> matched_model;  ///< `matched_model` attribute, when the writer stored one (1.1)
  std::string matched_model_reason;   ///< `matched_model_reason` attribute ("" in 1.0 files)
  double gps_rate_hz = 0.0;     ///< `eff_gps_rate_hz` (Hz), 0 if absent
  /// `eff_large_error_position_m` (m; format >= 1.3, NaN before: those files dropped such runs as
  /// "diverged" instead).
  double large_error_position = std::numeric_limits<double>::quiet_NaN();
  /// `statistics_exclude_large_errors` (format >= 1.3; false before).
  bool exclude_large_errors = false;
  bool has_histories = false;   ///< per-run, per-epoch datasets present (store = "full")
  bool has_gps_whiteness = false;  ///< run_whiteness_* datasets present (format >= 1.1)
  int trajectory_runs = 0;      ///< rows of truth_states / estimate_states (0: none, e.g. 1.0 files)
  bool has_innovations = false;
  bool has_covariance = false;
  /// `att_error_ned_deg` present (store = "full", written since format 1.3): the attitude error as
  /// small angles about north/east/down.
  bool has_att_error_ned = false;

  /// Value of varying factor `key` as text ("" if the factor does not vary).
  std::string factor(const std::string& key) const;
  /// The GPS-denial window (denial_start, denial_end), if the cell has one: the same for full and
  /// partial outages and for jamming.
  bool denial_window(double& start, double& end) const;
  /// Same as denial_window() (the name analysis code used before the window covered jamming).
  bool outage(double& start, double& end) const { return denial_window(start, end); }
};

/// One scalar innovation as stored.
struct StoredInnovation {
  std::int16_t prn = 0;
  std::uint8_t kind = 0;      ///< 0 pseudorange, 1 pseudorange rate, 2 loosely coupled fix component
  std::uint8_t accepted = 0;  ///< 1 passed the gate
  float normalized = 0.0f;    ///< nu / sqrt(S) (-)
};

/// Histories of one run (row-major [epoch][component]); only what was asked for is filled.
struct RunHistory {
  int epochs = 0;
  int width = 17;              ///< columns of error and sigma (CellInfo::width)
  int block_width = 6;         ///< columns of nees_block (CellInfo::block_width)
  std::vector<double> error;   ///< [E][width] error-state units (NaN clock for 15 states)
  std::vector<double> sigma;   ///< [E][width]
  std::vector<double> nees;    ///< [E]
  std::vector<double> nees_block;  ///< [E][block_width]
  std::vector<double> nis;     ///< [E]
  std::vector<std::int16_t> nis_dof;  ///< [E]
  std::vector<double> pos_ned, vel_ned, att_rpy_deg;  ///< [E][3] (m, m/s, deg)
  /// [E][3] attitude error about north/east/down (deg); empty unless CellInfo::has_att_error_ned.
  std::vector<double> att_ned_deg;
  std::vector<std::int64_t> innovation_offset;  ///< [E] absolute row in `innovations`
  std::vector<std::int16_t> innovation_count;   ///< [E]
  std::vector<StoredInnovation> innovations;    ///< the run's rows; offsets relative to `first`
  std::int64_t innovation_first = 0;
};

/// Which datasets read_run() reads.
struct RunFields {
  bool error = true, sigma = true, nees = true, nees_block = false, nis = false;
  bool ned = true, innovations = false;
};

/// Per-epoch statistics of a cell (`stats/`), row-major [epoch][width].
struct CellStats {
  std::vector<double> time;          ///< (s)
  std::vector<std::int64_t> count;   ///< ok runs per epoch
  int width = 17;                    ///< columns of the state statistics (CellInfo::width)
  int block_width = 6;               ///< columns of nees_block_mean (CellInfo::block_width)
  std::vector<double> error_mean, error_std, error_rms, variance_mean;  ///< [E][width]
  std::vector<double> nees_mean;     ///< [E]
  std::vector<double> nees_block_mean;  ///< [E][block_width]
  std::vector<double> nis_sum;       ///< [E]
  std::vector<std::int64_t> nis_dof_sum;  ///< [E]
  std::vector<double> ned_rms, ned_mean;  ///< [E][9]
  std::vector<double> horizontal_rms;     ///< [E]
  int epochs() const { return static_cast<int>(time.size()); }
};

/// The raw Welford state of a cell (SCHEMA.md `stats/accumulator`): two alternating slots.
struct AccumulatorSlots {
  std::vector<double> last_run;  ///< [2]: run index whose state each slot holds (-1 none)
  std::vector<double> values;    ///< [2][E][accumulator width of the cell's layout], row-major
};

class CampaignFile {
 public:
  /// Opens and validates `path`. @throws AnalysisInputError
  explicit CampaignFile(const std::string& path);
  ~CampaignFile();
  CampaignFile(const CampaignFile&) = delete;
  CampaignFile& operator=(const CampaignFile&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<CellInfo>& cells() const { return cells_; }
  /// Cell by exact name, by group name ("cell_0003") or by index ("3").
  /// @throws AnalysisInputError listing the cell names if there is no such cell
  const CellInfo& cell(const std::string& name) const;

  /// Root string attribute. Attributes of the schema are required (checked when the file was
  /// opened); a name outside the schema gives "" when absent. @throws AnalysisInputError if the
  /// attribute is not a string
  std::string root_string(const std::string& name) const;
  std::array<std::int64_t, 2> format_version() const { return version_; }
  /// The files the campaign read and their SHA-256 (root `input_files`, `input_digests`; format
  /// >= 1.3, empty before), in the writer's order. Lengths checked when the file was opened.
  std::vector<std::pair<std::string, std::string>> input_files() const;

  /// Runs that are complete (run_done = 1) and ok (run_status = 0), in run-index order.
  std::vector<int> ok_runs(const CellInfo& cell) const;
  /// Per run slot: 1 if the completed run was flagged large-error (`run_large_error`, format >=
  /// 1.3; all 0 before).
  std::vector<int> run_large_error(const CellInfo& cell) const;
  /// The completed runs whose data enter every ensemble statistic (schema::enters_statistics: the
  /// ok runs, large-error ones included unless the cell excludes them), in run order.
  std::vector<int> statistics_runs(const CellInfo& cell) const;
  /// run_status of every run slot (-1 not run, 0 ok, 1 diverged, 2 failed; -1 if not done).
  std::vector<int> run_status(const CellInfo& cell) const;
  /// A per-run scalar dataset (`run_*`, shape [runs]), converted to double.
  /// @throws AnalysisInputError for a name that is not a per-run dataset of the file's format
  std::vector<double> run_scalar(const CellInfo& cell, const std::string& dataset) const;
  /// `stats/accumulator` and `stats/accumulator_last_run` of the cell, shapes checked.
  AccumulatorSlots accumulator(const CellInfo& cell) const;

  CellStats stats(const CellInfo& cell) const;
  /// Histories of run `run` (one hyperslab per dataset). @throws AnalysisInputError
  RunHistory read_run(const CellInfo& cell, int run, const RunFields& fields) const;
  /// GPS-epoch innovation whiteness sums (run_whiteness_*), summed over `runs`, per kind.
  /// Read in blocks of runs (memory independent of R). @throws AnalysisInputError if absent
  std::array<WhitenessSums, kWhitenessKinds> gps_whiteness(const CellInfo& cell,
                                                          const std::vector<int>& runs) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::array<std::int64_t, 2> version_{0, 0};
  std::vector<CellInfo> cells_;
};

}  // namespace navmc::analysis
