#include "navmc/analysis/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;

// ---- minimal JSON writer (numbers: NaN/inf -> null) ----

class Json {
 public:
  std::string str() const { return out_.str(); }
  Json& obj() { return open('{'); }
  Json& arr() { return open('['); }
  Json& end() {
    const bool is_obj = stack_.back() == '{';
    stack_.pop_back();
    first_.pop_back();
    out_ << '\n' << indent() << (is_obj ? '}' : ']');
    return *this;
  }
  Json& key(const std::string& k) {
    comma();
    out_ << quote(k) << ": ";
    pending_key_ = true;
    return *this;
  }
  Json& val(double x) {
    value_prefix();
    if (std::isfinite(x)) out_ << fmt::format("{:.10g}", x);
    else out_ << "null";
    return *this;
  }
  Json& val(long long x) {
    value_prefix();
    out_ << x;
    return *this;
  }
  Json& val(int x) { return val(static_cast<long long>(x)); }
  Json& val(bool b) {
    value_prefix();
    out_ << (b ? "true" : "false");
    return *this;
  }
  Json& val(const std::string& s) {
    value_prefix();
    out_ << quote(s);
    return *this;
  }
  Json& val(const char* s) { return val(std::string(s)); }
  template <typename T>
  Json& kv(const std::string& k, const T& v) {
    key(k);
    return val(v);
  }
  Json& kv_array(const std::string& k, const std::vector<double>& v) {
    key(k);
    value_prefix();
    out_ << '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out_ << ", ";
      if (std::isfinite(v[i])) out_ << fmt::format("{:.8g}", v[i]);
      else out_ << "null";
    }
    out_ << ']';
    return *this;
  }
  Json& band(const std::string& k, const ChiSquareBand& b) {
    key(k);
    value_prefix();
    out_ << '[' << num(b.lo) << ", " << num(b.hi) << ']';
    return *this;
  }

 private:
  static std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.10g}", x) : "null"; }
  static std::string quote(const std::string& s) {
    std::string o = "\"";
    for (char c : s) {
      switch (c) {
        case '"': o += "\\\""; break;
        case '\\': o += "\\\\"; break;
        case '\n': o += "\\n"; break;
        case '\t': o += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", static_cast<int>(c));
          else o += c;
      }
    }
    return o + "\"";
  }
  std::string indent() const { return std::string(2 * stack_.size(), ' '); }
  void comma() {
    if (stack_.empty()) return;
    if (!first_.back()) out_ << ',';
    first_.back() = false;
    out_ << '\n' << indent();
  }
  void value_prefix() {
    if (pending_key_) {
      pending_key_ = false;
      return;
    }
    comma();
  }
  Json& open(char c) {
    value_prefix();
    out_ << c;
    stack_.push_back(c);
    first_.push_back(true);
    return *this;
  }
  std::ostringstream out_;
  std::vector<char> stack_;
  std::vector<bool> first_;
  bool pending_key_ = false;
};

std::string g4(double x) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return x > 0 ? "∞" : "−∞";
  return fmt::format("{:.4g}", x);
}
std::string f3(double x) { return std::isfinite(x) ? fmt::format("{:.3f}", x) : g4(x); }
std::string f1(double x) { return std::isfinite(x) ? fmt::format("{:.1f}", x) : g4(x); }

std::string band_str(const ChiSquareBand& b, int prec = 3) {
  return fmt::format("[{:.{}f}, {:.{}f}]", b.lo, prec, b.hi, prec);
}

void json_series(Json& j, const EpochSeriesTest& s) {
  j.obj();
  j.kv("name", s.name).kv("dof", s.dof).kv("epochs", s.epochs).kv("outside", s.outside);
  j.kv("fraction_inside_95", s.frac_inside_95).kv("mean", s.mean_value);
  j.band("bonferroni_band", s.band);
  j.kv("worst_value", s.worst_value).kv("worst_t_s", s.worst_t).kv("worst_ratio", s.worst_ratio);
  j.kv("verdict", to_string(s.verdict)).kv("passed", s.passed);
  j.kv_array("t_s", s.t).kv_array("value", s.value).kv_array("lo", s.lo).kv_array("hi", s.hi);
  j.end();
}

void json_dist(Json& j, const std::string& k, const DistributionSummary& d) {
  j.key(k).obj();
  j.kv("n", d.n).kv("mean", d.mean).kv("rms", d.rms).kv("max", d.max);
  j.kv("p50", d.p50).kv("p95", d.p95).kv("p99", d.p99);
  j.band("p50_ci95", {d.p50_ci.lower, d.p50_ci.upper});
  j.band("p95_ci95", {d.p95_ci.lower, d.p95_ci.upper});
  j.band("p99_ci95", {d.p99_ci.lower, d.p99_ci.upper});
  j.end();
}

std::string verdict_words(Verdict v, bool passed) {
  if (passed) return "consistent";
  switch (v) {
    case Verdict::kOptimistic: return "**optimistic** (filter overconfident)";
    case Verdict::kPessimistic: return "**pessimistic** (filter too cautious)";
    default: return "**inconsistent**";
  }
}

