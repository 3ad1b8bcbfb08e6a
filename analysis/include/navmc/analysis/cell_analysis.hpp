#pragma once
/// @file
/// Analysis of one campaign cell: accuracy by outage phase, consistency tests with verdicts, and
/// outage statistics; plus comparisons between cells. Reads the file run by run (two passes over
/// the histories: the second forms the Li-Zhao ratios against the ensemble MSE matrix of the
/// first), so memory is O(epochs x states^2), independent of the number of runs.
///
/// Significance (the same for `navmc analyze` and `navmc check`, see hard_tests.hpp): the
/// options' `alpha` is the family-wise false-alarm probability of one cell; it is split equally
/// over the cell's hard tests (Bonferroni across tests, `alpha_test`), and each test splits its
/// share over its own family (epochs for per-epoch tests, lags for whiteness, states x
/// checkpoints for the per-state tests, checkpoints for Li-Zhao).
///
/// Only completed runs (run_done = 1) with status ok enter the statistics; a file left by a
/// killed writer is analysed from its completed runs (its `stats/` datasets may lag: the
/// accumulator slot of the last completed run is used instead, montecarlo/SCHEMA.md).

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/analysis/hard_tests.hpp"
#include "navmc/analysis/statistics.hpp"

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace navmc::analysis {

struct AnalysisOptions {
  /// Family-wise false-alarm probability of one cell, split over its hard tests, in (0, 1).
  double alpha = 0.01;
  int max_lag = 10;             ///< record-epoch whiteness lags 1..max_lag (record epochs)
  std::vector<double> thresholds_m = {1.0, 5.0, 10.0, 50.0};  ///< horizontal error thresholds (m)
  double reconvergence_factor = 1.5;   ///< (-) see reconvergence_time()
  double reconvergence_hold = 10.0;    ///< (s)
  double reconvergence_window = 30.0;  ///< (s) pre-outage reference window
  int credibility_replicates = 200;    ///< null simulation size for II / NCI
  /// Cells to treat as matched-model regardless of the rule (names, group names or indices).
  std::vector<std::string> matched_cells;
  /// Treat every cell as matched-model.
  bool all_matched = false;
  /// Analysis window (`--from-s`): every statistic, test, table and figure is formed over the
  /// record epochs with t >= from_s (s since run start, finite and >= 0; e.g. after convergence).
  /// Unset: the whole run. Beyond a cell's last record epoch: AnalysisInputError. The per-run
  /// GPS-epoch whiteness sums cover whole runs, so a window that drops epochs tests whiteness on
  /// the stored record-epoch innovations instead (no verdict without them); the outage
  /// statistics need the window to start before the outage.
  std::optional<double> from_s;
};

/// An ensemble statistic tested at every epoch against its Bonferroni band (the core's test,
/// navmc::EnsembleTest; verdict_of() gives its verdict).
using EpochSeriesTest = EnsembleTest;

/// Test at one checkpoint epoch of one state.
struct StateCheck {
  double t = 0.0;
  std::string checkpoint;
  VarianceRatio ratio;
  TTest ttest;
};

struct StateConsistency {
  std::string name;   ///< state_names entry, e.g. "accel_bias_x"
  std::string unit;
  double mean_normalized_ratio = 0.0;  ///< time mean of (1/N) sum (e/sigma)^2
  double mean_raw_ratio = 0.0;         ///< time mean of ensemble variance / mean filter variance
  double sigma_reduction = 1.0;        ///< filter sigma at the end / at the start
  bool weakly_observable = false;      ///< sigma_reduction > 0.5 (bias states only)
  std::vector<StateCheck> checks;      ///< checkpoints with >= 2 ok runs
  Verdict ratio_verdict = Verdict::kNoVerdict;  ///< over the checks (no verdict without any)
  bool ratio_passed = false, t_passed = false;  ///< true only with checks, all inside
};

struct CredibilityCheck {
  double t = 0.0;
  std::string checkpoint;
  Credibility value;
  ChiSquareBand ii_band;
  double nci_upper = 0.0;
  bool passed = true;
};

struct CredibilitySummary {
  bool available = false;        ///< computed (needs histories and more ok runs than states)
  std::string why_not;
  CredibilityNull null;
  double mean_ii = 0.0, mean_nci = 0.0;  ///< time means
  std::vector<double> t, ii, nci;        ///< per epoch
  std::vector<CredibilityCheck> checks;
  Verdict verdict = Verdict::kNoVerdict;  ///< no verdict unless available with >= 1 check
  bool passed = false;
};

struct WhitenessSummary {
  std::string kind;  ///< "pseudorange" | "pseudorange_rate" | "fix_component"
  long long samples = 0, arcs = 0;  ///< arcs: 0 for the GPS-epoch test (pooled sums only)
  /// Lag unit: record epochs (from the stored innovations) or GPS epochs (run_whiteness_*).
  bool gps_epochs = false;
  double lag_interval_s = 0.0;  ///< one lag in seconds (record interval or 1 / GPS rate)
  WhitenessResult result;
  double portmanteau_q = 0.0, portmanteau_critical = 0.0;  ///< K sum rho^2 vs chi2_L(1 - alpha)
  bool available = false;       ///< at least one pair at lag 1 (else no verdict)
};

/// Accuracy of one quantity in one phase.
struct AccuracyCell {
  double rms = 0.0, p95 = 0.0;
  long long samples = 0;
};
struct AccuracyRow {
  std::string group;     ///< "position", "velocity", ...
  std::string quantity;  ///< "north", "roll", "x", ...
  std::string unit;      ///< display unit
  std::vector<AccuracyCell> phases;  ///< parallel to CellAnalysis::phases
};

struct ThresholdStat {
  double threshold_m = 0.0;
  long long exceeded = 0, runs = 0;
  ChiSquareBand fraction_ci;   ///< Wilson interval of exceeded / runs
  double median_time = 0.0;    ///< (s after outage start), +inf if fewer than half exceed
  double p95_time = 0.0;
};

struct OutageSummary {
  bool available = false;     ///< error statistics at the end of the outage computed
  double start = 0.0, end = 0.0, length = 0.0;  ///< (s)
  double t_end_epoch = 0.0;   ///< record epoch used as "end of outage" (s)
  DistributionSummary horizontal, vertical;  ///< (m) at t_end_epoch over ok runs
  double cep = 0.0;           ///< (m)
  std::vector<ThresholdStat> thresholds;
  double reconvergence_time = 0.0;  ///< (s after GPS returns), NaN if not reconverged
  double pre_outage_rms = 0.0;      ///< (m) reference level of the reconvergence rule
};

struct CellAnalysis {
  CellInfo info;
  /// The analysis window: first record epoch analysed (0: the whole run) and its time (s; NaN
  /// without epochs). AnalysisOptions::from_s chooses it.
  int window_first_epoch = 0;
  double window_start = std::numeric_limits<double>::quiet_NaN();
  /// The whiteness hard test uses the GPS-epoch sums (`gps_whiteness`), else the record-epoch
  /// `whiteness` of the stored innovations.
  bool whiteness_gps_epochs = false;
  int n_done = 0;              ///< runs completed (run_done = 1), of info.runs
  int n_ok = 0, n_diverged = 0, n_failed = 0, n_not_run = 0;
  /// ok runs flagged large-error (position error above info.large_error_position): results, in
  /// the statistics unless the campaign excluded them (info.exclude_large_errors).
  int n_large_error = 0;
  /// Runs whose data enter every ensemble statistic (CampaignFile::statistics_runs).
  int n_statistics = 0;
  /// ok runs left out of the statistics by `[output] exclude_large_error_runs`.
  int n_excluded() const { return n_ok - n_statistics; }
  bool matched = false;
  std::string matched_reason;  ///< why (not) matched
  std::string stats_source;    ///< "stats/" or "stats/accumulator" (named statistics lagged)
  std::vector<std::string> phases;      ///< "before", "during", "after" or "all"
  std::vector<AccuracyRow> accuracy;
  bool histories = false;      ///< per-run histories read (store = full and >= 1 ok run)
  /// Why there is no accuracy table / Li-Zhao ("" when there are histories).
  std::string histories_missing;
  /// The cell's hard tests, the significance split over them, and their results.
  HardTestPlan plan;
  EpochSeriesTest anees;
  std::vector<EpochSeriesTest> blocks;
  EpochSeriesTest nis;
  bool nis_available = false;  ///< the coupling has measurements (not INS-only)
  double pooled_nis = 0.0;     ///< sum NIS / sum dof over all epochs and runs (reported only)
  long long pooled_nis_dof = 0;
  ChiSquareBand pooled_nis_band;
  std::vector<WhitenessSummary> whiteness;      ///< lags in record epochs (stored innovations)
  /// Lags in GPS epochs, from the per-run sums of the run engine (format >= 1.1): the hard test
  /// when present, else `whiteness` is.
  std::vector<WhitenessSummary> gps_whiteness;  ///< empty when the window drops epochs
  std::vector<StateConsistency> states;
  CredibilitySummary credibility;
  OutageSummary outage;
  /// The cell's verdict (what `navmc check` and the report's overview both print).
  CellVerdict verdict;
  // Per run slot (NaN unless ok), for paired comparisons.
  /// (m) over the window's record epochs (the stored run_rms_horizontal_error_m without a window
  /// that drops epochs; from the histories with one, NaN without histories).
  std::vector<double> run_rms_horizontal;
  std::vector<double> run_outage_end_horizontal;  ///< (m)
  // Ensemble series for the report (per epoch).
  std::vector<double> time, horizontal_rms;
};

/// Analyse one cell. @throws AnalysisInputError on unreadable data
CellAnalysis analyze_cell(const CampaignFile& file, const CellInfo& cell,
                          const AnalysisOptions& options);

/// Matched-model verdict: the options' overrides, else the cell attribute `matched_model` (and
/// its `matched_model_reason`) that the driver writes since format 1.1, else, for 1.0 files, the
/// driver's own rule (mc::matched_model, conditions in mc::matched_model_conditions()) on the
/// cell's scenario rebuilt from the campaign and scenario texts stored in the file (the cell's
/// factors re-applied by the campaign parser). Returns the verdict and a reason.
bool is_matched_model(const CampaignFile& file, const CellInfo& cell, const AnalysisOptions& options,
                      std::string& reason);

/// GPS-epoch whiteness of one measurement kind from pooled sums: rho(l) = (S_l / N_l) / mean z^2
/// (WhitenessSums::rho), bound z_{1 - alpha/(2L)} / sqrt(N_l) (Bonferroni over the L lags;
/// Bar-Shalom et al. 2001 sec. 5.4.2). `available` is false without pairs.
WhitenessSummary gps_whiteness_summary(const WhitenessSums& sums, const std::string& kind,
                                       double gps_interval_s, double alpha);

/// Paired comparison of two cells that differ in exactly one factor.
struct CellComparison {
  std::string factor;           ///< differing factor key
  std::string cell_a, cell_b;   ///< names
  std::string level_a, level_b;
  std::string metric;           ///< "rms_horizontal_m" | "outage_end_horizontal_m"
  PairedDifference diff;
};
std::vector<CellComparison> compare_cells(const std::vector<CellAnalysis>& cells, double alpha);

}  // namespace navmc::analysis
