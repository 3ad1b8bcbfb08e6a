// report.md, one section per cell: description, accuracy, consistency tests, per-state checks,
// Li-Zhao credibility, the verdict, outage statistics and the cell's figures.
#include "report_parts.hpp"

#include "navmc/analysis/lincov_comparison.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace navmc::analysis::detail {
namespace {

std::string description(const CellAnalysis& a) {
  std::string md = fmt::format("## Cell `{}`\n\n{} coupling, {} states, truth IMU `{}`, filter IMU `{}`, r_scale {}, "
                               "q_scale {}. ",
                               a.info.name, a.info.coupling, a.info.n_states, a.info.imu_grade,
                               a.info.filter_imu_grade, a.info.r_scale, a.info.q_scale);
  double os = 0, oe = 0;
  md += a.info.outage(os, oe) ? fmt::format("GPS outage {:.1f}–{:.1f} s ({:.1f} s). ", os, oe, oe - os)
                              : std::string("No GPS outage. ");
  md += fmt::format("{} of {} runs done, {} ok. Matched model: **{}** ({}).\n\n", a.n_done, a.info.runs, a.n_ok,
                    a.matched ? "yes" : "no", a.matched_reason);
  if (a.n_large_error > 0) {
    md += a.n_excluded() > 0
              ? fmt::format("**{} of the {} ok runs had a position error above {:g} m and are excluded from every "
                            "statistic below** (`[output] exclude_large_error_runs`): the RMS and consistency "
                            "figures describe the other {} runs only.\n\n",
                            a.n_excluded(), a.n_ok, a.info.large_error_position, a.n_statistics)
              : fmt::format("{} of the {} ok runs had a position error above {:g} m at some epoch (large error); "
                            "they are results and are in every statistic below.\n\n",
                            a.n_large_error, a.n_ok, a.info.large_error_position);
  }
  if (a.stats_source != "stats/" && !a.stats_source.empty())
    md += "Per-epoch statistics read from " + a.stats_source + ".\n\n";
  if (!a.matched)
    md += "> Truth and filter models differ in this cell, so the χ² bounds below do not apply: the tests measure "
          "the degradation, and their verdicts are not failures.\n\n";
  return md;
}

std::string accuracy(const CellAnalysis& a) {
  if (a.accuracy.empty()) return "Accuracy table: " + a.histories_missing + ".\n\n";
  std::ostringstream md;
  md << "### Accuracy (ensemble RMS and 95th percentile of |error|, pooled over runs and epochs)\n\n";
  md << "| quantity | unit |";
  for (const std::string& p : a.phases) md << " RMS " << p << " | 95 % " << p << " |";
  md << "\n|---|---|";
  for (std::size_t p = 0; p < a.phases.size(); ++p) md << "---|---|";
  md << "\n";
  for (const AccuracyRow& r : a.accuracy) {
    md << "| " << r.group << " " << r.quantity << " | " << r.unit << " |";
    for (const AccuracyCell& c : r.phases) md << " " << g4(c.rms) << " | " << g4(c.p95) << " |";
    md << "\n";
  }
  md << "\n95th percentiles come from a log-binned histogram (within 0.5 %). Biases are the error of "
        "the bias estimate (estimate minus truth). Attitude: roll/pitch/yaw are Euler-angle differences "
        "(estimate minus truth); the NED small angles are Groves' δψ_nb^n, C_hat_b_n = (I − [δψ×]) C_b_n, "
        "the attitude error state resolved about north/east/down";
  md << (a.info.has_att_error_ned ? "." : " — not stored in this file (`att_error_ned_deg`, written since format "
                                          "1.3 with store = \"full\").");
  md << "\n\n";
  return md.str();
}

std::string series_row(const EpochSeriesTest& s) {
  const Verdict v = verdict_of(s);
  if (v == Verdict::kNoVerdict) return fmt::format("| {} | — | — | 0 epochs with ok runs | {} |\n", s.name, verdict_words(v));
  return fmt::format("| {} | mean {} (in per-epoch 95 % band: {:.0f} % of epochs) | {} | {} / {} | {} |\n", s.name,
                     f3(s.mean_value), 100.0 * s.fraction_inside_95, band_str(s.per_epoch.front().band), s.outside,
                     s.epochs,
                     verdict_words(v) + (s.passed() ? "" : fmt::format(", worst {} at {:.1f} s", g4(s.critical.value),
                                                                       s.critical.t)));
}

std::string whiteness_line(const WhitenessSummary& w, bool gps, bool reported_only) {
  std::string md;
  if (gps)
    md = fmt::format("Whiteness of normalised {} innovations at consecutive **GPS epochs** (lags 1..{} GPS epochs = "
                     "{:.3g}..{:.3g} s; {} samples, {} pairs at lag 1; pooled over the ok runs; hard test): ρ(l) = ",
                     w.kind, w.result.rho.size(), w.lag_interval_s,
                     w.lag_interval_s * static_cast<double>(w.result.rho.size()), w.samples,
                     w.result.pairs.empty() ? 0 : w.result.pairs[0]);
  else
    md = fmt::format("Whiteness of normalised {} innovations at consecutive record epochs (lag {:.3g} s{}; {} "
                     "per-channel arcs, {} samples): ρ̄(1..{}) = ",
                     w.kind, w.lag_interval_s, reported_only ? ", reported only" : "", w.arcs, w.samples,
                     w.result.rho.size());
  for (std::size_t l = 0; l < w.result.rho.size(); ++l)
    md += (l ? ", " : "") + fmt::format("{:+.{}f}", w.result.rho[l], gps ? 4 : 3);
  const std::string verdict =
      w.result.passed ? "white"
                      : fmt::format("**not white** at lag {} ({:.3g} s, {:.2f} × bound, {})", w.result.worst_lag,
                                    w.result.worst_lag * w.lag_interval_s, w.result.worst_ratio,
                                    w.result.positive ? "positively correlated" : "negatively correlated");
  md += fmt::format("; bound ±{:.4f} at lag 1 (z = {:.3f}, Bonferroni over lags). Portmanteau Q = {:.1f} (χ²({}) "
                    "critical {:.1f}). Verdict: {}.\n\n",
                    w.result.bound.empty() ? 0.0 : w.result.bound[0], w.result.z, w.portmanteau_q,
                    w.result.rho.size(), w.portmanteau_critical, verdict);
  return md;
}

std::string consistency(const CellAnalysis& a) {
  std::ostringstream md;
  md << "### Consistency\n\n| test | statistic | band (Bonferroni) | epochs outside | verdict |\n|---|---|---|---|---|\n";
  md << series_row(a.anees);
  for (const EpochSeriesTest& b : a.blocks) md << series_row(b);
  if (a.info.coupling != "ins-only") md << series_row(a.nis);
  md << "\n";
  if (a.pooled_nis_dof > 0)
    md << fmt::format("Pooled NIS over all epochs and runs: {:.4f} per dof ({} dof; χ² band {}). Reported only: "
                      "this band is so narrow that linearisation effects can exceed it.\n\n",
                      a.pooled_nis, a.pooled_nis_dof, band_str(a.pooled_nis_band, 4));
  for (const WhitenessSummary& w : a.gps_whiteness) md << whiteness_line(w, true, false);
  for (const WhitenessSummary& w : a.whiteness)
    if (w.available) md << whiteness_line(w, false, !a.gps_whiteness.empty());
  return md.str();
}

std::string state_table(const CellAnalysis& a) {
  std::ostringstream md;
  md << "Per-state error variance ÷ filter variance (normalised: mean of (e/σ)², band from χ²(N)/N at "
        "α / (states × checkpoints)), and the mean-error t-statistic:\n\n";
  md << "| state | ratio (time mean) | raw ratio | σ end/start |";
  if (!a.states.empty())
    for (const StateCheck& c : a.states[0].checks) md << " " << c.checkpoint << " ratio / t |";
  md << " verdict |\n|---|---|---|---|";
  if (!a.states.empty())
    for (std::size_t i = 0; i < a.states[0].checks.size(); ++i) md << "---|";
  md << "---|\n";
  bool weak = false;
  for (const StateConsistency& s : a.states) {
    md << fmt::format("| {} | {} | {} | {} |", s.name, f3(s.mean_normalized_ratio), f3(s.mean_raw_ratio),
                      f3(s.sigma_reduction));
    for (const StateCheck& c : s.checks) md << fmt::format(" {} / {:+.2f} |", f3(c.ratio.normalized), c.ttest.t);
    std::string v = verdict_words(s.ratio_verdict);
    if (s.ratio_verdict != Verdict::kNoVerdict && !s.t_passed) v += ", biased mean";
    if (s.weakly_observable) v += " (weakly observable: σ barely reduced, verdict mostly reflects P0)";
    md << " " << v << " |\n";
    weak = weak || s.weakly_observable;
  }
  if (!a.states.empty() && !a.states[0].checks.empty())
    md << fmt::format("\nBands at the checkpoints: ratio {}; |t| ≤ {:.2f}.\n\n", band_str(a.states[0].checks[0].ratio.band),
                      a.states[0].checks[0].ttest.critical);
  else
    md << "\n";
  if (weak)
    md << "Caveat: bias states whose filter σ fell by less than half over the run are weakly observable; "
          "their tests mostly check that the truth biases were drawn from P0, not that the filter learns them.\n\n";
  return md.str();
}

std::string credibility(const CellAnalysis& a) {
  const CredibilitySummary& cr = a.credibility;
  if (!cr.available || cr.checks.empty()) return "Li–Zhao credibility: not computed — " + cr.why_not + ".\n\n";
  std::ostringstream md;
  md << fmt::format("Li–Zhao credibility: inclination indicator II (time mean) {:+.3f} dB, non-credibility "
                    "index NCI {:.3f} dB; null for N = {} runs, n = {}: II {:+.3f} ± {:.3f} dB, NCI {:.3f} ± "
                    "{:.3f} dB ({} simulated replicates).\n\n",
                    cr.mean_ii, cr.mean_nci, a.n_ok, a.info.n_states, cr.null.ii_mean, cr.null.ii_sd,
                    cr.null.nci_mean, cr.null.nci_sd, cr.null.replicates);
  md << "| checkpoint | t (s) | II (dB) | II band | NCI (dB) | NCI max | verdict |\n|---|---|---|---|---|---|---|\n";
  for (const CredibilityCheck& c : cr.checks)
    md << fmt::format("| {} | {:.1f} | {:+.3f} | {} | {:.3f} | {:.3f} | {} |\n", c.checkpoint, c.t, c.value.ii_db,
                      band_str(c.ii_band), c.value.nci_db, c.nci_upper, c.passed ? "consistent" : "**not credible**");
  md << "\n";
  return md.str();
}

std::string verdict(const CellAnalysis& a) {
  const CellVerdict& v = a.verdict;
  std::ostringstream md;
  const std::string alpha = fmt::format("α = {} for the cell, {:.3g} for each of its {} hard tests",
                                        a.plan.alpha_cell, a.plan.alpha_test, a.plan.count());
  if (a.matched) {
    md << fmt::format("**Verdict: {}** — {} ({}).\n\n", to_string(v.outcome), v.summary, alpha);
    if (!v.failures.empty()) md << "Failed:\n\n";
  } else {
    md << fmt::format("Verdict if the models were matched (not enforced): {} — {} ({}).\n\n", to_string(v.outcome),
                      v.summary, alpha);
    if (!v.failures.empty()) md << "Tests outside their bounds (expected with mismatched models):\n\n";
  }
  for (const Failure& x : v.failures) md << "- " << x.test << ": " << x.detail << "\n";
  if (!v.failures.empty()) md << "\n";
  if (v.no_verdict > 0) {
    md << "Not evaluated (no verdict, never a pass):\n\n";
    for (const HardTestResult& t : v.tests)
      if (t.outcome == Outcome::kNoVerdict) md << "- " << t.name << ": " << t.detail << "\n";
    md << "\n";
  }
  return md.str();
}

std::string outage(const CellAnalysis& a, const AnalysisOptions& opt) {
  const OutageSummary& o = a.outage;
  double os = 0.0, oe = 0.0;
  if (!o.available && a.info.outage(os, oe) && opt.from_s && *opt.from_s > os)
    return fmt::format("### Outage\n\nNot analysed: the analysis window (t ≥ {:g} s, --from-s) starts after the "
                       "outage began ({:.1f} s).\n\n",
                       *opt.from_s, os);
  if (!o.available) return "";
  std::ostringstream md;
  md << fmt::format("### Outage ({:.1f} s)\n\nError at the end of the outage (epoch {:.1f} s), over {} runs "
                    "(95 % order-statistic CIs in brackets):\n\n",
                    o.length, o.t_end_epoch, o.horizontal.n);
  md << "| error | median | 95 % | 99 % | RMS | max |\n|---|---|---|---|---|---|\n";
  for (const auto& [name, d] : {std::pair<const char*, const DistributionSummary&>{"horizontal (m)", o.horizontal},
                                {"vertical (m)", o.vertical}})
    md << fmt::format("| {} | {} {} | {} {} | {} {} | {} | {} |\n", name, g4(d.p50), ci_str(d.p50_ci), g4(d.p95),
                      ci_str(d.p95_ci), g4(d.p99), ci_str(d.p99_ci), g4(d.rms), g4(d.max));
  md << "\n";
  md << fmt::format("CEP (median horizontal radial error) {} m. Reconvergence time after GPS returns: {} s "
                    "(ensemble RMS horizontal error back within {} × its pre-outage level of {} m for {} s).\n\n",
                    g4(o.cep), g4(o.reconvergence_time), opt.reconvergence_factor, g4(o.pre_outage_rms),
                    opt.reconvergence_hold);
  md << "| horizontal threshold (m) | runs exceeding during the outage | fraction (95 % CI) | median time (s) | 95 % "
        "time (s) |\n|---|---|---|---|---|\n";
  for (const ThresholdStat& t : o.thresholds)
    md << fmt::format("| {} | {} / {} | {:.2f} {} | {} | {} |\n", g4(t.threshold_m), t.exceeded, t.runs,
                      t.runs ? static_cast<double>(t.exceeded) / static_cast<double>(t.runs) : 0.0,
                      band_str(t.fraction_ci, 2), std::isinf(t.median_time) ? "not reached" : f1(t.median_time),
                      std::isinf(t.p95_time) ? "not reached" : f1(t.p95_time));
  md << "\n(Times are measured from the start of the outage; \"not reached\" means fewer than that fraction of runs "
        "crossed the threshold.)\n\n";
  return md.str();
}

std::string figures(const ReportContext& ctx, const CellAnalysis& a) {
  std::ostringstream md;
  const std::string c = safe_name(a.info.name);
  md << figure(ctx, "anees_" + c + ".png") << figure(ctx, "envelopes_" + c + ".png")
     << figure(ctx, "innovations_" + c + ".png");
  if (a.info.trajectory_runs > 0) {
    const int tr = ctx.ro.plot_run >= 0 && ctx.ro.plot_run < a.info.trajectory_runs ? ctx.ro.plot_run : 0;
    std::string figs;
    for (const char* g : state::kBlockNames) figs += figure(ctx, fmt::format("truth_vs_estimate_run{}_{}_{}.png", tr, g, c));
    if (!figs.empty())
      md << "\nEstimated vs true navigation states, run " << tr << " (paper figures 8-1 to 8-15; outage shaded):\n"
         << figs;
  } else if (ctx.result.figures) {
    md << "\n(No estimated-vs-true figures: the file stores no truth/estimate histories — format 1.0, or "
          "`[output] trajectory_runs = 0`.)\n";
  }
  if (a.info.name == ctx.plot_cell) {
    md << "\nRun " << ctx.ro.plot_run << " of this cell (estimate minus truth with the filter's ±3σ):\n";
    for (const char* g : state::kBlockNames) md << figure(ctx, fmt::format("run{}_{}_{}.png", ctx.ro.plot_run, g, c));
  }
  md << "\n";
  return md.str();
}

}  // namespace

std::string cell_markdown(const ReportContext& ctx, const CellAnalysis& a) {
  return description(a) + accuracy(a) + consistency(a) + state_table(a) + credibility(a) + verdict(a) +
         outage(a, ctx.opt) + lincov_markdown(compare_with_lincov(ctx.file, a.info, ctx.opt.alpha, ctx.opt.from_s)) + figures(ctx, a);
}

}  // namespace navmc::analysis::detail