std::string ci_str(const OrderStatisticCi& c) {
  return fmt::format("[{}, {}]", g4(c.lower), c.upper_rank > 0 && std::isinf(c.upper) ? "> max" : g4(c.upper));
}

// Run the plotting script; returns exit status or -1 when no interpreter could run it.
int run_python(const std::string& python, const std::vector<std::string>& args, std::string& log) {
  std::string cmd = "'" + python + "'";
  for (const std::string& a : args) {
    std::string q;
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    cmd += " '" + q + "'";
  }
  cmd += " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) log += buf;
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string find_python(const std::string& wanted, std::string& why) {
  std::vector<std::string> cands;
  if (!wanted.empty()) cands.push_back(wanted);
  if (const char* e = std::getenv("NAVMC_PYTHON")) cands.emplace_back(e);
  cands.emplace_back("/usr/bin/python3");
  cands.emplace_back("python3");
  for (const std::string& c : cands) {
    std::string log;
    if (run_python(c, {"-c", "import matplotlib, h5py, numpy"}, log) == 0) return c;
    why += fmt::format("{}: {}; ", c, log.empty() ? "not runnable" : log.substr(0, log.find('\n')));
  }
  return "";
}

}  // namespace

std::vector<CellAnalysis> analyze_campaign(const CampaignFile& file, const AnalysisOptions& options,
                                           const std::vector<std::string>& names) {
  std::vector<CellAnalysis> out;
  if (names.empty()) {
    for (const CellInfo& c : file.cells()) out.push_back(analyze_cell(file, c, options));
  } else {
    for (const std::string& n : names) out.push_back(analyze_cell(file, file.cell(n), options));
  }
  return out;
}

std::vector<DriftSeries> drift_series(const std::vector<CellAnalysis>& cells) {
  std::map<std::string, DriftSeries> by;
  for (const CellAnalysis& a : cells) {
    std::string label;
    for (std::size_t f = 0; f < a.info.factors.size(); ++f) {
      if (a.info.factors[f] == "outage_s") continue;
      label += (label.empty() ? "" : ", ") + a.info.factors[f] + "=" + a.info.factor_values[f];
    }
    if (label.empty()) label = fmt::format("imu_grade={}, coupling={}", a.info.imu_grade, a.info.coupling);
    DriftSeries& s = by[label];
    s.label = label;
    s.imu_grade = a.info.imu_grade;
    s.coupling = a.info.coupling;
    DriftPoint p;
    p.cell = a.info.name;
    p.outage_length = a.outage.length;
    if (a.outage.available) {
      p.horizontal = a.outage.horizontal;
      p.vertical = a.outage.vertical;
      p.cep = a.outage.cep;
      p.reconvergence_time = a.outage.reconvergence_time;
      s.points.push_back(p);
    }
  }
  std::vector<DriftSeries> out;
  for (auto& [k, s] : by) {
    std::sort(s.points.begin(), s.points.end(),
              [](const DriftPoint& x, const DriftPoint& y) { return x.outage_length < y.outage_length; });
    if (!s.points.empty()) out.push_back(s);
  }
  return out;
}

std::vector<Failure> check_campaign(const std::vector<CellAnalysis>& cells, std::string& text) {
  std::vector<Failure> all;
  for (const CellAnalysis& a : cells) {
    const std::vector<Failure> f = hard_test_failures(a);
    const int n_tests = hard_test_count(a.info.n_states, a.info.has_innovations || a.info.has_gps_whiteness);
    if (!a.matched) {
      text += fmt::format("SKIP  {}: {} ({} ok runs; {} tests would fail)\n", a.info.name,
                          a.matched_reason, a.n_ok, f.size());
      continue;
    }
    if (a.n_ok < 2) {
      text += fmt::format("FAIL  {}: fewer than 2 ok runs ({} diverged, {} failed)\n", a.info.name,
                          a.n_diverged, a.n_failed);
      all.push_back({a.info.name, "runs", "fewer than 2 ok runs"});
      continue;
    }
    if (a.n_diverged + a.n_failed > 0) {
      const std::string d = fmt::format("{} diverged and {} failed runs of {}", a.n_diverged,
                                        a.n_failed, a.info.runs);
      all.push_back({a.info.name, "run status", d});
      text += fmt::format("FAIL  {}: {}\n", a.info.name, d);
    }
    if (f.empty()) {
      text += fmt::format("PASS  {}: {} hard tests consistent ({} ok runs; ANEES mean {:.3f} for n = {})\n",
                          a.info.name, n_tests, a.n_ok, a.anees.mean_value, a.info.n_states);
    } else {
      text += fmt::format("FAIL  {}: {} of {} hard tests failed ({} ok runs)\n", a.info.name, f.size(),
                          n_tests, a.n_ok);
      for (const Failure& x : f) text += fmt::format("      {}: {}\n", x.test, x.detail);
    }
    all.insert(all.end(), f.begin(), f.end());
  }
  return all;
}

