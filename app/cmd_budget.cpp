// `navmc budget [SCENARIO] -o DIR [--at-s T ...] [--force] [--no-plots] [--python PY]`: the
// LinCov error budget (lincov/budget.hpp) as report.md, summary.json and a stacked figure.
#include "cli_checks.hpp"
#include "commands.hpp"
#include "output_policy.hpp"
#include "scenario_source.hpp"

#include "navmc/config/python_script.hpp"
#include "navmc/lincov/budget.hpp"
#include "navmc/run/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>

namespace navmc::app {

namespace {

constexpr const char* kBudgetHelp = R"(Error budget by linear covariance analysis (see `navmc lincov --help`): one LinCov pass per
error-source group with only that group on (initial position/velocity/attitude/clock errors,
initial error (fixed) ([filter.initial_error]), accelerometer VRW, gyro ARW, turn-on / Gauss-Markov / random-walk biases, scale factors,
misalignments, g-sensitivity, fixed IMU errors, receiver clock, iono, tropo, satellite clock,
multipath, tracking noise). The filter's gains do not depend on the truth, so the groups'
variances add up to the total (checked; summary.json `max_sum_error`). IMU quantization is not
a group: with residual carry-over its error stays below one LSB. --split-axes splits the IMU
groups per body axis (x, y, z; misalignment and g-sensitivity by the axis they corrupt).
The two deterministic groups (fixed IMU errors, fixed initial errors) add mean errors m_imu +
m_init = m; each gets the share m_g . m of the mean square m . m (its mean^2 when alone), so the
sum stays exact; a share is negative when the two offsets cancel (listed in the all-quantities
table, left out of the ranking). Loose coupling and filter.init = "lsq": the fix errors belong to
the GPS error groups and tracking noise.

Evaluated at the last GPS epoch of every scheduled outage, at the end of the run and at each
--at-s time (nearest GPS epoch). Quantities: horizontal (north^2 + east^2) and vertical position
error (m), horizontal and vertical velocity error (m/s), roll, pitch, yaw error (deg); a
group's share is its variance over the total variance, its "RMS" the square root of its variance.

Output in DIR: report.md (ranked table per time), summary.json (every number), budget.csv
(contributions to the horizontal position variance over time) and figures/budget.png (stacked
variance over time; needs Python 3 with matplotlib and numpy, else skipped with a message).
Exit codes: 0 written; 2 bad scenario, unsupported filter or command line; 1 runtime error.)";

// Groups ranked by their contribution to quantity q at record k, largest first.
std::vector<std::size_t> ranked(const lincov::Budget& b, std::size_t k, std::size_t q) {
  std::vector<std::size_t> idx(b.groups.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) {
    return b.contribution[x][k][q] > b.contribution[y][k][q];
  });
  return idx;
}

std::string report_markdown(const Scenario& sc, const lincov::Budget& b, double secs, bool split) {
  std::string md = fmt::format("# Error budget: scenario '{}'\n\n", sc.name);
  md += fmt::format("LinCov passes: 1 total + one per source group{}, {:.2f} s. Sum of the groups' variances = total "
                    "to {:.1e} (relative, worst record and quantity).\n\n",
                    split ? " and IMU body axis" : "", secs, b.max_sum_error);
  for (std::size_t i = 0; i < b.times.size(); ++i) {
    const std::size_t k = b.time_record[i];
    md += fmt::format("## t = {:.1f} s ({})\n\n", b.t[k], b.times[i].reason);
    md += "| quantity | total RMS |\n|---|---|\n";
    for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q)
      md += fmt::format("| {} | {:.4g} {} |\n", lincov::kBudgetQuantityNames[q], std::sqrt(b.total[k][q]),
                        lincov::kBudgetQuantityUnits[q]);
    md += "\nHorizontal position error, sources ranked by variance:\n\n| rank | source | RMS (m) | share of variance |\n|---|---|---|---|\n";
    int rank = 0;
    for (std::size_t g : ranked(b, k, lincov::kHorizontalPosition)) {
      const double v = b.contribution[g][k][lincov::kHorizontalPosition];
      if (!(v > 0.0)) continue;  // a negative deterministic share: in the table below
      md += fmt::format("| {} | {} | {:.4g} | {:.1f} % |\n", ++rank, b.labels[g],
                        std::sqrt(v), 100.0 * v / b.total[k][lincov::kHorizontalPosition]);
    }
    md += "\nAll quantities (share of variance, %):\n\n| source |";
    for (const char* n : lincov::kBudgetQuantityNames) md += fmt::format(" {} |", n);
    md += "\n|---|";
    for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q) md += "---|";
    md += "\n";
    for (std::size_t g : ranked(b, k, lincov::kHorizontalPosition)) {
      md += fmt::format("| {} |", b.keys[g]);
      for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q)
        md += b.total[k][q] > 0.0 ? fmt::format(" {:.1f} |", 100.0 * b.contribution[g][k][q] / b.total[k][q]) : " - |";
      md += "\n";
    }
    md += "\n";
  }
  return md;
}

