// The hard tests of a cell: the plan (which tests, alpha split), their outcomes and the cell
// verdict — one implementation for `navmc analyze` and `navmc check`.
#include "navmc/analysis/hard_tests.hpp"

#include "navmc/analysis/cell_analysis.hpp"
#include "navmc/filter/state_layout.hpp"

#include <fmt/format.h>

#include <cmath>

namespace navmc::analysis {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kPass: return "pass";
    case Outcome::kFail: return "fail";
    case Outcome::kNoVerdict: break;
  }
  return "no verdict";
}

const char* to_string(CellOutcome o) {
  switch (o) {
    case CellOutcome::kConsistent: return "consistent";
    case CellOutcome::kInconsistent: return "inconsistent";
    case CellOutcome::kNoVerdict: break;
  }
  return "no verdict";
}

HardTestPlan plan_hard_tests(const CellInfo& cell, const std::array<long long, 3>& samples, double alpha_cell) {
  HardTestPlan p;
  p.alpha_cell = alpha_cell;
  p.tests.push_back({HardTestKind::kAnees, -1});
  // One block NEES per block of the cell's layout (the 15-state filters have no clock block).
  for (int b = 0; b < static_cast<int>(cell.nees_blocks.size()); ++b) p.tests.push_back({HardTestKind::kBlockNees, b});
  const bool measurements = cell.coupling != "ins-only";
  if (measurements) p.tests.push_back({HardTestKind::kNis, 0});
  p.tests.push_back({HardTestKind::kVarianceRatio, 0});
  p.tests.push_back({HardTestKind::kMeanError, 0});
  if (cell.has_histories) p.tests.push_back({HardTestKind::kCredibility, 0});
  const bool whiteness_data = cell.has_gps_whiteness || (cell.has_innovations && cell.has_histories);
  if (measurements && whiteness_data) {
    std::vector<int> kinds;
    if (cell.coupling == "tight") kinds = {0, 1};
    else if (cell.coupling == "loose") kinds = {2};
    else
      for (int m = 0; m < 3; ++m)
        if (samples[static_cast<std::size_t>(m)] > 0) kinds.push_back(m);
    long long any = 0;
    for (int m : kinds) any += samples[static_cast<std::size_t>(m)];
    for (int m : kinds)
      if (any == 0 || samples[static_cast<std::size_t>(m)] > 0) p.tests.push_back({HardTestKind::kWhiteness, m});
  }
  p.alpha_test = alpha_cell / static_cast<double>(p.tests.size());
  return p;
}

std::string hard_test_name(const HardTestId& id, const CellInfo& cell) {
  switch (id.kind) {
    case HardTestKind::kAnees: return nees_test_name(-1, cell.n_states);
    case HardTestKind::kBlockNees: return block_nees_test_name(cell, id.index);
    case HardTestKind::kNis: return kNisTestName;
    case HardTestKind::kVarianceRatio: return "variance ratio";
    case HardTestKind::kMeanError: return "mean-error t-test";
    case HardTestKind::kCredibility: return "Li-Zhao credibility";
    case HardTestKind::kWhiteness: return std::string("whiteness ") + kInnovationKindNames[static_cast<std::size_t>(id.index)];
  }
  return "?";
}

std::string block_nees_test_name(const CellInfo& cell, int block) {
  return "NEES " + cell.nees_blocks.at(static_cast<std::size_t>(block));
}

std::string hard_test_kinds_text() {
  return "ANEES; block NEES per block of the cell's layout (position, velocity, attitude, accel bias, gyro "
         "bias, clock for 17 states, and the optional blocks such as scale factors); pooled NIS (not INS-only); per-state variance ratio; mean-error t-test; Li-Zhao "
         "II/NCI (store = \"full\"); innovation whiteness per measurement kind (tight: pseudorange and "
         "rate; loose: fix components)";
}

