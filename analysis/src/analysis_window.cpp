// The analysis window (`--from-s T0`): every statistic of a cell is formed over the record epochs
// with t >= T0. The window is applied where the data enter the analysis (the per-epoch
// statistics and each run's histories), so every test, table and series downstream sees only
// the window without knowing about it.
#include "cell_parts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace navmc::analysis::detail {
namespace {

// Drop the first k0 rows of a row-major [epochs][width] vector (width from its size).
template <typename T>
void drop_rows(std::vector<T>& v, std::size_t epochs, std::size_t k0) {
  if (v.empty() || epochs == 0 || v.size() % epochs != 0) return;
  const std::size_t width = v.size() / epochs;
  v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(k0, epochs) * width));
}

}  // namespace

int window_first_epoch(const CampaignFile& file, const CellInfo& cell, const std::vector<double>& time,
                       const AnalysisOptions& opt) {
  if (!opt.from_s || time.empty()) return 0;
  const double t0 = *opt.from_s;
  if (!(std::isfinite(t0) && t0 >= 0.0))
    throw AnalysisInputError(fmt::format("--from-s must be a finite time >= 0 (s since run start), got {}", t0));
  const auto it = std::lower_bound(time.begin(), time.end(), t0);
  if (it == time.end())
    throw AnalysisInputError(fmt::format("--from-s {:g} s is beyond the last record epoch ({:g} s) of cell `{}` in {}",
                                         t0, time.back(), cell.name, file.path()));
  return static_cast<int>(it - time.begin());
}

void drop_epochs(CellStats& st, int k0) {
  if (k0 <= 0) return;
  const std::size_t E = st.time.size(), k = static_cast<std::size_t>(k0);
  drop_rows(st.count, E, k);
  for (std::vector<double>* v : {&st.error_mean, &st.error_std, &st.error_rms, &st.variance_mean, &st.nees_mean,
                                 &st.nees_block_mean, &st.nis_sum, &st.ned_rms, &st.ned_mean, &st.horizontal_rms})
    drop_rows(*v, E, k);
  drop_rows(st.nis_dof_sum, E, k);
  drop_rows(st.time, E, k);
}

void drop_epochs(RunHistory& h, int k0) {
  if (k0 <= 0 || h.epochs <= 0) return;
  const std::size_t E = static_cast<std::size_t>(h.epochs), k = static_cast<std::size_t>(k0);
  for (std::vector<double>* v : {&h.error, &h.sigma, &h.nees, &h.nees_block, &h.nis, &h.pos_ned, &h.vel_ned,
                                 &h.att_rpy_deg, &h.att_ned_deg})
    drop_rows(*v, E, k);
  drop_rows(h.nis_dof, E, k);
  // The innovation rows stay; the offsets are absolute, so dropping epochs drops their rows.
  drop_rows(h.innovation_offset, E, k);
  drop_rows(h.innovation_count, E, k);
  h.epochs = static_cast<int>(E - std::min(k, E));
}

RunHistory read_window(const CampaignFile& file, const CellInfo& cell, int run, const RunFields& fields, int k0) {
  RunHistory h = file.read_run(cell, run, fields);
  drop_epochs(h, k0);
  return h;
}

}  // namespace navmc::analysis::detail
