// `navmc characterize STATIC.csv`: IMU noise model (grade file + report) from a static record.
#include "commands.hpp"
#include "output_policy.hpp"

#include "navmc/config/python_script.hpp"
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/characterize.hpp"
#include "navmc/imu/characterize_report.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

namespace navmc::app {

namespace {

constexpr const char* kDescription = R"(Estimate an IMU noise model from a static record and write it as a grade file.

Input CSV (streamed; any size): one sample per line, comma separated; '#' lines and empty lines
are ignored. The first line may be a header naming the columns and their units, in any order:
  time_s                                        time (optional if --rate is given)
  gyro_{x,y,z}_{dps|deg_per_s|radps|rad_per_s}  angular rate, or
  dtheta_{x,y,z}_{rad|deg}                      angle increments per sample
  accel_{x,y,z}_{mps2|g}                        specific force, or
  dv_{x,y,z}_mps                                velocity increments per sample
e.g.  time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2
Without a header the columns are time, gyro x y z, accel x y z and --gyro-unit/--accel-unit
are required. A malformed line stops the run with its line number (or --skip-bad-lines).

Method: per-axis mean removed (it is bias + gravity / Earth-rate projection, not noise);
overlapping Allan deviation at octave tau (slope lines and a weighted term fit:
quantization, white, Gauss-Markov, rate random walk); the paper's low/high-frequency
separation with an exponential fit of the low-pass autocorrelation for Gauss-Markov
(sigma, tau). The grade takes the white density from the Allan term fit (-1/2 slope at
tau = 1 s; the high-frequency variance also counts quantization), GM (sigma, tau) from the
autocorrelation fit when significant, the bias random walk from the +1/2 term when
significant. Output: the grade file and a report directory (report.md, allan.csv, acf.csv,
summary.json and PNG figures made by analysis/plots/characterize_plots.py if python3 with
matplotlib is available).)";

// Empty on success, else why there are no figures.
std::string make_plots(const std::string& given_script, const std::string& dir) {
  std::string tried;
  const std::string script = find_plot_script("characterize_plots.py", given_script, nullptr, "", tried);
  if (script.empty()) return "characterize_plots.py not found (looked in " + tried + "; use --plot-script)";
  std::string why;
  const std::string python = find_python("", {"matplotlib", "numpy"}, why);
  if (python.empty()) {
    return "no Python 3 with matplotlib and numpy (" + why +
           "set NAVMC_PYTHON, or on Debian: apt-get install python3-matplotlib python3-numpy)";
  }
  std::string log;
  const int rc = run_python(python, {script, dir}, log);
  if (rc != 0) {
    std::fputs(log.c_str(), stderr);
    return fmt::format("the plotting script {} exited with {} (its messages are above)", script, rc);
  }
  return {};
}

}  // namespace

