// analyze_cell: one read of each ok run feeds every per-run statistic (cell_parts.hpp), then
// the tests are evaluated at the significance the cell's hard-test plan assigns them; and the
// paired comparisons between cells.
#include "navmc/analysis/cell_analysis.hpp"

#include "cell_parts.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <set>

namespace navmc::analysis {
namespace {

using namespace detail;

void count_runs(const std::vector<int>& status, CellAnalysis& a) {
  for (int s : status) {
    a.n_ok += s == 0;
    a.n_diverged += s == 1;
    a.n_failed += s == 2;
    a.n_not_run += s < 0 || s > 2;
    a.n_done += s >= 0;
  }
}

// The per-run passes over the ok runs' histories (one read per run).
struct RunPasses {
  std::unique_ptr<AccuracyPass> accuracy;
  std::unique_ptr<StateRatioPass> ratio;
  std::unique_ptr<MsePass> mse;
  std::unique_ptr<RecordWhitenessPass> whiteness;
  std::unique_ptr<OutagePass> outage;
};

// RMS horizontal error over the window's epochs (the definition of run_rms_horizontal_error_m,
// results_file.hpp, restricted to the window).
double rms_horizontal(const RunHistory& h, int epochs) {
  double sum2 = 0.0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(epochs); ++k)
    sum2 += h.pos_ned[k * 3] * h.pos_ned[k * 3] + h.pos_ned[k * 3 + 1] * h.pos_ned[k * 3 + 1];
  return epochs > 0 ? std::sqrt(sum2 / epochs) : kNaN;
}

RunPasses read_runs(const CampaignFile& file, const CellInfo& cell, const std::vector<int>& ok,
                    const CellStats& st, const AnalysisOptions& opt, CellAnalysis& a) {
  RunPasses p;
  const int E = st.epochs();
  p.outage = std::make_unique<OutagePass>(cell, st.time, opt, a.run_outage_end_horizontal);
  if (!a.histories) return p;
  p.accuracy = std::make_unique<AccuracyPass>(cell, st.time, static_cast<int>(a.phases.size()));
  p.ratio = std::make_unique<StateRatioPass>(E, cell.n_states, cell.width);
  p.mse = std::make_unique<MsePass>(E, cell.n_states);
  if (cell.has_innovations) p.whiteness = std::make_unique<RecordWhitenessPass>(opt.max_lag);
  RunFields fields;
  fields.innovations = cell.has_innovations;
  for (int r : ok) {
    const RunHistory h = read_window(file, cell, r, fields, a.window_first_epoch);
    const int K = std::min(h.epochs, E);
    if (a.window_first_epoch > 0) a.run_rms_horizontal[static_cast<std::size_t>(r)] = rms_horizontal(h, K);
    p.accuracy->add(h, K);
    p.ratio->add(h, K);
    p.mse->add(h, K);
    p.outage->add(r, h, K);
    if (p.whiteness) p.whiteness->add(h);
  }
  return p;
}

}  // namespace

