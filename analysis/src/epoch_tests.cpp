// ANEES, block NEES and pooled NIS per epoch from a cell's stored statistics: the stored epoch
// means fed to the core's one implementation of the tests (navmc/run/ensemble_consistency.hpp).
#include "cell_parts.hpp"

#include "navmc/analysis/hard_tests.hpp"

namespace navmc::analysis::detail {

EpochSeriesTest nees_series(const CellStats& st, const CellInfo& cell, int block, double alpha) {
  std::vector<EpochMean> epochs(static_cast<std::size_t>(st.epochs()));
  const auto bw = static_cast<std::size_t>(st.block_width);
  for (std::size_t k = 0; k < epochs.size(); ++k)
    epochs[k] = {st.time[k], st.count[k],
                 block < 0 ? st.nees_mean[k] : st.nees_block_mean[k * bw + static_cast<std::size_t>(block)]};
  if (block < 0) return ensemble_mean_test(nees_test_name(-1, cell.n_states), cell.n_states, epochs, alpha);
  const int dof = static_cast<int>(cell.nees_block_dof.at(static_cast<std::size_t>(block)));
  return ensemble_mean_test(block_nees_test_name(cell, block), dof, epochs, alpha);
}

EpochSeriesTest nis_series(const CellStats& st, double alpha) {
  std::vector<EpochPooled> epochs(static_cast<std::size_t>(st.epochs()));
  for (std::size_t k = 0; k < epochs.size(); ++k) epochs[k] = {st.time[k], st.nis_sum[k], st.nis_dof_sum[k]};
  return ensemble_pooled_test(kNisTestName, epochs, alpha);
}

void pooled_nis(const CellStats& st, double alpha, CellAnalysis& a) {
  double total = 0.0;
  a.pooled_nis_dof = 0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(st.epochs()); ++k) {
    total += st.nis_sum[k];
    a.pooled_nis_dof += st.nis_dof_sum[k];
  }
  a.pooled_nis = kNaN;
  if (a.pooled_nis_dof > 0) {
    a.pooled_nis = total / static_cast<double>(a.pooled_nis_dof);
    a.pooled_nis_band = pooled_chi_square_band(a.pooled_nis_dof, alpha);
  }
}

}  // namespace navmc::analysis::detail