void add_characterize_command(CLI::App& app, CommandAction& action) {
  struct Options {
    std::string log_file;
    double rate_hz = 0.0;
    std::string output;
    std::string report_dir;
    std::string name;
    std::string gyro_unit;
    std::string accel_unit;
    bool skip_bad_lines = false;
    double lowpass_bin_s = 0.0;
    bool no_plots = false;
    std::string plot_script;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("characterize", "Estimate an IMU grade (noise model) from a static log");
  sub->footer(kDescription);
  sub->add_option("log", opt->log_file, "Static IMU log (CSV, see below)")->required()->check(CLI::ExistingFile);
  sub->add_option("--rate", opt->rate_hz, "Sampling rate (Hz); default: from the time column");
  sub->add_option("-o,--output", opt->output, "Grade file to write (default: <log stem>.grade.toml)");
  sub->add_option("--report-dir", opt->report_dir, "Report directory (default: <grade stem>_report)");
  sub->add_option("--name", opt->name, "Grade name (default: the log's file stem)");
  sub->add_option("--gyro-unit", opt->gyro_unit, "Gyro columns of a headerless log: dps, radps, rad (increment), deg (increment)");
  sub->add_option("--accel-unit", opt->accel_unit, "Accel columns of a headerless log: mps2, g, mps (increment)");
  sub->add_flag("--skip-bad-lines", opt->skip_bad_lines, "Skip and count malformed lines instead of stopping");
  sub->add_option("--lowpass-bin", opt->lowpass_bin_s, "Autocorrelation bin (s); default automatic (tau / 20)");
  sub->add_flag("--no-plots", opt->no_plots, "Do not run the plotting script");
  sub->add_option("--plot-script", opt->plot_script, "Path of characterize_plots.py");
  sub->add_flag("--force", opt->force, "Overwrite an existing grade file and report");
  sub->callback([opt, &action] {
    action = [opt] {
      namespace fs = std::filesystem;
      StaticLogOptions lo;
      if (opt->rate_hz > 0.0) lo.rate_hz = opt->rate_hz;
      if (!opt->gyro_unit.empty()) {
        lo.gyro_unit = parse_gyro_column_unit(opt->gyro_unit);
        if (!lo.gyro_unit) throw ConfigError("--gyro-unit: expected dps, radps, rad or deg, got '" + opt->gyro_unit + "'");
      }
      if (!opt->accel_unit.empty()) {
        lo.accel_unit = parse_accel_column_unit(opt->accel_unit);
        if (!lo.accel_unit) throw ConfigError("--accel-unit: expected mps2, g or mps, got '" + opt->accel_unit + "'");
      }
      lo.skip_bad_lines = opt->skip_bad_lines;
      CharacterizeOptions co;
      if (opt->lowpass_bin_s > 0.0) co.lowpass_bin_s = opt->lowpass_bin_s;
      if (const std::optional<std::string> m = co.validate()) throw ConfigError("characterize: " + *m);

      const fs::path log_path(opt->log_file);
      const std::string output = opt->output.empty() ? log_path.stem().string() + ".grade.toml" : opt->output;
      const fs::path out_path(output);
      const std::string report_dir = opt->report_dir.empty()
                                         ? (out_path.parent_path() / (out_path.stem().string() + "_report")).string()
                                         : opt->report_dir;
      const std::string name = opt->name.empty() ? log_path.stem().string() : opt->name;
      check_result_file(out_path, opt->force, "-o");
      prepare_result_directory(report_dir, {"report.md"}, opt->force, "--report-dir");

      const bool tty = isatty(fileno(stderr)) != 0;
      auto last = std::chrono::steady_clock::now();
      const CharacterizeProgress progress = [&](const StaticLogStats& s, std::uint64_t size) {
        if (!tty) return;
        const auto now = std::chrono::steady_clock::now();
        if (now - last < std::chrono::milliseconds(250) && (size == 0 || s.bytes < size)) return;
        last = now;
        if (size > 0) {
          std::fprintf(stderr, "\rnavmc characterize: %5.1f %%  %llu samples", 100.0 * static_cast<double>(s.bytes) / static_cast<double>(size),
                       static_cast<unsigned long long>(s.samples));
        } else {
          std::fprintf(stderr, "\rnavmc characterize: %llu samples", static_cast<unsigned long long>(s.samples));
        }
        std::fflush(stderr);
      };
      const StaticLogCharacterization r = characterize_static_log(opt->log_file, lo, co, progress);
      if (tty) std::fputs("\n", stderr);
      if (r.log.bad_lines > 0) {
        fmt::print(stderr, "navmc characterize: skipped {} malformed line(s); first: {}\n", r.log.bad_lines,
                   r.log.first_bad_message);
      }

      {
        std::ofstream g(output, std::ios::binary);
        g << characterization_grade_text(r.result, name, log_path.filename().string());
        if (!g) throw std::runtime_error("cannot write " + output);
      }
      write_characterization_data(r.result, report_dir);
      std::string plots_note = opt->no_plots ? std::string("--no-plots was given") : make_plots(opt->plot_script, report_dir);
      if (!plots_note.empty() && !opt->no_plots) fmt::print(stderr, "navmc characterize: no figures: {}\n", plots_note);
      {
        std::ofstream rep(fs::path(report_dir) / "report.md", std::ios::binary);
        rep << format_characterization_report(r.result, &r.log, opt->log_file, output, plots_note);
        if (!rep) throw std::runtime_error("cannot write " + (fs::path(report_dir) / "report.md").string());
      }
      fmt::print("grade file: {}\nreport: {}\n", output, (fs::path(report_dir) / "report.md").string());
      for (const ChannelCharacterization& ch : r.result.channels) {
        fmt::print("  {}: white {:.4g} {}/sqrt(Hz), GM {}, rate random walk {}\n", ch.name, ch.white,
                   ch.is_gyro ? "rad/s" : "m/s^2",
                   ch.gm_detected ? fmt::format("sigma {:.4g} tau {:.4g} s", ch.gm_sigma, ch.gm_tau) : std::string("none"),
                   ch.rrw_significant ? fmt::format("{:.4g}", ch.rate_random_walk) : std::string("none"));
      }
      return 0;
    };
  });
}

}  // namespace navmc::app
