// `navmc analyze OUT.h5 [-o DIR]`: report.md, summary.json and figures of a campaign.
// `navmc check OUT.h5 [--alpha A]`: consistency verdict of the matched-model cells.
//
// Exit codes: analyze 0 written (whatever the verdicts), 2 bad input file / cell name, 1 runtime
// error. check 0 every matched-model cell consistent, 3 a matched-model cell failed a test (or
// has diverged runs, or there is no matched-model cell), 2 bad input, 1 runtime error.
#include "commands.hpp"

#include "navmc/analysis/report.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::app {
namespace {

constexpr const char* kMatchedRule =
    "A cell is matched-model (truth and filter share every stochastic model, so the chi-square "
    "bounds apply) when named with --matched, or when the file says so (cell attribute "
    "matched_model, written by `navmc run` since format 1.1 with its reason, see "
    "montecarlo/SCHEMA.md), or for 1.0 files by this rule: r_scale = q_scale = 1, filter IMU grade = truth IMU grade, "
    "the truth IMU has no term the filter does not model (fixed bias, scale factor, misalignment, "
    "g-sensitivity, quantization), no correlated GPS errors (iono, tropo, sat_clock, multipath "
    "off), filter.init = \"truth\" (initial errors drawn from P0) and no jamming. Other cells are "
    "reported but never fail the check.";

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      v.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw CLI::ValidationError("--thresholds-m", "not a comma-separated list of numbers: " + s);
    }
  }
  return v;
}

// Map input problems to exit code 2 with one message.
template <typename F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const analysis::AnalysisInputError& e) {
    std::fprintf(stderr, "navmc: input error: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void add_analyze_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string file;
    std::string out_dir = "analysis";
    std::vector<std::string> cells;
    std::string plot_cell;
    int plot_run = 0;
    bool no_plots = false;
    std::string thresholds = "1,5,10,50";
    analysis::AnalysisOptions analysis;
    std::string python;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "analyze", "Turn a campaign file into DIR/report.md, DIR/summary.json and DIR/figures/*.png");
  sub->add_option("file", opt->file, "Campaign results file written by `navmc run`")->required();
  sub->add_option("-o,--out", opt->out_dir, "Output directory (created)")->capture_default_str();
  sub->add_option("--cell", opt->cells, "Analyse only these cells (name, cell_NNNN or index; repeatable)");
  sub->add_option("--plot-cell", opt->plot_cell, "Cell whose run is plotted (default: first matched cell)");
  sub->add_option("--plot-run", opt->plot_run, "Run index plotted in the per-run figures")->capture_default_str();
  sub->add_flag("--no-plots", opt->no_plots, "Do not call the Python plotting script");
  sub->add_option("--python", opt->python, "Python interpreter with matplotlib, h5py, numpy");
  sub->add_option("--alpha", opt->analysis.alpha, "Family-wise significance of each test")
      ->check(CLI::Range(1e-9, 0.5))->capture_default_str();
  sub->add_option("--thresholds-m", opt->thresholds,
                  "Horizontal error thresholds for time-to-exceed during outages (m, comma-separated)")
      ->capture_default_str();
  sub->add_option("--lags", opt->analysis.max_lag, "Whiteness lags 1..L")->check(CLI::Range(1, 100))->capture_default_str();
  sub->add_option("--reconvergence-factor", opt->analysis.reconvergence_factor,
                  "Reconvergence: RMS horizontal error within this factor of its pre-outage level")
      ->check(CLI::Range(1.0, 100.0))->capture_default_str();
  sub->add_option("--reconvergence-hold-s", opt->analysis.reconvergence_hold,
                  "Reconvergence: ... for this long (s)")->check(CLI::Range(0.0, 1e6))->capture_default_str();
  sub->add_option("--matched", opt->analysis.matched_cells, "Treat these cells as matched-model (repeatable)");
  sub->footer(kMatchedRule);
  sub->callback([opt, &action] {
    action = [opt] {
      return guarded([&] {
        opt->analysis.thresholds_m = parse_list(opt->thresholds);
        const analysis::CampaignFile file(opt->file);
        const std::vector<analysis::CellAnalysis> cells =
            analysis::analyze_campaign(file, opt->analysis, opt->cells);
        analysis::ReportOptions ro;
        ro.out_dir = opt->out_dir;
        ro.plot_cell = opt->plot_cell;
        ro.plot_run = opt->plot_run;
        ro.plots = !opt->no_plots;
        ro.python = opt->python;
        if (!ro.plot_cell.empty()) ro.plot_cell = file.cell(ro.plot_cell).name;
        const analysis::ReportResult r = analysis::write_report(file, cells, opt->analysis, ro);
        fmt::print("wrote {}\nwrote {}\n{}\n", r.report_path, r.json_path, r.figure_message);
        return 0;
      });
    };
  });
}

void add_check_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string file;
    std::vector<std::string> cells;
    analysis::AnalysisOptions analysis;
    bool all = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "check", "Run the consistency tests; exit 3 when a matched-model cell is inconsistent");
  sub->add_option("file", opt->file, "Campaign results file written by `navmc run`")->required();
  sub->add_option("--alpha", opt->analysis.alpha,
                  "Family-wise false-alarm probability per cell, split over its tests (Bonferroni)")
      ->check(CLI::Range(1e-9, 0.5))->capture_default_str();
  sub->add_option("--cell", opt->cells, "Check only these cells (repeatable)");
  sub->add_option("--matched", opt->analysis.matched_cells, "Treat these cells as matched-model (repeatable)");
  sub->add_flag("--all", opt->all, "Treat every cell as matched-model");
  sub->footer(std::string(kMatchedRule) +
              " Tests per cell: ANEES, block NEES (position, velocity, attitude, accel bias, gyro bias, "
              "clock), pooled NIS, per-state variance ratio, mean-error t, Li-Zhao II/NCI, whiteness "
              "(pseudorange, rate); alpha is divided by their number.");
  sub->callback([opt, &action] {
    action = [opt] {
      return guarded([&] {
        const analysis::CampaignFile file(opt->file);
        opt->analysis.all_matched = opt->all;
        // Bonferroni across the tests of a cell: each test gets alpha / (number of tests).
        const double family = opt->analysis.alpha;
        int n_tests = 1;
        for (const analysis::CellInfo& c : file.cells())
          n_tests = std::max(n_tests, analysis::hard_test_count(c.n_states, c.has_innovations || c.has_gps_whiteness));
        opt->analysis.alpha = family / n_tests;
        const std::vector<analysis::CellAnalysis> cells =
            analysis::analyze_campaign(file, opt->analysis, opt->cells);
        std::string text;
        const std::vector<analysis::Failure> failures = analysis::check_campaign(cells, text);
        int matched = 0;
        for (const analysis::CellAnalysis& a : cells) matched += a.matched;
        std::fputs(text.c_str(), stdout);
        fmt::print("alpha {} per cell, {:.3g} per test ({} tests)\n", family, opt->analysis.alpha, n_tests);
        if (matched == 0) {
          fmt::print("check: no matched-model cell to test (see `navmc check --help`)\n");
          return 3;
        }
        if (!failures.empty()) {
          fmt::print("check: INCONSISTENT ({} failed test(s) in matched-model cells)\n", failures.size());
          return 3;
        }
        fmt::print("check: consistent ({} matched-model cell(s))\n", matched);
        return 0;
      });
    };
  });
}

}  // namespace navmc::app
