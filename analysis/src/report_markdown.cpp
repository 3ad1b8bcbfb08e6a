// report.md, document-level sections: header, overview, drift versus outage length, paired
// comparisons, the check verdict and the definitions. The cell sections are in
// report_cell_markdown.cpp.
#include "report_parts.hpp"

#include <fmt/format.h>

#include <sstream>

namespace navmc::analysis::detail {
namespace {

std::string header(const ReportContext& ctx) {
  const CampaignFile& f = ctx.file;
  std::ostringstream md;
  md << "# Monte Carlo analysis: " << f.root_string("campaign_name") << "\n\n";
  const std::string notice = incomplete_notice(ctx.state, f.path());
  if (!notice.empty()) {
    std::istringstream lines(notice);
    for (std::string line; std::getline(lines, line);) md << "> " << line << "  \n";
    md << "\n";
  }
  md << "File `" << f.path() << "` (format " << f.format_version()[0] << "." << f.format_version()[1]
     << ", written by navmc " << f.root_string("navmc_version") << ", revision " << f.root_string("git_revision")
     << ").  \n";
  const std::string desc = f.root_string("campaign_description");
  if (!desc.empty()) md << desc << "  \n";
  const auto inputs = f.input_files();
  if (!inputs.empty()) {
    md << "Input files (SHA-256; `navmc run --resume` refuses to continue the file if one changes):  \n";
    for (const auto& [path, digest] : inputs) md << "- `" << path << "` `" << digest << "`  \n";
    md << "\n";
  }
  md << (ctx.opt.from_s ? fmt::format("Analysis window: t ≥ {:g} s (`--from-s`): every statistic, verdict and figure "
                                      "below is over the record epochs from {:g} s after the run start on.\n\n",
                                      *ctx.opt.from_s, *ctx.opt.from_s)
                        : std::string("Analysis window: the whole run (every record epoch).\n\n"));
  md << fmt::format("Significance: α = {} is the family-wise false-alarm probability of each cell, split equally "
                    "over the cell's hard tests (Bonferroni; the α per test is stated with each verdict), and each "
                    "test splits its share over its own family (epochs, lags, states × checkpoints or checkpoints). "
                    "`navmc check` uses the same split and the same verdicts.\n\n",
                    ctx.opt.alpha);
  md << "Conventions: ANEES is the mean NEES over the ok runs (expected value n, the number of states); "
        "*optimistic* means the statistic is above its band (the filter claims less uncertainty than it has), "
        "*pessimistic* below; *no verdict* means the test could not be evaluated (no epoch with ok runs, no "
        "samples, too few runs) and is never a pass. Errors are estimate minus truth.\n\n";
  if (!ctx.result.figures) md << "> " << ctx.result.figure_message << "\n\n";
  return md.str();
}

std::string overview_verdict(const CellAnalysis& a) {
  const CellVerdict& v = a.verdict;
  if (!a.matched) return "not enforced (model mismatch): " + v.summary;
  switch (v.outcome) {
    case CellOutcome::kConsistent: return v.summary;
    case CellOutcome::kInconsistent: return "**inconsistent**: " + v.summary;
    case CellOutcome::kNoVerdict: break;
  }
  return "**" + v.summary + "**";
}

std::string overview(const ReportContext& ctx) {
  std::ostringstream md;
  md << "## Overview\n\n| cell | runs done / ok (large error) / diverged / failed | states | matched model | "
        "ANEES (mean) | verdict |\n|---|---|---|---|---|---|\n";
  for (const CellAnalysis& a : ctx.cells)
    md << fmt::format("| {} | {} of {} / {} ({}{}) / {} / {} | {} | {} | {} | {} |\n", a.info.name, a.n_done,
                      a.info.runs, a.n_ok, a.n_large_error, a.n_excluded() > 0 ? ", excluded" : "", a.n_diverged,
                      a.n_failed, a.info.n_states, a.matched ? "yes" : "no", f3(a.anees.mean_value),
                      overview_verdict(a));
  md << "\nDiverged = numerical failure (non-finite state or covariance, covariance not positive "
        "semi-definite): the run stopped. A large error (position error above the cell's "
        "`large_error_position_m`) is a result: such runs went on and are in every statistic unless the "
        "campaign excluded them.\n";
  md << "\n";
  return md.str();
}

std::string drift(const ReportContext& ctx) {
  if (ctx.drift.empty()) return "";
  std::ostringstream md;
  md << "## Drift versus outage length\n\nHorizontal and vertical error at the end of the outage "
        "(median / 95 % / 99 % over runs), CEP and reconvergence time.\n\n";
  md << "| series | outage (s) | horizontal median / 95 % / 99 % (m) | CEP (m) | vertical median / 95 % / 99 % (m) | "
        "reconvergence (s) |\n|---|---|---|---|---|---|\n";
  for (const DriftSeries& s : ctx.drift)
    for (const DriftPoint& p : s.points)
      md << fmt::format("| {} | {} | {} / {} / {} | {} | {} / {} / {} | {} |\n", s.label, g4(p.outage_length),
                        g4(p.horizontal.p50), g4(p.horizontal.p95), g4(p.horizontal.p99), g4(p.cep),
                        g4(p.vertical.p50), g4(p.vertical.p95), g4(p.vertical.p99), g4(p.reconvergence_time));
  md << figure(ctx, "drift_vs_outage.png") << "\n";
  return md.str();
}

std::string comparisons(const ReportContext& ctx) {
  if (ctx.comparisons.empty()) return "";
  std::ostringstream md;
  md << "## Paired comparisons (common random numbers: run i of every cell shares its noise)\n\n"
        "Difference A − B of a per-run metric, mean with its 95 % t-interval, and the fraction of runs in "
        "which A is lower (Wilson 95 %).\n\n";
  md << "| factor | cell A | cell B | metric | mean A | mean B | A − B (95 % CI) | runs with A < B | significant "
        "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const CellComparison& c : ctx.comparisons)
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} [{}, {}] | {:.0f} % [{:.0f}, {:.0f}] | {} |\n", c.factor,
                      c.cell_a, c.cell_b, c.metric, g4(c.diff.mean_a), g4(c.diff.mean_b), g4(c.diff.mean_diff),
                      g4(c.diff.ci_lo), g4(c.diff.ci_hi), 100 * c.diff.frac_a_lower, 100 * c.diff.frac_lo,
                      100 * c.diff.frac_hi, c.diff.significant() ? "yes" : "no");
  md << "\n";
  return md.str();
}