std::string summary_json(const Scenario& sc, const lincov::Budget& b) {
  std::string j = fmt::format("{{\n  \"scenario\": \"{}\",\n  \"imu_grade\": \"{}\",\n  \"max_sum_error\": {:.6e},\n",
                              sc.name, sc.imu_grade, b.max_sum_error);
  j += "  \"quantities\": [";
  for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q)
    j += fmt::format("{}{{\"name\": \"{}\", \"unit\": \"{}\"}}", q ? ", " : "", lincov::kBudgetQuantityNames[q],
                     lincov::kBudgetQuantityUnits[q]);
  j += "],\n  \"times\": [\n";
  for (std::size_t i = 0; i < b.times.size(); ++i) {
    const std::size_t k = b.time_record[i];
    j += fmt::format("    {{\"t_s\": {:.6g}, \"reason\": \"{}\", \"total_variance\": [", b.t[k], b.times[i].reason);
    for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q) j += fmt::format("{}{:.9e}", q ? ", " : "", b.total[k][q]);
    j += "],\n     \"sources\": [\n";
    const auto order = ranked(b, k, lincov::kHorizontalPosition);
    for (std::size_t r = 0; r < order.size(); ++r) {
      const std::size_t g = order[r];
      j += fmt::format("       {{\"key\": \"{}\", \"label\": \"{}\", \"variance\": [", b.keys[g],
                       b.labels[g]);
      for (std::size_t q = 0; q < lincov::kBudgetQuantities; ++q)
        j += fmt::format("{}{:.9e}", q ? ", " : "", b.contribution[g][k][q]);
      j += r + 1 < order.size() ? "]},\n" : "]}\n";
    }
    j += i + 1 < b.times.size() ? "     ]},\n" : "     ]}\n";
  }
  j += "  ]\n}\n";
  return j;
}

std::string budget_csv(const lincov::Budget& b) {
  std::string c = "t_s,total";
  for (const std::string& k : b.keys) c += "," + k;
  c += "\n";
  for (std::size_t k = 0; k < b.t.size(); ++k) {
    c += fmt::format("{:.6g},{:.9e}", b.t[k], b.total[k][lincov::kHorizontalPosition]);
    for (std::size_t g = 0; g < b.groups.size(); ++g) c += fmt::format(",{:.9e}", b.contribution[g][k][lincov::kHorizontalPosition]);
    c += "\n";
  }
  return c;
}

void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream f(p);
  f << s;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

std::string make_figure(const std::string& python, const std::filesystem::path& dir) {
  std::string why;
  const std::string py = find_python(python, {"matplotlib", "numpy"}, why);
  if (py.empty()) return "figure not made: no Python 3 with matplotlib and numpy found (" + why + ")";
  const char* e = std::getenv("NAVMC_BUDGET_PLOT");
  const std::string script = e && *e ? e : NAVMC_BUDGET_PLOT_SCRIPT;
  if (!std::filesystem::exists(script)) return "figure not made: plotting script " + script + " not found";
  std::string log;
  const int rc = run_python(py, {script, (dir / "budget.csv").string(), (dir / "figures" / "budget.png").string()}, log);
  if (rc != 0) return fmt::format("figure not made: {} exited with {}: {}", script, rc, log);
  return "figure: " + (dir / "figures" / "budget.png").string();
}

}  // namespace