namespace {

HardTestResult series_result(const EpochSeriesTest& s) {
  HardTestResult r;
  r.name = s.name;
  const Verdict v = verdict_of(s);
  if (v == Verdict::kNoVerdict) {
    r.detail = "no epoch reached by an ok run";
    return r;
  }
  r.direction = v;
  const CriticalEpoch& c = s.critical;
  const ChiSquareBand band = s.per_epoch.front().band;
  if (v == Verdict::kConsistent) {
    r.outcome = Outcome::kPass;
    r.detail = fmt::format("0/{} epochs outside; nearest the {} edge at t = {:.1f} s ({:.3f} x the edge)",
                           s.epochs, to_string(c.edge), c.t, c.ratio);
    return r;
  }
  r.outcome = Outcome::kFail;
  r.detail = fmt::format("{} ({}): {}/{} epochs outside the Bonferroni band [{:.4g}, {:.4g}]; worst {:.4g} at t = "
                         "{:.1f} s ({:.3f} x the {} band edge)",
                         to_string(v),
                         v == Verdict::kOptimistic ? "above the band: filter overconfident"
                                                   : "below the band: filter too cautious",
                         s.outside, s.epochs, band.lo, band.hi, c.value, c.t, c.ratio, to_string(c.edge));
  return r;
}

HardTestResult state_result(const CellAnalysis& a, bool ratio) {
  HardTestResult r;
  std::string list;
  int failures = 0, checks = 0;
  std::vector<Verdict> sides;
  for (const StateConsistency& s : a.states)
    for (const StateCheck& c : s.checks) {
      ++checks;
      const bool bad = ratio ? c.ratio.verdict != Verdict::kConsistent : !c.ttest.passed;
      if (!bad) continue;
      if (ratio) sides.push_back(c.ratio.verdict);
      if (failures++ >= 4) continue;
      list += (list.empty() ? "" : "; ") +
              (ratio ? fmt::format("{} at {} ({:.1f} s): {:.3f} outside [{:.3f}, {:.3f}] ({}{})", s.name, c.checkpoint,
                                   c.t, c.ratio.normalized, c.ratio.band.lo, c.ratio.band.hi,
                                   to_string(c.ratio.verdict), s.weakly_observable ? ", weakly observable" : "")
                     : fmt::format("{} at {} ({:.1f} s): |t| = {:.2f} > {:.2f}", s.name, c.checkpoint, c.t,
                                   std::abs(c.ttest.t), c.ttest.critical));
    }
  if (checks == 0) {
    r.detail = fmt::format("no checkpoint with at least {} ok runs", kMinOkRuns);
    return r;
  }
  if (failures == 0) {
    r.outcome = Outcome::kPass;
    r.direction = Verdict::kConsistent;
    r.detail = fmt::format("{} state checks inside their bounds", checks);
    return r;
  }
  r.outcome = Outcome::kFail;
  r.direction = ratio ? combine(sides) : Verdict::kConsistent;
  r.detail = fmt::format("{} of {} checks fail: {}", failures, checks, list);
  return r;
}

HardTestResult credibility_result(const CredibilitySummary& cr) {
  HardTestResult r;
  if (cr.verdict == Verdict::kNoVerdict) {
    r.detail = cr.why_not;
    return r;
  }
  r.direction = cr.verdict;
  if (cr.passed) {
    r.outcome = Outcome::kPass;
    r.detail = fmt::format("{} checkpoints credible", cr.checks.size());
    return r;
  }
  r.outcome = Outcome::kFail;
  std::string d;
  for (const CredibilityCheck& c : cr.checks)
    if (!c.passed)
      d += fmt::format("{}{} ({:.1f} s): II {:.2f} dB (band [{:.2f}, {:.2f}]), NCI {:.2f} dB (max {:.2f})",
                       d.empty() ? "" : "; ", c.checkpoint, c.t, c.value.ii_db, c.ii_band.lo, c.ii_band.hi,
                       c.value.nci_db, c.nci_upper);
  r.detail = fmt::format("{}: {}", to_string(cr.verdict), d);
  return r;
}

HardTestResult whiteness_result(const CellAnalysis& a, int kind) {
  HardTestResult r;
  const std::vector<WhitenessSummary>& list = a.whiteness_gps_epochs ? a.gps_whiteness : a.whiteness;
  const WhitenessSummary* w = nullptr;
  for (const WhitenessSummary& x : list)
    if (x.kind == kInnovationKindNames[static_cast<std::size_t>(kind)]) w = &x;
  if (!w || !w->available) {
    const bool window_without_innovations =
        a.window_first_epoch > 0 && a.info.has_gps_whiteness && !(a.info.has_innovations && a.histories);
    r.detail = window_without_innovations
                   ? fmt::format("the GPS-epoch sums cover whole runs and the file stores no innovations to test "
                                 "the window t >= {:.1f} s (--from-s)", a.window_start)
                   : "no pair of consecutive accepted innovations in the ok runs";
    return r;
  }
  const WhitenessResult& x = w->result;
  const std::size_t l = static_cast<std::size_t>(std::max(x.worst_lag, 1) - 1);
  const std::string lag = fmt::format("rho({} {} = {:.3g} s) = {:+.4f}, {:.2f} x the bound {:.4f} ({} pairs", x.worst_lag,
                                      w->gps_epochs ? "GPS epochs" : "record epochs", x.worst_lag * w->lag_interval_s,
                                      x.rho[l], x.worst_ratio, x.bound[l], x.pairs[l]);
  if (x.passed) {
    r.outcome = Outcome::kPass;
    r.direction = Verdict::kConsistent;
    r.detail = "largest " + lag + ")";
    return r;
  }
  r.outcome = Outcome::kFail;
  // Positive correlation: innovations too smooth (unmodelled correlated errors, Q too small).
  r.direction = x.positive ? Verdict::kOptimistic : Verdict::kPessimistic;
  r.detail = lag + (x.positive ? "; positively correlated innovations)" : "; negatively correlated innovations)");
  return r;
}

HardTestResult evaluate(const CellAnalysis& a, const HardTestId& id) {
  HardTestResult r;
  switch (id.kind) {
    case HardTestKind::kAnees: r = series_result(a.anees); break;
    case HardTestKind::kBlockNees: r = series_result(a.blocks[static_cast<std::size_t>(id.index)]); break;
    case HardTestKind::kNis: r = series_result(a.nis); break;
    case HardTestKind::kVarianceRatio: r = state_result(a, true); break;
    case HardTestKind::kMeanError: r = state_result(a, false); break;
    case HardTestKind::kCredibility: r = credibility_result(a.credibility); break;
    case HardTestKind::kWhiteness: r = whiteness_result(a, id.index); break;
  }
  r.id = id;
  r.name = hard_test_name(id, a.info);
  return r;
}

}  // namespace

