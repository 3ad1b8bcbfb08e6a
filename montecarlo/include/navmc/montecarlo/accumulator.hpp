#pragma once
/// @file
/// Per-epoch ensemble statistics of one cell, accumulated run by run (Welford 1962; Knuth TAOCP
/// vol. 2, 4.2.2): n <- n+1, d = x - mean, mean <- mean + d/n, M2 <- M2 + d (x - mean).
/// Only runs with status ok are added, in run-index order, so the result is a pure function of
/// the set of runs (bitwise identical for any thread count and across a resume).
///
/// The state is a dense row-major array [epoch][kAccWidth] of doubles whose column layout
/// (kAcc* below) is part of the file format (SCHEMA.md, `stats/accumulator`).

#include "navmc/run/run_record.hpp"

#include <cstdint>
#include <vector>

namespace navmc::mc {

// Column offsets of one epoch row of the accumulator.
inline constexpr int kAccCount = 0;         ///< ok runs that reached this epoch
inline constexpr int kAccErrMean = 1;       ///< 17: mean of the estimation error
inline constexpr int kAccErrM2 = 18;        ///< 17: sum of squared deviations of the error
inline constexpr int kAccVarMean = 35;      ///< 17: mean of the filter variance sigma^2
inline constexpr int kAccNeesMean = 52;     ///< 1: mean NEES (full state)
inline constexpr int kAccBlockMean = 53;    ///< 6: mean block NEES (NeesBlock order)
inline constexpr int kAccNisMean = 59;      ///< 1: mean NIS
inline constexpr int kAccNisSum = 60;       ///< 1: sum of NIS
inline constexpr int kAccNisDofSum = 61;    ///< 1: sum of NIS degrees of freedom
inline constexpr int kAccNedMean = 62;      ///< 9: mean of pos NED (m), vel NED (m/s), att rpy (deg)
inline constexpr int kAccNedM2 = 71;        ///< 9: sum of squared deviations of the same
inline constexpr int kAccWidth = 80;

/// Names of the accumulator columns, one per column (for the HDF5 `columns` attribute).
std::vector<std::string> accumulator_column_names();

class EnsembleAccumulator {
 public:
  /// Add one run (ignored unless status is ok). Grows the epoch axis as needed.
  void add(const RunResult& run);

  int epochs() const { return static_cast<int>(data_.size() / kAccWidth); }
  /// Number of ok runs added.
  std::int64_t runs() const { return runs_; }
  double at(int epoch, int column) const {
    return data_[static_cast<std::size_t>(epoch) * kAccWidth + static_cast<std::size_t>(column)];
  }
  /// RMS of column block `mean_col`/`m2_col` component j at `epoch`: sqrt(mean^2 + M2/n).
  double rms(int epoch, int mean_col, int m2_col, int j) const;
  /// Sample standard deviation sqrt(M2/(n-1)) (NaN for n < 2).
  double std_dev(int epoch, int m2_col, int j) const;

  const std::vector<double>& raw() const { return data_; }
  /// Restore from a stored state (raw() of an accumulator that had `runs` ok runs).
  void restore(std::vector<double> raw, std::int64_t runs);

 private:
  std::vector<double> data_;
  std::int64_t runs_ = 0;
};

}  // namespace navmc::mc
