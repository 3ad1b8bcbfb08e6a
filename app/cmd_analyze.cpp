// `navmc analyze OUT.h5 [-o DIR]`: report.md, summary.json and figures of a campaign.
// `navmc check OUT.h5 [--alpha A]`: consistency verdict of the matched-model cells.
// Both evaluate the same hard tests at the same significance (analysis/hard_tests.hpp); the
// help texts below are generated from the rule and the test list they describe.
#include "cli_checks.hpp"
#include "commands.hpp"
#include "output_policy.hpp"

#include "navmc/analysis/report.hpp"
#include "navmc/montecarlo/matched_model.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::app {
namespace {

std::string matched_rule_text() {
  std::string s =
      "Matched-model cells (truth and filter share every stochastic model, so the chi-square bounds "
      "apply): those named with --matched, else those the file marks so (cell attribute matched_model, "
      "written by `navmc run` since format 1.1 with its reason, montecarlo/SCHEMA.md), else, for 1.0 "
      "files, those for which the same rule holds on the cell's scenario rebuilt from the stored campaign "
      "text. The rule:";
  int i = 0;
  for (const mc::MatchedModelCondition& c : mc::matched_model_conditions()) s += fmt::format(" ({}) {};", ++i, c.text);
  s.back() = '.';
  return s + " Other cells are reported but never fail the check.";
}

std::string check_footer() {
  return matched_rule_text() + "\n\nHard tests per cell: " + analysis::hard_test_kinds_text() +
         ". --alpha is the family-wise false-alarm probability of one cell, split equally over its hard "
         "tests (Bonferroni); `navmc analyze` uses the same split, so its report states the same verdicts. "
         "A test that cannot be evaluated (no epoch with ok runs, no samples, too few runs) has no "
         "verdict and is never a pass; a cell with fewer than " +
         std::to_string(analysis::kMinOkRuns) +
         " ok runs has no verdict.\n\n"
         "Exit codes: 0 every matched-model cell consistent; 1 runtime error; 2 bad input file or cell "
         "name; " +
         std::to_string(analysis::kCheckInconsistent) +
         " inconsistent (a matched-model cell failed a hard test, or has diverged or failed runs); " +
         std::to_string(analysis::kCheckNoVerdict) +
         " nothing to test or no verdict (no matched-model cell, or one without a verdict and none "
         "inconsistent); " +
         std::to_string(analysis::kCheckIncomplete) +
         " the file is incomplete (root state not \"complete\": a killed, interrupted or failed campaign; "
         "finish it with `navmc run ... --resume`, or pass --completed-runs-only to check its completed runs).";
}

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

void add_alpha_option(CLI::App* sub, double& alpha) {
  sub->add_option("--alpha", alpha,
                  "Family-wise false-alarm probability of one cell, split over its hard tests (Bonferroni)")
      ->check(number_in(1e-9, 0.5, "probability"))
      ->capture_default_str();
}

// One window option for analyze and check, so both state the same verdicts over the same epochs.
void add_from_option(CLI::App* sub, std::optional<double>& from_s) {
  sub->add_option("--from-s", from_s,
                  "Analyse only the record epochs with t >= T0 (s since run start, e.g. after convergence): every "
                  "statistic, verdict and figure; recorded in report.md and summary.json (from_s). The GPS-epoch "
                  "whiteness sums cover whole runs, so with a window whiteness is tested on the stored innovations "
                  "(no verdict without them); outage statistics need T0 <= the outage start. A T0 beyond a cell's "
                  "last epoch is an input error (exit 2)")
      ->type_name("T0")
      ->check(number_in(0.0, 1e12, "s since run start"));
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
    bool force = false;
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
  sub->add_flag("--force", opt->force, "Overwrite report.md / summary.json already in the output directory");
  add_alpha_option(sub, opt->analysis.alpha);
  add_from_option(sub, opt->analysis.from_s);
  sub->add_option("--thresholds-m", opt->thresholds,
                  "Horizontal error thresholds for time-to-exceed during outages (m, comma-separated)")
      ->capture_default_str();
  sub->add_option("--lags", opt->analysis.max_lag, "Record-epoch whiteness lags 1..L")
      ->check(number_in(1, 100, "record epochs"))
      ->capture_default_str();
  sub->add_option("--reconvergence-factor", opt->analysis.reconvergence_factor,
                  "Reconvergence: RMS horizontal error within this factor of its pre-outage level")
      ->check(number_in(1.0, 100.0, "-"))->capture_default_str();
  sub->add_option("--reconvergence-hold-s", opt->analysis.reconvergence_hold,
                  "Reconvergence: ... for this long (s)")->check(number_in(0.0, 1e6, "s"))->capture_default_str();
  sub->add_option("--matched", opt->analysis.matched_cells, "Treat these cells as matched-model (repeatable)");
  sub->footer(matched_rule_text() +
              "\n\nExit codes: 0 report written (whatever the verdicts; an incomplete file is analysed from its "
              "completed runs and says so first); 1 runtime error; 2 bad input file or cell name.");
  sub->callback([opt, &action] {
    action = [opt] {
      return guarded([&] {
        opt->analysis.thresholds_m = parse_list(opt->thresholds);
        prepare_result_directory(opt->out_dir, {"report.md", "summary.json"}, opt->force, "-o");
        const analysis::CampaignFile file(opt->file);
        std::fputs(analysis::incomplete_notice(analysis::file_state(file), file.path()).c_str(), stdout);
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
    bool completed_runs_only = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "check", "Run the consistency tests; exit 3 when a matched-model cell is inconsistent (see below)");
  sub->add_option("file", opt->file, "Campaign results file written by `navmc run`")->required();
  add_alpha_option(sub, opt->analysis.alpha);
  add_from_option(sub, opt->analysis.from_s);
  sub->add_option("--cell", opt->cells, "Check only these cells (repeatable)");
  sub->add_option("--matched", opt->analysis.matched_cells, "Treat these cells as matched-model (repeatable)");
  sub->add_flag("--all", opt->all, "Treat every cell as matched-model");
  sub->add_flag("--completed-runs-only", opt->completed_runs_only,
                "Check the completed runs of an incomplete file (killed, interrupted or failed campaign)");
  sub->footer(check_footer());
  sub->callback([opt, &action] {
    action = [opt] {
      return guarded([&] {
        const analysis::CampaignFile file(opt->file);
        const analysis::FileState state = analysis::file_state(file);
        std::fputs(analysis::incomplete_notice(state, file.path()).c_str(), stdout);
        if (!state.complete && !opt->completed_runs_only) {
          fmt::print("check: NOT CHECKED: the file is incomplete (pass --completed-runs-only to check its {} "
                     "completed runs)\n",
                     state.runs_done);
          return static_cast<int>(analysis::kCheckIncomplete);
        }
        opt->analysis.all_matched = opt->all;
        const std::vector<analysis::CellAnalysis> cells =
            analysis::analyze_campaign(file, opt->analysis, opt->cells);
        const analysis::CheckResult r = analysis::check_campaign(cells);
        std::fputs(r.text.c_str(), stdout);
        const int code = r.exit_code();
        if (code == analysis::kCheckInconsistent)
          fmt::print("check: INCONSISTENT ({} failed test(s) in {} of {} matched-model cell(s))\n", r.failures.size(),
                     r.inconsistent, r.matched);
        else if (r.matched == 0)
          fmt::print("check: NO VERDICT: no matched-model cell to test (see `navmc check --help`)\n");
        else if (code == analysis::kCheckNoVerdict)
          fmt::print("check: NO VERDICT ({} of {} matched-model cell(s) could not be evaluated)\n", r.no_verdict,
                     r.matched);
        else
          fmt::print("check: consistent ({} matched-model cell(s){})\n", r.matched,
                     state.complete ? "" : ", completed runs only");
        return code;
      });
    };
  });
}

}  // namespace navmc::app
