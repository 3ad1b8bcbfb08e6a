// Per-epoch statistics of a cell's completed ok runs. The writer stores them twice (SCHEMA.md,
// `stats/`): as named datasets, written when a cell completes or a campaign stops cleanly, and
// as the Welford accumulator, written after every run. After a SIGKILL only the accumulator
// slot of the last completed run is current, so the named datasets are used only when they
// describe every completed ok run.
#include "cell_parts.hpp"

#include "navmc/montecarlo/accumulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace navmc::analysis::detail {
namespace {

// The named datasets' content, rebuilt from the accumulator by the writer's own function.
void from_accumulator(const mc::EnsembleAccumulator& acc, CellStats& s) {
  mc::NamedStatistics n = mc::named_statistics(acc, s.time.size());
  s.count = std::move(n.count);
  s.nis_dof_sum = std::move(n.nis_dof_sum);
  s.nis_sum = std::move(n.nis_sum);
  s.error_mean = std::move(n.error_mean);
  s.error_rms = std::move(n.error_rms);
  s.error_std = std::move(n.error_std);
  s.variance_mean = std::move(n.variance_mean);
  s.nees_mean = std::move(n.nees_mean);
  s.nees_block_mean = std::move(n.nees_block_mean);
  s.ned_mean = std::move(n.ned_mean);
  s.ned_rms = std::move(n.ned_rms);
  s.horizontal_rms = std::move(n.horizontal_rms);
}

}  // namespace

CellStats completed_run_stats(const CampaignFile& file, const CellInfo& cell, const std::vector<int>& status,
                              long long statistics_runs, std::string& source) {
  CellStats st = file.stats(cell);
  // Completed runs are a prefix 0..done-1 (SCHEMA.md); run_status() gives -1 for the others.
  const long long done = std::count_if(status.begin(), status.end(), [](int s) { return s >= 0; });
  const long long ok = statistics_runs;
  const long long named = st.count.empty() ? 0 : *std::max_element(st.count.begin(), st.count.end());
  if (named == ok) {
    source = "stats/";
    return st;
  }
  const std::string where = fmt::format("{}: cell `{}`", file.path(), cell.name);
  const AccumulatorSlots slots = file.accumulator(cell);
  const std::vector<double>& last = slots.last_run;
  const std::vector<double>& raw = slots.values;
  const std::size_t slot = static_cast<std::size_t>((done - 1) % 2);
  if (done == 0 || last.size() != 2 || last[slot] != static_cast<double>(done - 1))
    throw AnalysisInputError(fmt::format(
        "{}: the statistics match neither the {} completed runs (stats/count has {} ok runs, expected {}) "
        "nor does the accumulator slot of the last completed run (the file is damaged)",
        where, done, named, ok));
  // The columns follow the cell's recorded layout (mc::AccLayout of its widths).
  const mc::AccLayout layout{cell.width, cell.block_width};
  const auto width = static_cast<std::size_t>(layout.width());
  const std::size_t rows = raw.size() / (2 * width);
  if (rows == 0 || rows * 2 * width != raw.size())
    throw AnalysisInputError(where + ": stats/accumulator is not [2, epochs, " + std::to_string(width) + "]");
  const auto first = raw.begin() + static_cast<std::ptrdiff_t>(slot * rows * width);
  mc::EnsembleAccumulator acc;
  acc.restore(std::vector<double>(first, first + static_cast<std::ptrdiff_t>(rows * width)), ok, layout);
  if (std::llround(acc.at(0, mc::kAccCount)) != ok)
    throw AnalysisInputError(fmt::format("{}: the accumulator of run {} counts {} ok runs, the run table {}",
                                         where, done - 1, acc.at(0, mc::kAccCount), ok));
  from_accumulator(acc, st);
  source = "stats/accumulator (the named statistics lag the completed runs: the writer was killed)";
  return st;
}

}  // namespace navmc::analysis::detail
