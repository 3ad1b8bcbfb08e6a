#pragma once
/// @file
/// Per-epoch ensemble statistics of one cell, accumulated run by run (Welford 1962; Knuth TAOCP
/// vol. 2, 4.2.2): n <- n+1, d = x - mean, mean <- mean + d/n, M2 <- M2 + d (x - mean).
/// Only runs with status ok are added, in run-index order, so the result is a pure function of
/// the set of runs (bitwise identical for any thread count and across a resume).
///
/// The state is a dense row-major array [epoch][width] of doubles whose column layout (AccLayout,
/// kAcc* below for the 17-state one) is part of the file format (SCHEMA.md, `stats/accumulator`).

#include "navmc/run/run_record.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace navmc::mc {

// Column offsets of one epoch row: the widths come from the core's tables (state_layout.hpp,
// run_record.hpp); the resulting layout is part of the file format, hence the checks below.
inline constexpr int kAccCount = 0;                                ///< ok runs that reached this epoch
inline constexpr int kAccErrMean = kAccCount + 1;                  ///< kNx: mean of the estimation error
inline constexpr int kAccErrM2 = kAccErrMean + state::kNx;         ///< kNx: sum of squared deviations of the error
inline constexpr int kAccVarMean = kAccErrM2 + state::kNx;         ///< kNx: mean of the filter variance sigma^2
inline constexpr int kAccNeesMean = kAccVarMean + state::kNx;      ///< 1: mean NEES (full state)
inline constexpr int kAccBlockMean = kAccNeesMean + 1;             ///< kNeesBlocks: mean block NEES (NeesBlock order)
inline constexpr int kAccNisMean = kAccBlockMean + kNeesBlocks;    ///< 1: mean NIS
inline constexpr int kAccNisSum = kAccNisMean + 1;                 ///< 1: sum of NIS
inline constexpr int kAccNisDofSum = kAccNisSum + 1;               ///< 1: sum of NIS degrees of freedom
inline constexpr int kAccNedMean = kAccNisDofSum + 1;              ///< kNedComponents: mean of the NED errors
inline constexpr int kAccNedM2 = kAccNedMean + kNedComponents;     ///< kNedComponents: sum of squared deviations
inline constexpr int kAccWidth = kAccNedM2 + kNedComponents;
static_assert(kAccErrM2 == 18 && kAccVarMean == 35 && kAccNeesMean == 52 && kAccNisMean == 59 &&
                  kAccNedMean == 62 && kAccWidth == 80,
              "the accumulator columns are part of the results-file format (SCHEMA.md)");

/// The column layout of a cell whose records have `nx` state columns (recorded_width) and `nb`
/// block-NEES columns (recorded_block_width): the kAcc* order with those widths. AccLayout{}
/// is the 17-state, 6-block layout of every 1.0-1.2 file (kAcc*).
struct AccLayout {
  int nx = state::kNx;
  int nb = kNeesBlocks;
  constexpr int err_mean() const { return kAccCount + 1; }
  constexpr int err_m2() const { return err_mean() + nx; }
  constexpr int var_mean() const { return err_m2() + nx; }
  constexpr int nees_mean() const { return var_mean() + nx; }
  constexpr int block_mean() const { return nees_mean() + 1; }
  constexpr int nis_mean() const { return block_mean() + nb; }
  constexpr int nis_sum() const { return nis_mean() + 1; }
  constexpr int nis_dof_sum() const { return nis_sum() + 1; }
  constexpr int ned_mean() const { return nis_dof_sum() + 1; }
  constexpr int ned_m2() const { return ned_mean() + kNedComponents; }
  constexpr int width() const { return ned_m2() + kNedComponents; }
  /// The layout of a cell recording `n_states` states in `n_blocks` blocks (state::Layout).
  static constexpr AccLayout of(int n_states, int n_blocks) {
    return {recorded_width(n_states), recorded_block_width(n_blocks)};
  }
  constexpr bool operator==(const AccLayout&) const = default;
};
static_assert(AccLayout{}.err_m2() == kAccErrM2 && AccLayout{}.nees_mean() == kAccNeesMean &&
              AccLayout{}.block_mean() == kAccBlockMean && AccLayout{}.nis_mean() == kAccNisMean &&
              AccLayout{}.ned_mean() == kAccNedMean && AccLayout{}.ned_m2() == kAccNedM2 &&
              AccLayout{}.width() == kAccWidth);

/// Names of the accumulator columns, one per column (for the HDF5 `columns` attribute);
/// `block_names`: the cell's NEES blocks (state::Layout::block_names(); the base names where
/// it has fewer than l.nb).
std::vector<std::string> accumulator_column_names(const AccLayout& l = {},
                                                  const std::vector<std::string>& block_names = {});

class EnsembleAccumulator {
 public:
  explicit EnsembleAccumulator(AccLayout layout = {}) : layout_(layout) {}
  /// Add one run (ignored unless status is ok). Grows the epoch axis as needed. While the
  /// accumulator is empty it takes its layout from the run's records (their error and
  /// block_nees sizes); later runs must match it (else std::invalid_argument).
  void add(const RunResult& run);

  const AccLayout& layout() const { return layout_; }
  int width() const { return layout_.width(); }
  int epochs() const { return static_cast<int>(data_.size() / static_cast<std::size_t>(width())); }
  /// Number of ok runs added.
  std::int64_t runs() const { return runs_; }
  double at(int epoch, int column) const {
    return data_[static_cast<std::size_t>(epoch) * static_cast<std::size_t>(width()) + static_cast<std::size_t>(column)];
  }
  /// RMS of column block `mean_col`/`m2_col` component j at `epoch`: sqrt(mean^2 + M2/n).
  double rms(int epoch, int mean_col, int m2_col, int j) const;
  /// Sample standard deviation sqrt(M2/(n-1)) (NaN for n < 2).
  double std_dev(int epoch, int m2_col, int j) const;

  const std::vector<double>& raw() const { return data_; }
  /// Restore from a stored state (raw() of an accumulator of `layout` that had `runs` ok runs).
  void restore(std::vector<double> raw, std::int64_t runs, AccLayout layout = {});

 private:
  AccLayout layout_;
  std::vector<double> data_;
  std::int64_t runs_ = 0;
};

/// The named per-epoch statistics of `stats/` (SCHEMA.md) over `epochs` epochs, derived from an
/// accumulator: the writer stores them, and a reader rebuilds them from the accumulator slot of
/// the last completed run when a killed writer left the named datasets behind. Epochs the
/// accumulator has not reached have count 0, NaN means and zero sums. Row-major [E][w].
struct NamedStatistics {
  std::vector<std::int64_t> count, nis_dof_sum;                          ///< [E]
  std::vector<double> error_mean, error_rms, error_std, variance_mean;   ///< [E][layout nx]
  std::vector<double> nees_mean, nis_mean, nis_sum, horizontal_rms;      ///< [E]
  std::vector<double> nees_block_mean;                                   ///< [E][layout nb]
  std::vector<double> ned_mean, ned_rms, ned_std;                        ///< [E][kNedComponents]
};
NamedStatistics named_statistics(const EnsembleAccumulator& acc, std::size_t epochs);

}  // namespace navmc::mc