constexpr const char* kDefinitions =
    "## Definitions\n\n"
    "- ANEES(k) = (1/N) Σ NEES_i(k); N·ANEES ~ χ²(N n); band χ²_{Nn}(α/2K)/N … χ²_{Nn}(1 − α/2K)/N over the K epochs "
    "(Bonferroni), α the test's share of the cell's α. Block NEES likewise with n = 3 (2 for the clock). An epoch no "
    "ok run reached is not tested; a non-finite value counts as above the band.\n"
    "- Pooled NIS(k) = Σ_i NIS_i(k) / Σ_i m_i(k) against χ²_M(α/2K)/M … with M = Σ_i m_i(k) (variable dof).\n"
    "- Critical epoch of a per-epoch test: the epoch farthest beyond its band edge when any is outside, else the one "
    "nearest to a band edge (smallest log margin), with the edge named.\n"
    "- Whiteness: ρ̄(l) = Σ z(k)z(k+l) / √(Σ z(k)² Σ z(k+l)²) over every per-satellite arc of normalised innovations "
    "z = ν/√S at consecutive epochs; bound ±z/√K_l, z = Φ⁻¹(1 − α/2L).\n"
    "- Variance ratio: (1/N) Σ (e_i/σ_i)² ~ χ²(N)/N; raw ratio = ensemble variance / mean filter variance.\n"
    "- t = ē/(s/√N) ~ t(N − 1).\n"
    "- Li–Zhao: γ_i = 10 log₁₀[(e_iᵀP_i⁻¹e_i)/(e_iᵀΣ̂⁻¹e_i)], Σ̂ = (1/N) Σ e_i e_iᵀ; II = mean γ_i, NCI = mean |γ_i|; "
    "bands from a simulated null (Gaussian errors, consistent filter) with the same N and n.\n"
    "- Percentile CIs: order statistics x_(l), x_(u) with binomial tail probabilities ≤ 2.5 % each.\n"
    "- CEP: median of √(ΔN² + ΔE²). Reconvergence: first time after GPS returns at which the ensemble RMS horizontal "
    "error stays within the factor of its pre-outage level for the hold time.\n";

}  // namespace

std::string report_markdown(const ReportContext& ctx) {
  std::string md = header(ctx) + overview(ctx);
  for (const CellAnalysis& a : ctx.cells) md += cell_markdown(ctx, a);
  md += drift(ctx) + comparisons(ctx);
  md += "## Check\n\n";
  if (!ctx.state.complete)
    md += fmt::format("Over the completed runs only: `navmc check` exits {} on this file unless given "
                      "`--completed-runs-only`.\n\n",
                      static_cast<int>(kCheckIncomplete));
  md += "```\n" + ctx.check.text + "```\n\n";
  md += kDefinitions;
  return md;
}

}  // namespace navmc::analysis::detail