ReportResult write_report(const CampaignFile& file, const std::vector<CellAnalysis>& cells,
                          const AnalysisOptions& opt, const ReportOptions& ro) {
  ReportResult res;
  fs::create_directories(ro.out_dir);
  const fs::path dir(ro.out_dir);
  const std::vector<CellComparison> comps = compare_cells(cells, 0.05);
  const std::vector<DriftSeries> drift = drift_series(cells);
  std::string check_text;
  const std::vector<Failure> failures = check_campaign(cells, check_text);

  // Which cell/run the per-run figures show.
  std::string plot_cell = ro.plot_cell;
  if (plot_cell.empty()) {
    for (const CellAnalysis& a : cells)
      if (a.matched && a.histories) {
        plot_cell = a.info.name;
        break;
      }
    if (plot_cell.empty())
      for (const CellAnalysis& a : cells)
        if (a.histories) {
          plot_cell = a.info.name;
          break;
        }
  }

  // ---- summary.json ----
  Json j;
  j.obj();
  j.kv("file", file.path());
  j.kv("format_version", fmt::format("{}.{}", file.format_version()[0], file.format_version()[1]));
  j.kv("campaign", file.root_string("campaign_name"));
  j.kv("navmc_version", file.root_string("navmc_version"));
  j.kv("git_revision", file.root_string("git_revision"));
  j.kv("alpha", opt.alpha).kv("whiteness_lags", opt.max_lag);
  j.kv("nees_convention", "ANEES = mean NEES over ok runs, expected value n (not divided by n)");
  j.kv("verdict_convention", "optimistic = statistic above its band (filter overconfident); pessimistic = below");
  j.kv("reconvergence_definition",
       fmt::format("first time after GPS returns at which the ensemble RMS horizontal error stays at or below "
                   "{} x its mean over the {} s before the outage for {} s; reported relative to the end of the outage",
                   opt.reconvergence_factor, opt.reconvergence_window, opt.reconvergence_hold));
  j.kv("plot_cell", plot_cell).kv("plot_run", ro.plot_run);
  j.key("cells").arr();
  for (const CellAnalysis& a : cells) {
    j.obj();
    j.kv("name", a.info.name).kv("group", a.info.group).kv("index", a.info.index);
    j.kv("n_states", a.info.n_states).kv("coupling", a.info.coupling).kv("imu_grade", a.info.imu_grade);
    j.kv("filter_imu_grade", a.info.filter_imu_grade).kv("r_scale", a.info.r_scale).kv("q_scale", a.info.q_scale);
    j.key("factors").obj();
    for (std::size_t f = 0; f < a.info.factors.size(); ++f) j.kv(a.info.factors[f], a.info.factor_values[f]);
    j.end();
    double os = 0, oe = 0;
    if (a.info.outage(os, oe)) j.band("outage_s", {os, oe});
    j.kv("runs", a.info.runs).kv("ok", a.n_ok).kv("diverged", a.n_diverged).kv("failed", a.n_failed);
    j.kv("matched_model", a.matched).kv("matched_reason", a.matched_reason);
    j.kv("histories", a.histories);
    j.key("phases").arr();
    for (const std::string& p : a.phases) j.val(p);
    j.end();
    j.key("accuracy").arr();
    for (const AccuracyRow& r : a.accuracy) {
      j.obj().kv("group", r.group).kv("quantity", r.quantity).kv("unit", r.unit);
      j.key("rms").arr();
      for (const AccuracyCell& c : r.phases) j.val(c.rms);
      j.end();
      j.key("p95").arr();
      for (const AccuracyCell& c : r.phases) j.val(c.p95);
      j.end();
      j.end();
    }
    j.end();
    j.key("anees");
    json_series(j, a.anees);
    j.key("block_nees").arr();
    for (const EpochSeriesTest& b : a.blocks) json_series(j, b);
    j.end();
    if (a.nis_available) {
      j.key("nis");
      json_series(j, a.nis);
    }
    j.kv("pooled_nis", a.pooled_nis).kv("pooled_nis_dof", a.pooled_nis_dof).band("pooled_nis_band", a.pooled_nis_band);
    auto json_white = [&](const char* key, const std::vector<WhitenessSummary>& ws, bool hard) {
      j.key(key).arr();
      for (const WhitenessSummary& w : ws) {
        j.obj().kv("kind", w.kind).kv("available", w.available).kv("samples", w.samples);
        if (!w.gps_epochs) j.kv("arcs", w.arcs);
        j.kv("lag_unit", w.gps_epochs ? "GPS epochs" : "record epochs").kv("lag_interval_s", w.lag_interval_s);
        j.kv("hard_test", hard);
        if (w.available) {
          std::vector<double> lags, lag_s, pairs;
          for (std::size_t l = 0; l < w.result.rho.size(); ++l) {
            lags.push_back(static_cast<double>(l + 1));
            lag_s.push_back(static_cast<double>(l + 1) * w.lag_interval_s);
            pairs.push_back(static_cast<double>(w.result.pairs[l]));
          }
          j.kv_array("lags", lags).kv_array("lags_s", lag_s).kv_array("pairs", pairs);
          j.kv_array("rho", w.result.rho).kv_array("bound", w.result.bound);
          j.kv("z", w.result.z).kv("worst_lag", w.result.worst_lag).kv("worst_lag_s", w.result.worst_lag * w.lag_interval_s);
          j.kv("worst_ratio", w.result.worst_ratio);
          j.kv("passed", w.result.passed).kv("portmanteau_q", w.portmanteau_q).kv("portmanteau_critical", w.portmanteau_critical);
        }
        j.end();
      }
      j.end();
    };
    json_white("whiteness", a.whiteness, a.gps_whiteness.empty());
    json_white("gps_whiteness", a.gps_whiteness, true);
    j.kv("trajectory_runs", a.info.trajectory_runs);
    j.key("states").arr();
    for (const StateConsistency& s : a.states) {
      j.obj().kv("name", s.name).kv("unit", s.unit).kv("mean_normalized_variance_ratio", s.mean_normalized_ratio);
      j.kv("mean_raw_variance_ratio", s.mean_raw_ratio).kv("sigma_reduction", s.sigma_reduction);
      j.kv("weakly_observable", s.weakly_observable).kv("ratio_verdict", to_string(s.ratio_verdict));
      j.kv("ratio_passed", s.ratio_passed).kv("t_passed", s.t_passed);
      j.key("checks").arr();
      for (const StateCheck& c : s.checks) {
        j.obj().kv("checkpoint", c.checkpoint).kv("t_s", c.t).kv("variance_ratio", c.ratio.normalized);
        j.kv("raw_variance_ratio", c.ratio.raw).band("band", c.ratio.band).kv("verdict", to_string(c.ratio.verdict));
        j.kv("mean_error", c.ttest.mean).kv("t", c.ttest.t).kv("t_critical", c.ttest.critical).kv("t_passed", c.ttest.passed);
        j.end();
      }
      j.end();
      j.end();
    }
    j.end();
    const CredibilitySummary& cr = a.credibility;
    j.key("credibility").obj().kv("available", cr.available);
    if (cr.available) {
      j.kv("mean_ii_db", cr.mean_ii).kv("mean_nci_db", cr.mean_nci);
      j.kv("null_ii_mean", cr.null.ii_mean).kv("null_ii_sd", cr.null.ii_sd);
      j.kv("null_nci_mean", cr.null.nci_mean).kv("null_nci_sd", cr.null.nci_sd).kv("null_replicates", cr.null.replicates);
      j.kv("verdict", to_string(cr.verdict)).kv("passed", cr.passed);
      j.kv_array("t_s", cr.t).kv_array("ii_db", cr.ii).kv_array("nci_db", cr.nci);
      j.key("checks").arr();
      for (const CredibilityCheck& c : cr.checks)
        j.obj().kv("checkpoint", c.checkpoint).kv("t_s", c.t).kv("ii_db", c.value.ii_db).kv("nci_db", c.value.nci_db)
            .band("ii_band", c.ii_band).kv("nci_upper", c.nci_upper).kv("passed", c.passed).end();
      j.end();
    } else {
      j.kv("why_not", cr.why_not);
    }
    j.end();
    const OutageSummary& o = a.outage;
    j.key("outage").obj().kv("available", o.available);
    if (o.length > 0) {
      j.kv("start_s", o.start).kv("end_s", o.end).kv("length_s", o.length).kv("end_epoch_s", o.t_end_epoch);
      j.kv("reconvergence_time_s", o.reconvergence_time).kv("pre_outage_rms_horizontal_m", o.pre_outage_rms);
    }
    if (o.available) {
      json_dist(j, "horizontal_m", o.horizontal);
      json_dist(j, "vertical_m", o.vertical);
      j.kv("cep_m", o.cep);
      j.key("thresholds").arr();
      for (const ThresholdStat& t : o.thresholds)
        j.obj().kv("threshold_m", t.threshold_m).kv("exceeded", t.exceeded).kv("runs", t.runs)
            .band("fraction_ci95", t.fraction_ci).kv("median_time_s", t.median_time).kv("p95_time_s", t.p95_time).end();
      j.end();
    }
    j.end();
    j.kv_array("time_s", a.time).kv_array("horizontal_rms_m", a.horizontal_rms);
    j.end();
  }
  j.end();
  j.key("comparisons").arr();
  for (const CellComparison& c : comps)
    j.obj().kv("factor", c.factor).kv("cell_a", c.cell_a).kv("cell_b", c.cell_b).kv("level_a", c.level_a)
        .kv("level_b", c.level_b).kv("metric", c.metric).kv("n", c.diff.n).kv("mean_a", c.diff.mean_a)
        .kv("mean_b", c.diff.mean_b).kv("mean_diff", c.diff.mean_diff).band("ci95", {c.diff.ci_lo, c.diff.ci_hi})
        .kv("fraction_a_lower", c.diff.frac_a_lower).band("fraction_ci95", {c.diff.frac_lo, c.diff.frac_hi})
        .kv("significant", c.diff.significant()).end();
  j.end();
  j.key("drift").arr();
  for (const DriftSeries& s : drift) {
    j.obj().kv("label", s.label).kv("imu_grade", s.imu_grade).kv("coupling", s.coupling);
    j.key("points").arr();
    for (const DriftPoint& p : s.points) {
      j.obj().kv("outage_s", p.outage_length).kv("cell", p.cell).kv("cep_m", p.cep);
      j.kv("reconvergence_time_s", p.reconvergence_time);
      json_dist(j, "horizontal_m", p.horizontal);
      json_dist(j, "vertical_m", p.vertical);
      j.end();
    }
    j.end().end();
  }
  j.end();
  j.key("check").obj().kv("failures", static_cast<long long>(failures.size()));
  j.key("failed_tests").arr();
  for (const Failure& f : failures) j.obj().kv("cell", f.cell).kv("test", f.test).kv("detail", f.detail).end();
  j.end().end();
  j.end();
  res.json_path = (dir / "summary.json").string();
  {
    std::ofstream out(res.json_path);
    if (!out) throw std::runtime_error(res.json_path + ": cannot write");
    out << j.str() << '\n';
  }

  // ---- figures ----
  if (ro.plots) {
    std::string why;
    const std::string py = find_python(ro.python, why);
    std::string script = ro.plots_script;
    if (script.empty()) {
      if (const char* e = std::getenv("NAVMC_PLOTS")) script = e;
      else script = NAVMC_PLOTS_SCRIPT;
    }
    if (py.empty()) {
      res.figure_message = "figures not made: no Python 3 with matplotlib, h5py and numpy found (" + why +
                           "); install python3-matplotlib python3-h5py python3-numpy";
    } else if (!fs::exists(script)) {
      res.figure_message = "figures not made: plotting script " + script + " not found (set NAVMC_PLOTS)";
    } else {
      std::string log;
      const int rc = run_python(py, {script, file.path(), res.json_path, (dir / "figures").string(),
                                     "--cell", plot_cell, "--run", std::to_string(ro.plot_run)}, log);
      if (rc != 0) {
        res.figure_message = fmt::format("figures not made: {} exited with {}: {}", script, rc, log);
      } else {
        res.figures = true;
        std::istringstream ls(log);
        std::string line;
        while (std::getline(ls, line))
          if (line.rfind("figure: ", 0) == 0) res.figure_files.push_back("figures/" + line.substr(8));
        res.figure_message = fmt::format("{} figures in {}", res.figure_files.size(), (dir / "figures").string());
      }
    }
  } else {
    res.figure_message = "figures not requested (--no-plots)";
  }
  auto fig = [&](const std::string& name) -> std::string {
    const std::string rel = "figures/" + name;
    if (std::find(res.figure_files.begin(), res.figure_files.end(), rel) == res.figure_files.end()) return "";
    return fmt::format("\n![{}]({})\n", name, rel);
  };
  auto safe = [](std::string s) {
    for (char& c : s)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
    return s;
  };

  // ---- report.md ----
  std::ostringstream md;
  md << "# Monte Carlo analysis: " << file.root_string("campaign_name") << "\n\n";
  md << "File `" << file.path() << "` (format " << file.format_version()[0] << "." << file.format_version()[1]
     << ", written by navmc " << file.root_string("navmc_version") << ", revision "
     << file.root_string("git_revision") << ").  \n";
  const std::string desc = file.root_string("campaign_description");
  if (!desc.empty()) md << desc << "  \n";
  md << fmt::format("Significance: each test at family-wise α = {} over its own family (epochs, lags, or "
                    "states × checkpoints); `navmc check` divides α further by the number of tests.\n\n",
                    opt.alpha);
  md << "Conventions: ANEES is the mean NEES over the ok runs (expected value n, the number of states); "
        "*optimistic* means the statistic is above its band (the filter claims less uncertainty than it has), "
        "*pessimistic* below. Errors are estimate minus truth.\n\n";
  if (!res.figures) md << "> " << res.figure_message << "\n\n";

  md << "## Overview\n\n| cell | runs ok / diverged / failed | states | matched model | ANEES (mean) | "
        "consistency |\n|---|---|---|---|---|---|\n";
  for (const CellAnalysis& a : cells) {
    const std::vector<Failure> f = hard_test_failures(a);
    md << fmt::format("| {} | {} / {} / {} | {} | {} | {} | {} |\n", a.info.name, a.n_ok, a.n_diverged,
                      a.n_failed, a.info.n_states, a.matched ? "yes" : "no", f3(a.anees.mean_value),
                      f.empty() ? "all tests consistent" : fmt::format("{} test(s) fail", f.size()));
  }
  md << "\n";

  for (const CellAnalysis& a : cells) {
    md << "## Cell `" << a.info.name << "`\n\n";
    md << fmt::format("{} coupling, {} states, truth IMU `{}`, filter IMU `{}`, r_scale {}, q_scale {}. ",
                      a.info.coupling, a.info.n_states, a.info.imu_grade, a.info.filter_imu_grade,
                      a.info.r_scale, a.info.q_scale);
    double os = 0, oe = 0;
    if (a.info.outage(os, oe)) md << fmt::format("GPS outage {:.1f}–{:.1f} s ({:.1f} s). ", os, oe, oe - os);
    else md << "No GPS outage. ";
    md << fmt::format("{} ok runs of {}. Matched model: **{}** ({}).\n\n", a.n_ok, a.info.runs,
                      a.matched ? "yes" : "no", a.matched_reason);
    if (!a.matched)
      md << "> Truth and filter models differ in this cell, so the χ² bounds below do not apply: the "
            "tests measure the degradation, and their verdicts are not failures.\n\n";

    if (!a.accuracy.empty()) {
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
            "the bias estimate (estimate minus truth).\n\n";
    } else {
      md << "Accuracy table: needs per-run histories (campaign written with store = \"summary\").\n\n";
    }

    md << "### Consistency\n\n| test | statistic | band (Bonferroni) | epochs outside | verdict |\n|---|---|---|---|---|\n";
    auto row = [&](const EpochSeriesTest& s) {
      if (s.epochs == 0) return;
      md << fmt::format("| {} | mean {} (in per-epoch 95 % band: {:.0f} % of epochs) | {} | {} / {} | {} |\n", s.name,
                        f3(s.mean_value), 100.0 * s.frac_inside_95, band_str(s.band), s.outside, s.epochs,
                        verdict_words(s.verdict, s.passed) +
                            (s.passed ? "" : fmt::format(", worst {} at {:.1f} s", g4(s.worst_value), s.worst_t)));
    };
    row(a.anees);
    for (const EpochSeriesTest& b : a.blocks) row(b);
    if (a.nis_available) row(a.nis);
    md << "\n";
    if (a.pooled_nis_dof > 0)
      md << fmt::format("Pooled NIS over all epochs and runs: {:.4f} per dof ({} dof; χ² band {}). Reported only: "
                        "this band is so narrow that linearisation effects can exceed it.\n\n",
                        a.pooled_nis, a.pooled_nis_dof, band_str(a.pooled_nis_band, 4));
    for (const WhitenessSummary& w : a.gps_whiteness) {
      md << fmt::format("Whiteness of normalised {} innovations at consecutive **GPS epochs** (lags 1..{} GPS "
                        "epochs = {:.3g}..{:.3g} s; {} samples, {} pairs at lag 1; pooled over the ok runs; "
                        "hard test): ρ(l) = ",
                        w.kind, w.result.rho.size(), w.lag_interval_s,
                        w.lag_interval_s * static_cast<double>(w.result.rho.size()), w.samples,
                        w.result.pairs.empty() ? 0 : w.result.pairs[0]);
      for (std::size_t l = 0; l < w.result.rho.size(); ++l) md << (l ? ", " : "") << fmt::format("{:+.4f}", w.result.rho[l]);
      md << fmt::format("; bound ±{:.4f} at lag 1 (z = {:.3f}/√N_l, Bonferroni over lags). Portmanteau Q = {:.1f} "
                        "(χ²({}) critical {:.1f}). Verdict: {}.\n\n",
                        w.result.bound.empty() ? 0.0 : w.result.bound[0], w.result.z, w.portmanteau_q,
                        w.result.rho.size(), w.portmanteau_critical,
                        w.result.passed ? "white"
                                        : fmt::format("**not white** at lag {} ({:.3g} s, {:.2f} × bound, {})",
                                                      w.result.worst_lag, w.result.worst_lag * w.lag_interval_s,
                                                      w.result.worst_ratio,
                                                      w.result.positive ? "positively correlated" : "negatively correlated"));
    }
    for (const WhitenessSummary& w : a.whiteness) {
      if (!w.available) continue;
      md << fmt::format("Whiteness of normalised {} innovations at consecutive record epochs (lag {:.3g} s{}; {} "
                        "per-channel arcs, {} samples): ρ̄(1..{}) = ",
                        w.kind, w.lag_interval_s, a.gps_whiteness.empty() ? "" : ", reported only", w.arcs,
                        w.samples, w.result.rho.size());
      for (std::size_t l = 0; l < w.result.rho.size(); ++l) md << (l ? ", " : "") << fmt::format("{:+.3f}", w.result.rho[l]);
      md << fmt::format("; bound ±{:.3f} at lag 1 (z = {:.3f}, Bonferroni over lags). Portmanteau Q = {:.1f} "
                        "(χ²({}) critical {:.1f}). Verdict: {}.\n\n",
                        w.result.bound.empty() ? 0.0 : w.result.bound[0], w.result.z, w.portmanteau_q,
                        w.result.rho.size(), w.portmanteau_critical,
                        w.result.passed ? "white"
                                        : fmt::format("**not white** at lag {} ({:.2f} × bound, {})", w.result.worst_lag,
                                                      w.result.worst_ratio,
                                                      w.result.positive ? "positively correlated" : "negatively correlated"));
    }
    md << "Per-state error variance ÷ filter variance (normalised: mean of (e/σ)², band from χ²(N)/N at "
          "α / (states × checkpoints)), and the mean-error t-statistic:\n\n";
    md << "| state | ratio (time mean) | raw ratio | σ end/start |";
    if (!a.states.empty())
      for (const StateCheck& c : a.states[0].checks) md << " " << c.checkpoint << " ratio / t |";
    md << " verdict |\n|---|---|---|---|";
    if (!a.states.empty())
      for (std::size_t i = 0; i < a.states[0].checks.size(); ++i) md << "---|";
    md << "---|\n";
    for (const StateConsistency& s : a.states) {
      md << fmt::format("| {} | {} | {} | {} |", s.name, f3(s.mean_normalized_ratio), f3(s.mean_raw_ratio),
                        f3(s.sigma_reduction));
      for (const StateCheck& c : s.checks)
        md << fmt::format(" {} / {:+.2f} |", f3(c.ratio.normalized), c.ttest.t);
      std::string v = verdict_words(s.ratio_verdict, s.ratio_passed);
      if (!s.t_passed) v += ", biased mean";
      if (s.weakly_observable) v += " (weakly observable: σ barely reduced, verdict mostly reflects P0)";
      md << " " << v << " |\n";
    }
    if (!a.states.empty() && !a.states[0].checks.empty())
      md << fmt::format("\nBands at the checkpoints: ratio {}; |t| ≤ {:.2f}.\n\n", band_str(a.states[0].checks[0].ratio.band),
                        a.states[0].checks[0].ttest.critical);
    const CredibilitySummary& cr = a.credibility;
    if (cr.available) {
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
    } else {
      md << "Li–Zhao credibility: not computed — " << cr.why_not << ".\n\n";
    }
    const std::vector<Failure> f = hard_test_failures(a);
    if (a.matched) {
      if (f.empty()) md << "**Verdict: consistent** (every hard test passes).\n\n";
      else {
        md << "**Verdict: inconsistent.** Failed tests:\n\n";
        for (const Failure& x : f) md << "- " << x.test << ": " << x.detail << "\n";
        md << "\n";
      }
    } else if (!f.empty()) {
      md << "Tests outside their bounds (expected with mismatched models):\n\n";
      for (const Failure& x : f) md << "- " << x.test << ": " << x.detail << "\n";
      md << "\n";
    }
    bool weak = false;
    for (const StateConsistency& s : a.states) weak = weak || s.weakly_observable;
    if (weak)
      md << "Caveat: bias states whose filter σ fell by less than half over the run are weakly observable; "
            "their tests mostly check that the truth biases were drawn from P0, not that the filter learns them.\n\n";

    const OutageSummary& o = a.outage;
    if (o.available) {
      md << fmt::format("### Outage ({:.1f} s)\n\nError at the end of the outage (epoch {:.1f} s), over {} runs "
                        "(95 % order-statistic CIs in brackets):\n\n",
                        o.length, o.t_end_epoch, o.horizontal.n);
      md << "| error | median | 95 % | 99 % | RMS | max |\n|---|---|---|---|---|---|\n";
      md << fmt::format("| horizontal (m) | {} {} | {} {} | {} {} | {} | {} |\n", g4(o.horizontal.p50), ci_str(o.horizontal.p50_ci),
                        g4(o.horizontal.p95), ci_str(o.horizontal.p95_ci), g4(o.horizontal.p99),
                        ci_str(o.horizontal.p99_ci), g4(o.horizontal.rms), g4(o.horizontal.max));
      md << fmt::format("| vertical (m) | {} {} | {} {} | {} {} | {} | {} |\n\n", g4(o.vertical.p50), ci_str(o.vertical.p50_ci),
                        g4(o.vertical.p95), ci_str(o.vertical.p95_ci), g4(o.vertical.p99), ci_str(o.vertical.p99_ci),
                        g4(o.vertical.rms), g4(o.vertical.max));
      md << fmt::format("CEP (median horizontal radial error) {} m. Reconvergence time after GPS returns: {} s "
                        "(ensemble RMS horizontal error back within {} × its pre-outage level of {} m for {} s).\n\n",
                        g4(o.cep), g4(o.reconvergence_time), opt.reconvergence_factor, g4(o.pre_outage_rms),
                        opt.reconvergence_hold);
      md << "| horizontal threshold (m) | runs exceeding during the outage | fraction (95 % CI) | median time (s) | 95 % time (s) |\n|---|---|---|---|---|\n";
      for (const ThresholdStat& t : o.thresholds)
        md << fmt::format("| {} | {} / {} | {:.2f} {} | {} | {} |\n", g4(t.threshold_m), t.exceeded, t.runs,
                          t.runs ? static_cast<double>(t.exceeded) / static_cast<double>(t.runs) : 0.0,
                          band_str(t.fraction_ci, 2), std::isinf(t.median_time) ? "not reached" : f1(t.median_time),
                          std::isinf(t.p95_time) ? "not reached" : f1(t.p95_time));
      md << "\n(Times are measured from the start of the outage; \"not reached\" means fewer than that fraction of runs crossed the threshold.)\n\n";
    }
    const std::string c = safe(a.info.name);
    md << fig("anees_" + c + ".png") << fig("envelopes_" + c + ".png") << fig("innovations_" + c + ".png");
    if (a.info.trajectory_runs > 0) {
      const int tr = ro.plot_run >= 0 && ro.plot_run < a.info.trajectory_runs ? ro.plot_run : 0;
      std::string figs;
      for (const char* g : {"position", "velocity", "attitude", "accel_bias", "gyro_bias", "clock"})
        figs += fig(fmt::format("truth_vs_estimate_run{}_{}_{}.png", tr, g, c));
      if (!figs.empty())
        md << "\nEstimated vs true navigation states, run " << tr
           << " (paper figures 8-1 to 8-15; outage shaded):\n" << figs;
    } else if (res.figures) {
      md << "\n(No estimated-vs-true figures: the file stores no truth/estimate histories — format 1.0, or "
            "`[output] trajectory_runs = 0`.)\n";
    }
    if (a.info.name == plot_cell) {
      md << "\nRun " << ro.plot_run << " of this cell (estimate minus truth with the filter's ±3σ):\n";
      for (const char* g : {"position", "velocity", "attitude", "accel_bias", "gyro_bias", "clock"})
        md << fig(fmt::format("run{}_{}_{}.png", ro.plot_run, g, c));
    }
    md << "\n";
  }

  if (!drift.empty()) {
    md << "## Drift versus outage length\n\nHorizontal and vertical error at the end of the outage "
          "(median / 95 % / 99 % over runs), CEP and reconvergence time.\n\n";
    md << "| series | outage (s) | horizontal median / 95 % / 99 % (m) | CEP (m) | vertical median / 95 % / 99 % (m) | reconvergence (s) |\n|---|---|---|---|---|---|\n";
    for (const DriftSeries& s : drift)
      for (const DriftPoint& p : s.points)
        md << fmt::format("| {} | {} | {} / {} / {} | {} | {} / {} / {} | {} |\n", s.label, g4(p.outage_length),
                          g4(p.horizontal.p50), g4(p.horizontal.p95), g4(p.horizontal.p99), g4(p.cep),
                          g4(p.vertical.p50), g4(p.vertical.p95), g4(p.vertical.p99), g4(p.reconvergence_time));
    md << fig("drift_vs_outage.png") << "\n";
  }
  if (!comps.empty()) {
    md << "## Paired comparisons (common random numbers: run i of every cell shares its noise)\n\n"
          "Difference A − B of a per-run metric, mean with its 95 % t-interval, and the fraction of runs in "
          "which A is lower (Wilson 95 %).\n\n";
    md << "| factor | cell A | cell B | metric | mean A | mean B | A − B (95 % CI) | runs with A < B | significant |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const CellComparison& c : comps)
      md << fmt::format("| {} | {} | {} | {} | {} | {} | {} [{}, {}] | {:.0f} % [{:.0f}, {:.0f}] | {} |\n", c.factor,
                        c.cell_a, c.cell_b, c.metric, g4(c.diff.mean_a), g4(c.diff.mean_b), g4(c.diff.mean_diff),
                        g4(c.diff.ci_lo), g4(c.diff.ci_hi), 100 * c.diff.frac_a_lower, 100 * c.diff.frac_lo,
                        100 * c.diff.frac_hi, c.diff.significant() ? "yes" : "no");
    md << "\n";
  }
  md << "## Check\n\n```\n" << check_text << "```\n\n";
  md << "## Definitions\n\n"
        "- ANEES(k) = (1/N) Σ NEES_i(k); N·ANEES ~ χ²(N n); band χ²_{Nn}(α/2K)/N … χ²_{Nn}(1 − α/2K)/N over the K epochs "
        "(Bonferroni). Block NEES likewise with n = 3 (2 for the clock).\n"
        "- Pooled NIS(k) = Σ_i NIS_i(k) / Σ_i m_i(k) against χ²_M(α/2K)/M … with M = Σ_i m_i(k) (variable dof).\n"
        "- Whiteness: ρ̄(l) = Σ z(k)z(k+l) / √(Σ z(k)² Σ z(k+l)²) over every per-satellite arc of normalised innovations "
        "z = ν/√S at consecutive record epochs; bound ±z/√K_l, z = Φ⁻¹(1 − α/2L).\n"
        "- Variance ratio: (1/N) Σ (e_i/σ_i)² ~ χ²(N)/N; raw ratio = ensemble variance / mean filter variance.\n"
        "- t = ē/(s/√N) ~ t(N − 1).\n"
        "- Li–Zhao: γ_i = 10 log₁₀[(e_iᵀP_i⁻¹e_i)/(e_iᵀΣ̂⁻¹e_i)], Σ̂ = (1/N) Σ e_i e_iᵀ; II = mean γ_i, NCI = mean |γ_i|; "
        "bands from a simulated null (Gaussian errors, consistent filter) with the same N and n.\n"
        "- Percentile CIs: order statistics x_(l), x_(u) with binomial tail probabilities ≤ 2.5 % each.\n"
        "- CEP: median of √(ΔN² + ΔE²). Reconvergence: first time after GPS returns at which the ensemble RMS horizontal "
        "error stays within the factor of its pre-outage level for the hold time.\n";
  res.report_path = (dir / "report.md").string();
  std::ofstream out(res.report_path);
  if (!out) throw std::runtime_error(res.report_path + ": cannot write");
  out << md.str();
  return res;
}

}  // namespace navmc::analysis