CellVerdict cell_verdict(const CellAnalysis& a) {
  CellVerdict v;
  std::string unevaluated;
  for (const HardTestId& id : a.plan.tests) {
    v.tests.push_back(evaluate(a, id));
    const HardTestResult& r = v.tests.back();
    if (r.outcome == Outcome::kFail) {
      ++v.failed;
      v.failures.push_back({a.info.name, r.name, r.detail});
    } else if (r.outcome == Outcome::kNoVerdict) {
      ++v.no_verdict;
      unevaluated += (unevaluated.empty() ? "" : ", ") + r.name;
    }
  }
  const int n = a.plan.count();
  const std::string runs = a.n_diverged + a.n_failed > 0
                               ? fmt::format("{} diverged and {} failed runs of {} done", a.n_diverged, a.n_failed, a.n_done)
                               : std::string();
  if (a.n_statistics < kMinOkRuns) {
    v.outcome = CellOutcome::kNoVerdict;
    v.failures.clear();
    const std::string excluded =
        a.n_excluded() > 0 ? fmt::format(", {} large-error runs excluded", a.n_excluded()) : std::string();
    v.summary = fmt::format("no verdict ({} ok runs{}{}{}{})", a.n_statistics, excluded,
                            runs.empty() ? "" : "; ", runs, "");
    return v;
  }
  if (!runs.empty()) v.failures.push_back({a.info.name, "run status", runs});
  if (!v.failures.empty()) {
    v.outcome = CellOutcome::kInconsistent;
    v.summary = v.failed > 0 ? fmt::format("{} of {} hard tests failed{}{}", v.failed, n, runs.empty() ? "" : "; ", runs)
                             : fmt::format("{} ({} of {} hard tests pass)", runs, n - v.no_verdict, n);
  } else if (v.no_verdict > 0) {
    v.outcome = CellOutcome::kNoVerdict;
    v.summary = fmt::format("no verdict: {} of {} hard tests could not be evaluated ({})", v.no_verdict, n, unevaluated);
  } else {
    v.outcome = CellOutcome::kConsistent;
    v.summary = fmt::format("{} hard tests consistent", n);
  }
  return v;
}

const std::vector<Failure>& hard_test_failures(const CellAnalysis& a) { return a.verdict.failures; }

}  // namespace navmc::analysis