void add_budget_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string scenario_file;
    std::string cell;
    std::string out_dir;
    std::vector<double> at_s;
    bool force = false;
    bool no_plots = false;
    bool split_axes = false;
    std::string python;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("budget", "Error budget by LinCov: each source's share of the position, velocity and attitude error");
  sub->footer(kBudgetHelp);
  sub->add_option("scenario", opt->scenario_file, "Scenario TOML file (default: the built-in 6-minute flight)")
      ->check(CLI::ExistingFile);
  sub->add_option("--cell", opt->cell, "Treat the file as a campaign and analyse this cell (its name as `navmc run` prints it, e.g. \"outage_s=60\")");
  sub->add_option("-o,--output", opt->out_dir, "Output directory")->required();
  sub->add_option("--at-s", opt->at_s, "Extra evaluation times (s since run start)");
  sub->add_flag("--force", opt->force, "Overwrite report.md / summary.json in DIR");
  sub->add_flag("--split-axes", opt->split_axes, "Split the IMU groups per body axis (x, y, z; misalignment and g-sensitivity by the axis they corrupt)");
  sub->add_flag("--no-plots", opt->no_plots, "Do not call the Python plotting script");
  sub->add_option("--python", opt->python, "Python interpreter with matplotlib and numpy");
  sub->callback([opt, &action] {
    action = [opt] {
      const std::filesystem::path dir(opt->out_dir);
      prepare_result_directory(dir, {"report.md", "summary.json"}, opt->force, "-o");
      const Scenario sc = load_scenario_or_cell(opt->scenario_file, opt->cell);
      if (auto m = lincov::lincov_unsupported(sc)) throw ConfigError("scenario '" + sc.name + "': " + *m);
      const auto t0 = std::chrono::steady_clock::now();
      const PreparedScenario prep = prepare_scenario(sc);
      lincov::NominalPass nom = lincov::build_nominal(prep);
      std::vector<lincov::BudgetTime> times;
      try {
        times = lincov::budget_times(prep.scenario, nom, opt->at_s);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(e.what());
      }
      lincov::add_record_epochs(nom, times);
      const lincov::Budget b = lincov::compute_budget(prep.scenario, nom, times, opt->split_axes);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_text(dir / "report.md", report_markdown(prep.scenario, b, secs, opt->split_axes));
      write_text(dir / "summary.json", summary_json(prep.scenario, b));
      write_text(dir / "budget.csv", budget_csv(b));
      std::printf("budget: scenario '%s', %zu source groups, %.2f s, sum of contributions = total to %.1e\n",
                  sc.name.c_str(), b.groups.size(), secs, b.max_sum_error);
      for (std::size_t i = 0; i < b.times.size(); ++i) {
        const std::size_t k = b.time_record[i];
        const auto order = ranked(b, k, lincov::kHorizontalPosition);
        std::printf("t = %.1f s (%s): horizontal position RMS %.3g m, largest: %s (%.0f %%)\n", b.t[k],
                    b.times[i].reason.c_str(), std::sqrt(b.total[k][lincov::kHorizontalPosition]),
                    order.empty() ? "-" : b.labels[order[0]].c_str(),
                    order.empty() ? 0.0 : 100.0 * b.contribution[order[0]][k][lincov::kHorizontalPosition] /
                                              b.total[k][lincov::kHorizontalPosition]);
      }
      if (!opt->no_plots) {
        std::filesystem::create_directories(dir / "figures");
        std::printf("%s\n", make_figure(opt->python, dir).c_str());
      }
      std::printf("written: %s\n", (dir / "report.md").string().c_str());
      return 0;
    };
  });
}

}  // namespace navmc::app