CellAnalysis analyze_cell(const CampaignFile& file, const CellInfo& cell, const AnalysisOptions& opt) {
  CellAnalysis a;
  a.info = cell;
  a.matched = is_matched_model(file, cell, opt, a.matched_reason);
  a.phases = phase_names(cell);
  const std::vector<int> status = file.run_status(cell);
  count_runs(status, a);
  const std::vector<int> large = file.run_large_error(cell);
  for (std::size_t i = 0; i < status.size() && i < large.size(); ++i) a.n_large_error += status[i] == 0 && large[i] != 0;
  // Every ensemble statistic below is over these runs (large-error runs included unless the
  // campaign excluded them), the same set as the writer's stats/.
  const std::vector<int> ok = file.statistics_runs(cell);
  a.n_statistics = static_cast<int>(ok.size());
  CellStats st = completed_run_stats(file, cell, status, a.n_statistics, a.stats_source);
  a.window_first_epoch = window_first_epoch(file, cell, st.time, opt);
  drop_epochs(st, a.window_first_epoch);
  if (!st.time.empty()) a.window_start = st.time.front();
  a.time = st.time;
  a.horizontal_rms = st.horizontal_rms;
  a.run_rms_horizontal.assign(static_cast<std::size_t>(cell.runs), kNaN);
  a.run_outage_end_horizontal.assign(static_cast<std::size_t>(cell.runs), kNaN);
  if (a.window_first_epoch == 0) {
    const std::vector<double> rms = file.run_scalar(cell, "run_rms_horizontal_error_m");
    for (int r : ok)
      if (static_cast<std::size_t>(r) < rms.size())
        a.run_rms_horizontal[static_cast<std::size_t>(r)] = rms[static_cast<std::size_t>(r)];
  }
  a.histories = cell.has_histories && !ok.empty();
  if (!cell.has_histories) a.histories_missing = "needs per-run histories (campaign written with store = \"summary\")";
  else if (ok.empty())
    a.histories_missing = a.n_excluded() > 0
                              ? fmt::format("needs runs in the statistics ({} ok runs, all excluded as large errors)", a.n_ok)
                              : fmt::format("needs ok runs ({} of {} runs done, none ok)", a.n_done, cell.runs);

  const RunPasses passes = read_runs(file, cell, ok, st, opt, a);
  std::array<WhitenessSums, kWhitenessKinds> sums{};
  if (cell.has_gps_whiteness && !ok.empty()) sums = file.gps_whiteness(cell, ok);
  std::array<long long, 3> samples{};
  for (std::size_t m = 0; m < 3; ++m)
    samples[m] = cell.has_gps_whiteness ? sums[m].sq_count : passes.whiteness ? passes.whiteness->acc[m].samples() : 0;
  a.plan = plan_hard_tests(cell, samples, opt.alpha);
  const double alpha = a.plan.alpha_test;

  a.anees = nees_series(st, cell, -1, alpha);
  // Every block of the cell's layout, in plan_hard_tests' order.
  for (int b = 0; b < static_cast<int>(cell.nees_blocks.size()); ++b) a.blocks.push_back(nees_series(st, cell, b, alpha));
  a.nis = nis_series(st, alpha);
  a.nis_available = cell.coupling != "ins-only" && a.nis.evaluated();
  pooled_nis(st, alpha, a);
  if (passes.accuracy) a.accuracy = passes.accuracy->rows();
  const std::vector<Checkpoint> cps = checkpoints(cell, st.time);
  a.states = state_checks(st, passes.ratio.get(), cell, cps, alpha);
  if (passes.whiteness) a.whiteness = record_whiteness(*passes.whiteness, cell.record_interval, opt.max_lag, alpha);
  // The GPS-epoch sums are over whole runs: a window that drops epochs cannot use them.
  a.whiteness_gps_epochs = cell.has_gps_whiteness && a.window_first_epoch == 0;
  if (a.whiteness_gps_epochs && !ok.empty()) a.gps_whiteness = gps_whiteness(sums, cell.gps_rate_hz, alpha);
  a.credibility = credibility_check(file, cell, a.window_first_epoch, ok, st, passes.mse.get(), cps, opt, alpha,
                                    a.histories_missing);
  a.outage = outage_summary(*passes.outage, st, opt);
  a.verdict = cell_verdict(a);
  return a;
}

std::vector<CellComparison> compare_cells(const std::vector<CellAnalysis>& cells, double alpha) {
  std::vector<CellComparison> out;
  const std::set<std::string> compared = {"coupling", "imu_grade", "outage_s"};
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (std::size_t j = i + 1; j < cells.size(); ++j) {
      const CellInfo& A = cells[i].info;
      const CellInfo& B = cells[j].info;
      if (A.factors != B.factors) continue;
      int differ = 0;
      std::string key, la, lb;
      for (std::size_t f = 0; f < A.factors.size(); ++f)
        if (A.factor_values[f] != B.factor_values[f]) {
          ++differ;
          key = A.factors[f];
          la = A.factor_values[f];
          lb = B.factor_values[f];
        }
      if (differ != 1 || !compared.count(key)) continue;
      auto add = [&](const char* metric, const std::vector<double>& a, const std::vector<double>& b) {
        const std::size_t m = std::min(a.size(), b.size());
        std::size_t pairs = 0;
        for (std::size_t r = 0; r < m; ++r) pairs += std::isfinite(a[r]) && std::isfinite(b[r]);
        if (pairs < 2) return;
        out.push_back({key, A.name, B.name, la, lb, metric,
                       paired_difference(std::span(a.data(), m), std::span(b.data(), m), alpha)});
      };
      add("rms_horizontal_m", cells[i].run_rms_horizontal, cells[j].run_rms_horizontal);
      add("outage_end_horizontal_m", cells[i].run_outage_end_horizontal, cells[j].run_outage_end_horizontal);
    }
  return out;
}

}  // namespace navmc::analysis
