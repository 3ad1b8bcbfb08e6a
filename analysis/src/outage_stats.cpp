// Outage statistics: horizontal / vertical error at the end of the GPS outage (median, 95 %,
// 99 % with order-statistic CIs, CEP), time to exceed horizontal thresholds during the outage,
// and reconvergence of the ensemble RMS after GPS returns.
#include "cell_parts.hpp"

#include <algorithm>
#include <cmath>

namespace navmc::analysis::detail {
namespace {

// Value at an order-statistic rank with +inf for censored entries (nearest rank, ceil(pN)).
double censored_percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t rank =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))));
  return v[std::min(rank, v.size()) - 1];
}

}  // namespace

OutagePass::OutagePass(const CellInfo& cell, const std::vector<double>& time, const AnalysisOptions& opt,
                       std::vector<double>& run_outage_end_horizontal)
    : exceed(opt.thresholds_m.size()), time_(time), opt_(opt), run_end_h_(run_outage_end_horizontal) {
  has_outage_ = cell.outage(start, end);
  // Times to exceed and the pre-outage reference need the whole outage inside the window.
  if (has_outage_ && opt.from_s && *opt.from_s > start) has_outage_ = false;
  k_end = has_outage_ ? last_before(time, end) : -1;
}

void OutagePass::add(int run, const RunHistory& h, int epochs) {
  if (!has_outage_ || k_end < 0 || k_end >= epochs) return;
  std::vector<double> hz(static_cast<std::size_t>(epochs));
  for (std::size_t k = 0; k < hz.size(); ++k) hz[k] = std::hypot(h.pos_ned[k * 3], h.pos_ned[k * 3 + 1]);
  const std::size_t kk = static_cast<std::size_t>(k_end);
  end_h.push_back(hz[kk]);
  end_v.push_back(std::abs(h.pos_ned[kk * 3 + 2]));
  run_end_h_[static_cast<std::size_t>(run)] = hz[kk];
  const std::vector<double> t(time_.begin(), time_.begin() + epochs);
  for (std::size_t i = 0; i < opt_.thresholds_m.size(); ++i) {
    const double x = first_exceedance(t, hz, start, end, opt_.thresholds_m[i]);
    exceed[i].push_back(std::isnan(x) ? kInf : x);
  }
}

OutageSummary outage_summary(const OutagePass& pass, const CellStats& st, const AnalysisOptions& opt) {
  OutageSummary os;
  if (!pass.active()) return os;
  os.start = pass.start;
  os.end = pass.end;
  os.length = pass.end - pass.start;
  os.t_end_epoch = pass.k_end >= 0 ? st.time[static_cast<std::size_t>(pass.k_end)] : kNaN;
  os.reconvergence_time = reconvergence_time(st.time, st.horizontal_rms, pass.start, pass.end,
                                             opt.reconvergence_window, opt.reconvergence_factor,
                                             opt.reconvergence_hold);
  double ref = 0.0;
  int nref = 0;
  for (std::size_t k = 0; k < st.time.size(); ++k)
    if (st.time[k] >= pass.start - opt.reconvergence_window && st.time[k] < pass.start) {
      ref += st.horizontal_rms[k];
      ++nref;
    }
  os.pre_outage_rms = nref ? ref / nref : kNaN;
  if (pass.end_h.empty()) return os;
  os.available = true;
  os.horizontal = summarize(pass.end_h, 0.05);
  os.vertical = summarize(pass.end_v, 0.05);
  os.cep = os.horizontal.p50;
  for (std::size_t i = 0; i < opt.thresholds_m.size(); ++i) {
    ThresholdStat ts;
    ts.threshold_m = opt.thresholds_m[i];
    ts.runs = static_cast<long long>(pass.exceed[i].size());
    for (double x : pass.exceed[i]) ts.exceeded += std::isfinite(x);
    ts.fraction_ci = wilson_interval(ts.exceeded, ts.runs, 0.05);
    ts.median_time = censored_percentile(pass.exceed[i], 0.5);
    ts.p95_time = censored_percentile(pass.exceed[i], 0.95);
    os.thresholds.push_back(ts);
  }
  return os;
}

}  // namespace navmc::analysis::detail
