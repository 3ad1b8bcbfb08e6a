#pragma once
/// @file
/// Ensemble RMS against the LinCov prediction of a cell (`[output] lincov`, SCHEMA.md "LinCov
/// group"): per NED component and record epoch the ratio ensemble RMS / LinCov RMS and its
/// chi-square sampling band (N RMS^2 / sigma^2 ~ chi-square(N), N the runs in the statistics,
/// two-sided, Bonferroni over every epoch and the 9 components at family-wise level alpha).
/// Where LinCov predicts a non-zero mean m (fixed initial errors, fixed IMU errors; dataset
/// `ned_mean`, SCHEMA.md) the band is the non-central one of lincov::rms_band(m, sd, N, alpha):
/// N RMS^2 / sd^2 ~ non-central chi-square(N, N m^2 / sd^2), sd^2 = `ned_variance`. The central
/// band of the second moment alone is then too wide (a deterministic error does not scatter
/// from run to run). Files without `ned_mean` (before 1.3) get the central band.
/// Agreement checks both; a ratio outside the band is reported as a nonlinearity diagnostic
/// (LinCov linearises about the truth, the filter about its estimate; large attitude errors,
/// long outages with a MEMS IMU) or a model error, never as a filter inconsistency.
/// The same test on the filter's own sigma (what it believes) is reported beside it.

#include "navmc/analysis/campaign_file.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace navmc::analysis {

/// One block of consecutive record epochs.
struct LinCovBlock {
  double t0 = 0.0, t1 = 0.0;                 ///< first and last epoch (s)
  std::array<double, 9> ratio_min{}, ratio_max{};  ///< ensemble / LinCov RMS over the block
  std::array<int, 9> outside{};              ///< epochs outside the band
  std::array<int, 9> non_central{};          ///< epochs whose band is the non-central one
};

/// The band of one ensemble RMS (absolute, NED units) around LinCov's prediction.
struct LinCovValueBand {
  double lo = 0.0, hi = 0.0;  ///< band of the ensemble RMS (unit of lincov_rms)
  bool non_central = false;   ///< LinCov's mean was used (non-central chi-square)
};

/// Per-test band of the RMS of `runs` >= 1 runs around LinCov's RMS `lincov_rms` >= 0 with
/// mean `lincov_mean` and variance `lincov_variance` >= 0 (squared unit), two-sided at per-test
/// level alpha in (0, 1): central (rms * rms_ratio_band) when the mean is negligible against the
/// RMS (m^2 <= 1e-12 rms^2: the non-centrality changes nothing then), else non-central.
/// @throws std::invalid_argument for arguments out of range (lincov::rms_band)
LinCovValueBand lincov_value_band(double lincov_rms, double lincov_mean, double lincov_variance, long long runs,
                                  double alpha);

struct LinCovComparison {
  bool group = false;          ///< the cell has a LinCov group (`[output] lincov`)
  bool present = false;        ///< ... with data, compared with an ensemble of >= 2 runs
  std::string unsupported;     ///< LinCov's reason when the cell could not be analysed
  long long runs = 0;          ///< N (fewest runs of any epoch in the statistics)
  double alpha = 0.01;         ///< family-wise level
  double band_lo = 0.0, band_hi = 0.0;  ///< per-test central band of RMS / predicted
  int tests = 0;               ///< epochs x 9 compared
  int non_central_tests = 0;   ///< of them with the non-central band (LinCov mean != 0)
  int outside = 0;             ///< of them outside the band (LinCov)
  int filter_outside = 0;      ///< the same test against the filter's sigma
  std::vector<LinCovBlock> blocks;
  std::vector<double> time;                 ///< (s) epochs compared
  std::vector<std::array<double, 9>> lincov_rms, filter_sigma, ensemble_rms;
};

/// Compare the cell's ensemble with its LinCov group (present = false when there is none), over
/// the epochs with t >= from_s (AnalysisOptions::from_s; unset: all).
/// `blocks`: number of equal blocks of record epochs in the summary.
LinCovComparison compare_with_lincov(const CampaignFile& file, const CellInfo& cell, double alpha,
                                     std::optional<double> from_s = std::nullopt, int blocks = 6);

/// Markdown section of a report ("" when the cell has no LinCov group).
std::string lincov_markdown(const LinCovComparison& c);

/// "agrees" (every value in its band), "disagrees" (nonlinearity diagnostic) or "no verdict"
/// (a LinCov group but no ensemble to compare, or LinCov unsupported for the cell).
const char* lincov_outcome(const LinCovComparison& c);

}  // namespace navmc::analysis
