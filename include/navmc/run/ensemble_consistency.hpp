#pragma once
/// @file
/// Ensemble (Monte Carlo) consistency statistics over runs that share their epochs
/// (Bar-Shalom, Li & Kirubarajan 2001, sec. 5.4). Epochs are tested one by one and the family of
/// K epoch tests is Bonferroni-corrected; NEES is never pooled over time (errors are correlated
/// in time, so N*K*n degrees of freedom would be wrong).

#include "navmc/run/run_record.hpp"

#include <span>
#include <string>
#include <vector>

namespace navmc {

/// Two-sided acceptance interval [lo, hi] for the mean of N chi-square(dof) variables, at
/// significance alpha: chi2_{N dof}(alpha/2) / N ... chi2_{N dof}(1 - alpha/2) / N.
struct ChiSquareBand {
  double lo = 0.0;
  double hi = 0.0;
};
ChiSquareBand mean_chi_square_band(int n_samples, int dof, double alpha);
/// Same, for a sum of chi-square variables with total degrees of freedom `total_dof`, divided by
/// `total_dof` (pooled NIS per degree of freedom).
ChiSquareBand pooled_chi_square_band(long long total_dof, double alpha);

/// Per-epoch ensemble statistics of one statistic across runs.
struct EpochConsistency {
  double t = 0.0;        ///< (s)
  double value = 0.0;    ///< ANEES (mean over runs), or pooled NIS per dof
  ChiSquareBand band;    ///< Bonferroni-corrected acceptance band
  bool inside = true;
};

/// Result of one ensemble test over all epochs.
struct EnsembleTest {
  std::string name;                       ///< e.g. "NEES (17 states)", "NEES position"
  double family_alpha = 0.01;             ///< family-wise significance
  int epochs = 0;                         ///< K
  int outside = 0;                        ///< epochs outside their band
  double worst_ratio = 1.0;               ///< value/band edge at the worst epoch (>1 or <1)
  double worst_t = 0.0;                   ///< (s)
  std::vector<EpochConsistency> per_epoch;
  bool passed() const { return outside == 0; }
};

/// ANEES test: full-state NEES when block < 0, else the NeesBlock. All runs must be ok and have
/// the same record times. @throws std::invalid_argument otherwise
EnsembleTest ensemble_nees_test(std::span<const RunResult> runs, int block, double family_alpha);

/// Pooled NIS per epoch: sum_i NIS_i(k) / sum_i dof_i(k) against the chi-square band of the pooled
/// dof; epochs with no measurements are skipped (not counted in K).
EnsembleTest ensemble_nis_test(std::span<const RunResult> runs, double family_alpha);

}  // namespace navmc
