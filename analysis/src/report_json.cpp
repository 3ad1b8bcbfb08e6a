// summary.json: every number of the report, for scripts (analysis/plots/navmc_plots.py,
// scripts/paper_table.py). Non-finite numbers are written as null (nlohmann/json's rule).
#include "report_parts.hpp"

#include "navmc/analysis/lincov_comparison.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include <fstream>

namespace navmc::analysis::detail {
namespace {

using Json = nlohmann::ordered_json;

Json band(const ChiSquareBand& b) { return Json::array({b.lo, b.hi}); }

Json series(const EpochSeriesTest& s) {
  Json j;
  j["name"] = s.name;
  j["dof"] = s.dof;
  j["epochs"] = s.epochs;
  j["outside"] = s.outside;
  j["above"] = s.above;
  j["below"] = s.below;
  j["fraction_inside_95"] = s.fraction_inside_95;
  j["mean"] = s.mean_value;
  j["bonferroni_band"] = s.per_epoch.empty() ? Json::array({nullptr, nullptr}) : band(s.per_epoch.front().band);
  const CriticalEpoch& c = s.critical;
  j["critical_epoch"] = {{"t_s", c.t}, {"value", c.value}, {"ratio", c.ratio}, {"edge", to_string(c.edge)},
                         {"outside", s.outside > 0}};
  j["verdict"] = to_string(verdict_of(s));
  j["passed"] = s.passed();
  std::vector<double> t, v, lo, hi;
  for (const EpochConsistency& e : s.per_epoch) {
    t.push_back(e.t);
    v.push_back(e.value);
    lo.push_back(e.band.lo);
    hi.push_back(e.band.hi);
  }
  j["t_s"] = t;
  j["value"] = v;
  j["lo"] = lo;
  j["hi"] = hi;
  return j;
}

Json distribution(const DistributionSummary& d) {
  return {{"n", d.n},     {"mean", d.mean}, {"rms", d.rms},     {"max", d.max},
          {"p50", d.p50}, {"p95", d.p95},   {"p99", d.p99},     {"p50_ci95", Json::array({d.p50_ci.lower, d.p50_ci.upper})},
          {"p95_ci95", Json::array({d.p95_ci.lower, d.p95_ci.upper})},
          {"p99_ci95", Json::array({d.p99_ci.lower, d.p99_ci.upper})}};
}

Json whiteness(const std::vector<WhitenessSummary>& ws, bool hard) {
  Json arr = Json::array();
  for (const WhitenessSummary& w : ws) {
    Json j;
    j["kind"] = w.kind;
    j["available"] = w.available;
    j["samples"] = w.samples;
    if (!w.gps_epochs) j["arcs"] = w.arcs;
    j["lag_unit"] = w.gps_epochs ? "GPS epochs" : "record epochs";
    j["lag_interval_s"] = w.lag_interval_s;
    j["hard_test"] = hard;
    if (w.available) {
      std::vector<double> lags, lag_s;
      for (std::size_t l = 0; l < w.result.rho.size(); ++l) {
        lags.push_back(static_cast<double>(l + 1));
        lag_s.push_back(static_cast<double>(l + 1) * w.lag_interval_s);
      }
      j["lags"] = lags;
      j["lags_s"] = lag_s;
      j["pairs"] = w.result.pairs;
      j["rho"] = w.result.rho;
      j["bound"] = w.result.bound;
      j["z"] = w.result.z;
      j["worst_lag"] = w.result.worst_lag;
      j["worst_lag_s"] = w.result.worst_lag * w.lag_interval_s;
      j["worst_ratio"] = w.result.worst_ratio;
      j["passed"] = w.result.passed;
      j["portmanteau_q"] = w.portmanteau_q;
      j["portmanteau_critical"] = w.portmanteau_critical;
    }
    arr.push_back(std::move(j));
  }
  return arr;
}

Json states(const std::vector<StateConsistency>& ss) {
  Json arr = Json::array();
  for (const StateConsistency& s : ss) {
    Json checks = Json::array();
    for (const StateCheck& c : s.checks)
      checks.push_back({{"checkpoint", c.checkpoint}, {"t_s", c.t}, {"variance_ratio", c.ratio.normalized},
                        {"raw_variance_ratio", c.ratio.raw}, {"band", band(c.ratio.band)},
                        {"verdict", to_string(c.ratio.verdict)}, {"mean_error", c.ttest.mean}, {"t", c.ttest.t},
                        {"t_critical", c.ttest.critical}, {"t_passed", c.ttest.passed}});
    arr.push_back({{"name", s.name}, {"unit", s.unit}, {"mean_normalized_variance_ratio", s.mean_normalized_ratio},
                   {"mean_raw_variance_ratio", s.mean_raw_ratio}, {"sigma_reduction", s.sigma_reduction},
                   {"weakly_observable", s.weakly_observable}, {"ratio_verdict", to_string(s.ratio_verdict)},
                   {"ratio_passed", s.ratio_passed}, {"t_passed", s.t_passed}, {"checks", checks}});
  }
  return arr;
}

Json credibility(const CredibilitySummary& cr) {
  Json j;
  j["available"] = cr.available;
  j["verdict"] = to_string(cr.verdict);
  j["passed"] = cr.passed;
  if (!cr.why_not.empty()) j["why_not"] = cr.why_not;
  if (!cr.available) return j;
  j["mean_ii_db"] = cr.mean_ii;
  j["mean_nci_db"] = cr.mean_nci;
  j["null_ii_mean"] = cr.null.ii_mean;
  j["null_ii_sd"] = cr.null.ii_sd;
  j["null_nci_mean"] = cr.null.nci_mean;
  j["null_nci_sd"] = cr.null.nci_sd;
  j["null_replicates"] = cr.null.replicates;
  j["t_s"] = cr.t;
  j["ii_db"] = cr.ii;
  j["nci_db"] = cr.nci;
  Json checks = Json::array();
  for (const CredibilityCheck& c : cr.checks)
    checks.push_back({{"checkpoint", c.checkpoint}, {"t_s", c.t}, {"ii_db", c.value.ii_db}, {"nci_db", c.value.nci_db},
                      {"ii_band", band(c.ii_band)}, {"nci_upper", c.nci_upper}, {"passed", c.passed}});
  j["checks"] = checks;
  return j;
}

Json outage(const OutageSummary& o) {
  Json j;
  j["available"] = o.available;
  if (o.length > 0) {
    j["start_s"] = o.start;
    j["end_s"] = o.end;
    j["length_s"] = o.length;
    j["end_epoch_s"] = o.t_end_epoch;
    j["reconvergence_time_s"] = o.reconvergence_time;
    j["pre_outage_rms_horizontal_m"] = o.pre_outage_rms;
  }
  if (!o.available) return j;
  j["horizontal_m"] = distribution(o.horizontal);
  j["vertical_m"] = distribution(o.vertical);
  j["cep_m"] = o.cep;
  Json th = Json::array();
  for (const ThresholdStat& t : o.thresholds)
    th.push_back({{"threshold_m", t.threshold_m}, {"exceeded", t.exceeded}, {"runs", t.runs},
                  {"fraction_ci95", band(t.fraction_ci)}, {"median_time_s", t.median_time},
                  {"p95_time_s", t.p95_time}});
  j["thresholds"] = th;
  return j;
}

Json verdict(const CellAnalysis& a) {
  const CellVerdict& v = a.verdict;
  Json tests = Json::array();
  for (const HardTestResult& t : v.tests)
    tests.push_back({{"name", t.name}, {"outcome", to_string(t.outcome)}, {"direction", to_string(t.direction)},
                     {"detail", t.detail}});
  Json failures = Json::array();
  for (const Failure& f : v.failures) failures.push_back({{"test", f.test}, {"detail", f.detail}});
  return {{"outcome", to_string(v.outcome)}, {"enforced", a.matched}, {"summary", v.summary},
          {"hard_tests", a.plan.count()}, {"alpha_cell", a.plan.alpha_cell}, {"alpha_per_test", a.plan.alpha_test},
          {"failed", v.failed}, {"no_verdict", v.no_verdict}, {"tests", tests}, {"failures", failures}};
}

Json cell(const CellAnalysis& a) {
  Json j;
  j["name"] = a.info.name;
  j["group"] = a.info.group;
  j["index"] = a.info.index;
  j["n_states"] = a.info.n_states;
  j["coupling"] = a.info.coupling;
  j["imu_grade"] = a.info.imu_grade;
  j["filter_imu_grade"] = a.info.filter_imu_grade;
  j["r_scale"] = a.info.r_scale;
  j["q_scale"] = a.info.q_scale;
  Json factors = Json::object();
  for (std::size_t f = 0; f < a.info.factors.size(); ++f) factors[a.info.factors[f]] = a.info.factor_values[f];
  j["factors"] = factors;
  double os = 0.0, oe = 0.0;
  if (a.info.outage(os, oe)) j["outage_window_s"] = Json::array({os, oe});
  j["window_first_epoch_s"] = a.window_start;
  j["runs"] = a.info.runs;
  j["done"] = a.n_done;
  j["ok"] = a.n_ok;
  j["large_error"] = a.n_large_error;
  j["excluded_large_error"] = a.n_excluded();
  j["statistics_runs"] = a.n_statistics;
  if (std::isfinite(a.info.large_error_position)) j["large_error_position_m"] = a.info.large_error_position;
  j["diverged"] = a.n_diverged;
  j["failed"] = a.n_failed;
  j["matched_model"] = a.matched;
  j["matched_reason"] = a.matched_reason;
  j["verdict"] = verdict(a);
  j["statistics_source"] = a.stats_source;
  j["histories"] = a.histories;
  if (!a.histories_missing.empty()) j["histories_missing"] = a.histories_missing;
  j["phases"] = a.phases;
  Json acc = Json::array();
  for (const AccuracyRow& r : a.accuracy) {
    std::vector<double> rms, p95;
    for (const AccuracyCell& c : r.phases) {
      rms.push_back(c.rms);
      p95.push_back(c.p95);
    }
    acc.push_back({{"group", r.group}, {"quantity", r.quantity}, {"unit", r.unit}, {"rms", rms}, {"p95", p95}});
  }
  j["accuracy"] = acc;
  // The NED small-angle attitude rows of `accuracy` need the att_error_ned_deg histories.
  j["att_error_ned"] = a.info.has_att_error_ned ? "stored" : "not stored";
  j["anees"] = series(a.anees);
  Json blocks = Json::array();
  for (const EpochSeriesTest& b : a.blocks) blocks.push_back(series(b));
  j["block_nees"] = blocks;
  if (a.nis_available) j["nis"] = series(a.nis);
  j["pooled_nis"] = a.pooled_nis;
  j["pooled_nis_dof"] = a.pooled_nis_dof;
  j["pooled_nis_band"] = band(a.pooled_nis_band);
  j["whiteness"] = whiteness(a.whiteness, a.gps_whiteness.empty());
  j["gps_whiteness"] = whiteness(a.gps_whiteness, true);
  j["trajectory_runs"] = a.info.trajectory_runs;
  j["states"] = states(a.states);
  j["credibility"] = credibility(a.credibility);
  j["outage"] = outage(a.outage);
  j["time_s"] = a.time;
  j["horizontal_rms_m"] = a.horizontal_rms;
  return j;
}

// The cell's ensemble against its LinCov prediction (null without `[output] lincov`).
Json lincov_json(const LinCovComparison& c) {
  if (!c.group) return nullptr;
  Json j;
  j["outcome"] = lincov_outcome(c);
  if (!c.unsupported.empty()) j["unsupported"] = c.unsupported;
  if (!c.present) return j;
  j["runs"] = c.runs;
  j["alpha_family"] = c.alpha;
  j["ratio_band"] = Json::array({c.band_lo, c.band_hi});
  j["tests"] = c.tests;
  // Which band the values were tested against: the non-central one where LinCov's mean is non-zero.
  j["band"] = c.non_central_tests == 0 ? "central" : c.non_central_tests == c.tests ? "non-central" : "mixed";
  j["non_central_tests"] = c.non_central_tests;
  j["outside"] = c.outside;
  j["filter_sigma_outside"] = c.filter_outside;
  j["components"] = kNedComponentNames;
  Json blocks = Json::array();
  for (const LinCovBlock& b : c.blocks)
    blocks.push_back({{"t_s", Json::array({b.t0, b.t1})}, {"ratio_min", b.ratio_min}, {"ratio_max", b.ratio_max},
                      {"outside", b.outside}, {"non_central", b.non_central}});
  j["blocks"] = blocks;
  return j;
}

Json header(const ReportContext& ctx) {
  const CampaignFile& f = ctx.file;
  Json j;
  j["file"] = f.path();
  j["format_version"] = fmt::format("{}.{}", f.format_version()[0], f.format_version()[1]);
  j["campaign"] = f.root_string("campaign_name");
  j["navmc_version"] = f.root_string("navmc_version");
  j["git_revision"] = f.root_string("git_revision");
  j["store"] = f.root_string("store");
  Json cells = Json::array();
  for (const CellProgress& c : ctx.state.cells) cells.push_back({{"name", c.name}, {"done", c.done}, {"runs", c.runs}});
  j["file_state"] = {{"state", ctx.state.state},       {"complete", ctx.state.complete},
                     {"runs_done", ctx.state.runs_done}, {"runs_total", ctx.state.runs_total},
                     {"cells", cells},                   {"notice", incomplete_notice(ctx.state, f.path())}};
  j["alpha"] = ctx.opt.alpha;
  // The analysis window: null = the whole run.
  j["from_s"] = ctx.opt.from_s ? Json(*ctx.opt.from_s) : Json(nullptr);
  j["from_s_definition"] = "every statistic, verdict and figure is over the record epochs with t >= from_s (s since "
                           "run start); null = the whole run";
  j["alpha_definition"] = "family-wise false-alarm probability of one cell, split equally over its hard tests "
                          "(verdict.alpha_per_test); each test splits its share over its own family";
  j["whiteness_lags"] = ctx.opt.max_lag;
  j["nees_convention"] = "ANEES = mean NEES over ok runs, expected value n (not divided by n)";
  j["verdict_convention"] =
      "optimistic = statistic above its band (filter overconfident); pessimistic = below; no verdict = could not "
      "be evaluated (never a pass)";
  j["critical_epoch_definition"] =
      "the tested epoch farthest beyond its band edge when any is outside, else the one nearest to a band edge "
      "(smallest log margin); ratio = value / that edge";
  j["reconvergence_definition"] = fmt::format(
      "first time after GPS returns at which the ensemble RMS horizontal error stays at or below {} x its mean over "
      "the {} s before the outage for {} s; reported relative to the end of the outage",
      ctx.opt.reconvergence_factor, ctx.opt.reconvergence_window, ctx.opt.reconvergence_hold);
  j["plot_cell"] = ctx.plot_cell;
  j["plot_run"] = ctx.ro.plot_run;
  return j;
}

}  // namespace

void write_summary_json(const ReportContext& ctx, const std::string& path) {
  Json j = header(ctx);
  Json cells = Json::array();
  for (const CellAnalysis& a : ctx.cells) {
    Json cj = cell(a);
    cj["lincov"] = lincov_json(compare_with_lincov(ctx.file, a.info, ctx.opt.alpha, ctx.opt.from_s));
    cells.push_back(std::move(cj));
  }
  j["cells"] = cells;
  Json comps = Json::array();
  for (const CellComparison& c : ctx.comparisons)
    comps.push_back({{"factor", c.factor}, {"cell_a", c.cell_a}, {"cell_b", c.cell_b}, {"level_a", c.level_a},
                     {"level_b", c.level_b}, {"metric", c.metric}, {"n", c.diff.n}, {"mean_a", c.diff.mean_a},
                     {"mean_b", c.diff.mean_b}, {"mean_diff", c.diff.mean_diff},
                     {"ci95", Json::array({c.diff.ci_lo, c.diff.ci_hi})}, {"fraction_a_lower", c.diff.frac_a_lower},
                     {"fraction_ci95", Json::array({c.diff.frac_lo, c.diff.frac_hi})},
                     {"significant", c.diff.significant()}});
  j["comparisons"] = comps;
  Json drift = Json::array();
  for (const DriftSeries& s : ctx.drift) {
    Json points = Json::array();
    for (const DriftPoint& p : s.points)
      points.push_back({{"outage_length_s", p.outage_length}, {"cell", p.cell}, {"cep_m", p.cep},
                        {"reconvergence_time_s", p.reconvergence_time}, {"horizontal_m", distribution(p.horizontal)},
                        {"vertical_m", distribution(p.vertical)}});
    drift.push_back({{"label", s.label}, {"imu_grade", s.imu_grade}, {"coupling", s.coupling}, {"points", points}});
  }
  j["drift"] = drift;
  Json failed = Json::array();
  for (const Failure& f : ctx.check.failures) failed.push_back({{"cell", f.cell}, {"test", f.test}, {"detail", f.detail}});
  j["check"] = {{"matched_cells", ctx.check.matched}, {"consistent", ctx.check.consistent},
                {"inconsistent", ctx.check.inconsistent}, {"no_verdict", ctx.check.no_verdict},
                {"exit_code", ctx.check.exit_code()}, {"failures", static_cast<long long>(ctx.check.failures.size())},
                {"failed_tests", failed}};
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  // A path or description that is not valid UTF-8 must not stop the report.
  out << j.dump(1, ' ', false, Json::error_handler_t::replace) << '\n';
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace navmc::analysis::detail
