#pragma once
// Internal to the analysis library: the pieces analyze_cell() (cell_analysis.cpp) assembles, one
// statistic per file. Each *Pass accumulates over the ok runs' histories in the single pass
// analyze_cell makes (runs are read once, one at a time); the functions turn the accumulated
// sums into the results of cell_analysis.hpp.

#include "navmc/analysis/cell_analysis.hpp"
#include "navmc/filter/state_layout.hpp"

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace navmc::analysis::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr int kNx = state::kNx;

/// An epoch at which per-state and credibility tests are made.
struct Checkpoint {
  int epoch;
  std::string name;  ///< "before outage", "end of outage", "30 s after GPS returns", "mid-run", "end"
};
/// Index of the last epoch with t < x (-1 if none).
int last_before(const std::vector<double>& t, double x);
/// Checkpoints of a cell: before / end of / 30 s after the outage, or mid-run; and the end.
std::vector<Checkpoint> checkpoints(const CellInfo& c, const std::vector<double>& t);
/// "before", "during", "after" with an outage, else "all".
std::vector<std::string> phase_names(const CellInfo& c);
/// Index into phase_names() of time t (s).
int phase_of(const CellInfo& c, double t);

// ---- the analysis window, AnalysisOptions::from_s (analysis_window.cpp) ----

/// First epoch of `time` inside the window (t >= from_s), 0 without a window.
/// @throws AnalysisInputError naming --from-s if it is not finite and >= 0 or is beyond the last epoch
int window_first_epoch(const CampaignFile& file, const CellInfo& cell, const std::vector<double>& time,
                       const AnalysisOptions& opt);
/// Drop the epochs before k0 from the statistics / from a run's histories.
void drop_epochs(CellStats& st, int k0);
void drop_epochs(RunHistory& h, int k0);
/// CampaignFile::read_run cut to the window starting at epoch k0.
RunHistory read_window(const CampaignFile& file, const CellInfo& cell, int run, const RunFields& fields, int k0);

// ---- statistics of the completed runs (cell_stats.cpp) ----

/// The cell's per-epoch statistics over its `statistics_runs` runs (CampaignFile::statistics_runs):
/// the `stats/` datasets when they cover those runs, else (a killed writer's lag) the accumulator
/// slot of the last completed run. `source` says which.
/// @throws AnalysisInputError if neither matches the completed runs
CellStats completed_run_stats(const CampaignFile& file, const CellInfo& cell,
                              const std::vector<int>& status, long long statistics_runs, std::string& source);

// ---- per-epoch ensemble tests from the stored statistics (epoch_tests.cpp) ----

/// ANEES (block < 0, dof n_states) or the NEES of block `block` of the cell's layout (its
/// nees_block_dof): navmc::ensemble_mean_test on the stored epoch means.
EpochSeriesTest nees_series(const CellStats& st, const CellInfo& cell, int block, double alpha);
/// Pooled NIS: navmc::ensemble_pooled_test on the stored epoch sums.
EpochSeriesTest nis_series(const CellStats& st, double alpha);
/// Pooled NIS over all epochs and runs (reported only) into a.pooled_nis*.
void pooled_nis(const CellStats& st, double alpha, CellAnalysis& a);

// ---- accuracy by phase (accuracy.cpp) ----

class AccuracyPass {
 public:
  AccuracyPass(const CellInfo& cell, const std::vector<double>& time, int n_phases);
  void add(const RunHistory& h, int epochs);
  std::vector<AccuracyRow> rows() const;

 private:
  const CellInfo& cell_;
  const std::vector<double>& time_;
  std::vector<std::vector<LogHistogram>> hist_;  // [quantity][phase]
};

// ---- per-state variance ratio and mean-error t-test (state_checks.cpp) ----

class StateRatioPass {
 public:
  /// `width`: columns of the cell's state datasets (CellInfo::width).
  StateRatioPass(int epochs, int n_states, int width);
  void add(const RunHistory& h, int epochs);
  std::vector<double> sum_z2;  ///< [E][width] sum of (e/sigma)^2 over runs with all states finite
  std::vector<int> n_z2;       ///< [E] those runs

 private:
  int n_, w_;
};
/// Per-state checks of the cell's n_states states, named by its state vocabulary.
std::vector<StateConsistency> state_checks(const CellStats& st, const StateRatioPass* pass, const CellInfo& cell,
                                           const std::vector<Checkpoint>& cps, double alpha);

// ---- Li-Zhao credibility (credibility_check.cpp) ----

class MsePass {
 public:
  MsePass(int epochs, int n_states);
  void add(const RunHistory& h, int epochs);
  std::vector<double> mse;  ///< [E][n][n] sum of e e^T (column-major per epoch)
  std::vector<int> n_mse;   ///< [E]

 private:
  int n_;
};
/// Second pass over the ok runs (histories from epoch k0, the window) against the first pass's
/// MSE matrices. Evaluated when the cell has histories and more ok runs than states, else `why_not`.
CredibilitySummary credibility_check(const CampaignFile& file, const CellInfo& cell, int k0,
                                     const std::vector<int>& ok, const CellStats& st, const MsePass* mse,
                                     const std::vector<Checkpoint>& cps, const AnalysisOptions& opt,
                                     double alpha, const std::string& histories_missing);

// ---- innovation whiteness (whiteness_check.cpp) ----

class RecordWhitenessPass {
 public:
  explicit RecordWhitenessPass(int max_lag);
  void add(const RunHistory& h);
  std::array<WhitenessAccumulator, 3> acc;
  std::array<long long, 3> arcs = {0, 0, 0};
};
/// Record-epoch whiteness per kind (pseudorange and rate always listed, fix components when
/// present), at family alpha over the lags.
std::vector<WhitenessSummary> record_whiteness(const RecordWhitenessPass& pass, double record_interval,
                                               int max_lag, double alpha);
/// GPS-epoch whiteness per kind with pairs (format >= 1.1 sums over the ok runs).
std::vector<WhitenessSummary> gps_whiteness(const std::array<WhitenessSums, kWhitenessKinds>& sums,
                                            double gps_rate_hz, double alpha);

// ---- outage statistics (outage_stats.cpp) ----

class OutagePass {
 public:
  OutagePass(const CellInfo& cell, const std::vector<double>& time, const AnalysisOptions& opt,
             std::vector<double>& run_outage_end_horizontal);
  void add(int run, const RunHistory& h, int epochs);
  bool active() const { return has_outage_; }

  double start = 0.0, end = 0.0;
  int k_end = -1;                           ///< record epoch taken as the end of the outage
  std::vector<double> end_h, end_v;         ///< (m) horizontal / |vertical| error there, per run
  std::vector<std::vector<double>> exceed;  ///< per threshold: time to exceed (s), +inf if never

 private:
  const std::vector<double>& time_;
  const AnalysisOptions& opt_;
  std::vector<double>& run_end_h_;
  bool has_outage_ = false;
};
OutageSummary outage_summary(const OutagePass& pass, const CellStats& st, const AnalysisOptions& opt);

}  // namespace navmc::analysis::detail
