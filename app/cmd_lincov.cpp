// `navmc lincov [SCENARIO] -o OUT.h5 [--runs-equivalent N] [--band-alpha A] [--force]`: linear
// covariance analysis of the scenario's filter along its truth trajectory (lincov/lincov.hpp).
#include "cli_checks.hpp"
#include "commands.hpp"
#include "output_policy.hpp"
#include "scenario_source.hpp"

#include "navmc/lincov/lincov.hpp"
#include "navmc/montecarlo/lincov_output.hpp"
#include "navmc/run/run_record.hpp"
#include "navmc/run/scenario.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace navmc::app {

namespace {

constexpr const char* kLinCovHelp = R"(Linear covariance analysis (LinCov) of the scenario's filter: one deterministic pass along
the truth trajectory that propagates the second moment of the filter's true estimation error
(every truth error source: IMU white noise, bias components, scale factors, misalignments,
g-sensitivity; receiver clock; per-satellite iono, tropo, satellite clock, multipath; tracking
noise; initial errors) beside the filter's own covariance P. It is what an infinite Monte Carlo
ensemble of the scenario would show, and what the filter believes.

Satellite set, geometry and reported sigmas are those of run 0's receiver (random outage
selections and dropouts: run 0's realisation). Outages, jamming and loss of lock apply as in a
Monte Carlo run. Fixed initial errors ([filter.initial_error]) are deterministic: LinCov
propagates their mean through the same maps, so rms = sqrt(variance + mean^2). Supported:
filter.coupling = "tight", "loose" (the fix error is the epoch's least-squares gain applied to the
GPS error states and tracking noise; < 4 satellites: no update) or "ins-only"; filter.init =
"truth" or "lsq" (the t = 0 fix's error, correlated with the GPS errors).

Output (HDF5, montecarlo/SCHEMA.md "LinCov group"), group /lincov, per record epoch of the
scenario (record.every_n_gps_epochs):
  time (s); error_moment, filter_covariance (n x n, n = the filter's states, attribute state_names: 17 tight, 15 loose / INS-only, more with [filter] states; units: m, m/s, rad, m/s^2,
  rad/s, m, m/s; ECEF; error_moment = E[e e^T], the second moment); rms, sigma, mean, variance
  (n); ned_rms, ned_sigma, ned_mean, ned_variance (9: pos north/east/down m, vel north/east/down
  m/s, roll/pitch/yaw deg); with --runs-equivalent N also ned_rms_band_lo/hi, the band an N-run
  ensemble RMS would lie in (two-sided 1 - band_alpha; non-central chi-square with a mean).

Exit codes: 0 written; 2 bad scenario, unsupported filter or command line; 1 runtime error.)";

}  // namespace

void add_lincov_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string scenario_file;
    std::string cell;
    std::string output;
    long long runs_equivalent = 0;
    double band_alpha = 0.05;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("lincov", "Linear covariance analysis: true error RMS and filter sigma in one pass");
  sub->footer(kLinCovHelp);
  sub->add_option("scenario", opt->scenario_file,
                  "Scenario TOML file (default: the built-in 6-minute flight with a 30 s outage)")
      ->check(CLI::ExistingFile);
  sub->add_option("--cell", opt->cell, "Treat the file as a campaign and analyse this cell (its name as `navmc run` prints it, e.g. \"outage_s=60\")");
  sub->add_option("-o,--output", opt->output, "Output HDF5 file")->required();
  sub->add_option("--runs-equivalent", opt->runs_equivalent,
                  "Also store the sampling band of an N-run Monte Carlo ensemble RMS (N runs)")
      ->check(positive_integer(100000000, "runs"));
  sub->add_option("--band-alpha", opt->band_alpha, "Two-sided level of that band per value (-), in (0, 1); default 0.05")
      ->check(CLI::Range(1e-12, 1.0 - 1e-12));
  sub->add_flag("--force", opt->force, "Overwrite an existing output file");
  sub->callback([opt, &action] {
    action = [opt] {
      check_result_file(opt->output, opt->force, "-o");
      const Scenario sc = load_scenario_or_cell(opt->scenario_file, opt->cell);
      if (auto m = lincov::lincov_unsupported(sc)) throw ConfigError("scenario '" + sc.name + "': " + *m);
      const auto t0 = std::chrono::steady_clock::now();
      const PreparedScenario prep = prepare_scenario(sc);
      const lincov::NominalPass nom = lincov::build_nominal(prep);
      const lincov::LinCovResult res = lincov::run_lincov(prep.scenario, nom);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      mc::LinCovOutputOptions o;
      o.runs_equivalent = opt->runs_equivalent;
      o.band_alpha = opt->band_alpha;
      mc::write_lincov_file(opt->output, prep.scenario, nom, res, o);
      const mc::LinCovNed ned = mc::lincov_ned(nom, res);
      std::printf("lincov: scenario '%s', %d filter states, up to %d truth states, %zu record epochs, %.2f s\n",
                  sc.name.c_str(), res.n_states, res.max_augmented_states, res.records.size(), secs);
      if (!ned.t.empty()) {
        std::printf("at t = %.1f s:  %-10s %12s %12s\n", ned.t.back(), "component", "true RMS", "filter sigma");
        for (std::size_t c = 0; c < 9; ++c)
          std::printf("                %-10s %10.4g %-2s %9.4g\n", kNedComponentNames[c], ned.rms.back()[c],
                      kNedComponentUnits[c], ned.sigma.back()[c]);
      }
      std::printf("written: %s\n", opt->output.c_str());
      return 0;
    };
  });
}

}  // namespace navmc::app
