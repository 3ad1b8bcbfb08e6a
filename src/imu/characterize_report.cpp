#include "navmc/imu/characterize_report.hpp"

#include "navmc/imu/imu_grade.hpp"
#include "navmc/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace navmc {

namespace {

// Human units of one triad: rate, white density, random walk, LSB.
struct HumanUnits {
  double rate;
  const char* rate_name;
  double white;
  const char* white_name;
  double rrw;
  const char* rrw_name;
  double lsb;
  const char* lsb_name;
};

constexpr double kMicroRad = 1e-6;

HumanUnits human(bool gyro) {
  if (gyro) {
    return {units::kDegPerHour, "deg/h", units::kDegPerSqrtHour, "deg/sqrt(h)",
            units::kDegPerHour / std::sqrt(units::kHour), "deg/h/sqrt(h)", kMicroRad, "urad"};
  }
  return {units::kMicroG, "ug", units::kMicroGPerSqrtHz, "ug/sqrt(Hz)", units::kMicroG,
          "ug/sqrt(s)", 1e-6, "um/s"};
}

std::string num(double v) {
  if (std::isnan(v)) return "n/a";
  return fmt::format("{:.4g}", v);
}

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string json_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) continue;
    o += ch;
  }
  return o;
}

const AllanTermFit& used_fit(const ChannelCharacterization& ch) {
  return ch.gm_detected ? ch.fit_with_gm : ch.fit_without_gm;
}

}  // namespace

std::string characterization_grade_text(const Characterization& c, const std::string& name,
                                        const std::string& source_description) {
  const std::string provenance = fmt::format(
      "navmc characterize of {}: {} samples at {:g} Hz ({:.2f} h). White density: Allan term "
      "fit (-1/2 slope at tau = 1 s); Gauss-Markov sigma/tau: exponential fit of the "
      "autocorrelation of the low-pass part (paper method), kept only where significant; bias "
      "random walk: Allan +1/2 term where significant. Biases, scale factors and misalignments "
      "are not observable from a static record and are zero.",
      source_description, c.samples, c.rate_hz, c.duration_s / units::kHour);
  return format_imu_grade(c.model, name, provenance);
}

void write_characterization_data(const Characterization& c, const std::string& dir) {
  const std::filesystem::path d(dir);
  std::filesystem::create_directories(d);
  std::string allan =
      "channel,tau_s,adev,adev_low,adev_high,clusters,fit,fit_quantization,fit_white,fit_rrw,fit_gm\n";
  std::string acf = "channel,lag_s,acf,model\n";
  for (const ChannelCharacterization& ch : c.channels) {
    const AllanTermFit& f = used_fit(ch);
    for (const AllanPoint& p : ch.allan) {
      const double q = 3.0 * f.quantization * f.quantization / (p.tau * p.tau);
      const double w = f.white * f.white / p.tau;
      const double k = f.rate_random_walk * f.rate_random_walk * p.tau / 3.0;
      const double g = ch.gm_detected ? f.gm_sigma * f.gm_sigma * gauss_markov_avar_unit(p.tau, ch.acf.tau) : 0.0;
      allan += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", ch.name,
                           p.tau, p.adev, p.adev * std::max(1.0 - p.rel_sigma, 0.0),
                           p.adev * (1.0 + p.rel_sigma), p.clusters, std::sqrt(q + w + k + g),
                           std::sqrt(q), std::sqrt(w), std::sqrt(k), std::sqrt(g));
    }
    for (std::size_t i = 0; i < ch.acf.acf.size(); ++i) {
      acf += fmt::format("{},{:.9g},{:.9g},{:.9g}\n", ch.name, ch.acf.lag_s[i], ch.acf.acf[i],
                         ch.acf.converged ? ch.acf.model[i] : 0.0);
    }
  }
  write_file(d / "allan.csv", allan);
  write_file(d / "acf.csv", acf);
  std::string js = fmt::format("{{\n  \"rate_hz\": {},\n  \"samples\": {},\n  \"duration_s\": {},\n  \"channels\": [\n",
                               json_number(c.rate_hz), c.samples, json_number(c.duration_s));
  for (std::size_t i = 0; i < c.channels.size(); ++i) {
    const ChannelCharacterization& ch = c.channels[i];
    js += fmt::format(
        "    {{\"name\": \"{}\", \"is_gyro\": {}, \"mean\": {}, \"white\": {}, \"white_high_frequency\": {}, "
        "\"white_slope_line\": {}, \"bias_instability\": {}, \"floor_tau_s\": {}, \"gm_detected\": {}, "
        "\"gm_sigma\": {}, \"gm_tau_s\": {}, \"acf_sigma\": {}, \"acf_tau_s\": {}, \"acf_bin_s\": {}, "
        "\"acf_fit_lags\": {}, \"rate_random_walk\": {}, \"quantization_lsb\": {}, \"gm_decision\": \"{}\"}}{}\n",
        ch.name, ch.is_gyro ? "true" : "false", json_number(ch.mean), json_number(ch.white),
        json_number(ch.white_high_frequency), json_number(ch.slopes.white),
        json_number(ch.slopes.bias_instability), json_number(ch.slopes.floor_tau),
        ch.gm_detected ? "true" : "false", json_number(ch.gm_sigma), json_number(ch.gm_tau),
        json_number(ch.acf.sigma), json_number(ch.acf.tau), json_number(ch.acf.bin_s), ch.acf.fit_lags,
        json_number(ch.rate_random_walk), json_number(ch.quantization_lsb), json_escape(ch.gm_decision),
        i + 1 < c.channels.size() ? "," : "");
  }
  js += "  ]\n}\n";
  write_file(d / "summary.json", js);
}

std::string format_characterization_report(const Characterization& c, const StaticLogStats* log,
                                           const std::string& source, const std::string& grade_file,
                                           const std::string& plots_note) {
  std::string o;
  o += "# IMU characterisation (navmc characterize)\n\n";
  o += fmt::format("- Input: `{}`\n", source);
  o += fmt::format("- Samples: {} at {:g} Hz{}, record {:.3f} h\n", c.samples, c.rate_hz,
                   log && log->rate_from_time ? " (rate from the median time step)" : "",
                   c.duration_s / units::kHour);
  if (log) {
    o += fmt::format("- Columns: {}\n", log->columns);
    o += fmt::format("- Lines read: {}; malformed lines skipped: {}", log->lines, log->bad_lines);
    if (log->bad_lines > 0) {
      o += " (first:";
      for (std::uint64_t l : log->first_bad_lines) o += fmt::format(" {}", l);
      o += fmt::format("; first message: `{}`)", log->first_bad_message);
    }
    o += fmt::format("\n- Time steps deviating from 1/rate by more than 50 %: {}\n", log->time_gaps);
  }
  o += fmt::format("- Grade file: `{}` (load it with `[imu] grade_file = \"...\"`)\n\n", grade_file);

  o += "## Method\n\n"
       "1. The per-axis mean is removed: a static accelerometer reads about +g upward and a gyro the "
       "Earth rate, plus the biases; the mean is that constant (reported below), not a noise term.\n"
       "2. Overlapping Allan deviation at octave-spaced tau (streaming estimator), 1-sigma interval "
       "1/sqrt(2(K-1)) from the K clusters. Read (a) by slope lines (IEEE 952: white from the -1/2 "
       "line at tau = 1 s, bias instability = floor / 0.664, rate random walk from the +1/2 line) "
       "and (b) by a weighted non-negative least-squares fit of 3Q^2/tau^2 + N^2/tau + K^2 tau/3 "
       "[+ Gauss-Markov].\n"
       "3. The paper's separation: low-frequency part = block means (boxcar low-pass), high-frequency "
       "part = samples minus block means. White density from the high part's variance; Gauss-Markov "
       "(sigma, tau) from an exponential fit of the low part's autocorrelation (lag 0 excluded, "
       "corrected for bin averaging and mean removal).\n\n"
       "**Estimators used in the grade.** White density: the Allan term fit (the -1/2 term at tau = 1 s), "
       "because the high-frequency variance also counts quantization and anything else at the sample "
       "rate (and is biased low by anti-alias filtering), and the bare slope line is bent by "
       "quantization and the GM hump. Gauss-Markov: the autocorrelation fit (the paper's method), kept "
       "only if tau spans at least 2 bins and the record is >= 10 tau long, and the GM amplitude in the "
       "Allan fit is >= 3 standard errors. Bias random walk and quantization: Allan fit terms, if >= 3 "
       "standard errors. Biases, scale factors and misalignments are not observable from one static "
       "record and are left zero.\n\n";

  for (int t = 0; t < 2; ++t) {
    const bool gyro = t == 0;
    const HumanUnits u = human(gyro);
    o += gyro ? "## Gyros\n\n" : "## Accelerometers\n\n";
    o += fmt::format("| quantity | unit | x | y | z |\n|---|---|---|---|---|\n");
    const auto row = [&](const char* label, const char* unit, auto value) {
      o += fmt::format("| {} | {} |", label, unit);
      for (int a = 0; a < 3; ++a) o += fmt::format(" {} |", value(c.channels[static_cast<std::size_t>(3 * t + a)]));
      o += "\n";
    };
    using Ch = ChannelCharacterization;
    row("mean (bias + g / Earth-rate projection)", u.rate_name, [&](const Ch& ch) { return num(ch.mean / u.rate); });
    row("white density, **grade** (Allan fit)", u.white_name, [&](const Ch& ch) { return num(ch.white / u.white); });
    row("white density, slope line at 1 s (±1σ)", u.white_name, [&](const Ch& ch) {
      return fmt::format("{} ± {:.1f} %", num(ch.slopes.white / u.white), 100.0 * ch.slopes.white_rel_sigma);
    });
    row("white density, high-frequency part", u.white_name, [&](const Ch& ch) { return num(ch.white_high_frequency / u.white); });
    row("bias instability B = floor / 0.664", u.rate_name, [&](const Ch& ch) {
      return fmt::format("{} at {} s (±{:.0f} %)", num(ch.slopes.bias_instability / u.rate), num(ch.slopes.floor_tau),
                         100.0 * ch.slopes.floor_rel_sigma);
    });
    row("ACF fit sigma (bin, lags)", u.rate_name, [&](const Ch& ch) {
      return fmt::format("{} ({} s, {})", num(ch.acf.sigma / u.rate), num(ch.acf.bin_s), ch.acf.fit_lags);
    });
    row("ACF fit tau", "s", [&](const Ch& ch) { return num(ch.acf.tau); });
    row("GM in grade: sigma", u.rate_name, [&](const Ch& ch) {
      return ch.gm_detected ? fmt::format("{} (±{:.0f} %)", num(ch.gm_sigma / u.rate), 100.0 * ch.acf.sigma_rel_sigma) : std::string("none");
    });
    row("GM in grade: tau", "s", [&](const Ch& ch) {
      return ch.gm_detected ? fmt::format("{} (±{:.0f} %)", num(ch.gm_tau), 100.0 * ch.acf.tau_rel_sigma) : std::string("none");
    });
    row("rate random walk (Allan fit), grade", u.rrw_name, [&](const Ch& ch) {
      return ch.rrw_significant ? num(ch.rate_random_walk / u.rrw) : fmt::format("not significant ({})", num(used_fit(ch).rate_random_walk / u.rrw));
    });
    row("rate random walk (+1/2 slope line)", u.rrw_name, [&](const Ch& ch) { return num(ch.slopes.rate_random_walk / u.rrw); });
    row("quantization LSB sqrt(12) Q", u.lsb_name, [&](const Ch& ch) {
      return ch.quantization_significant ? num(ch.quantization_lsb / u.lsb) : std::string("not significant");
    });
    o += "\nGauss-Markov decision per axis:\n\n";
    for (int a = 0; a < 3; ++a) {
      const Ch& ch = c.channels[static_cast<std::size_t>(3 * t + a)];
      o += fmt::format("- {}: {}\n", ch.name, ch.gm_decision);
    }
    o += "\n";
    const char* sensor = gyro ? "gyro" : "accel";
    if (plots_note.empty()) {
      o += fmt::format("![Allan deviation, {0}](allan_{0}.png)\n\n![Autocorrelation, {0}](acf_{0}.png)\n\n", sensor);
    }
  }
  o += "## Figures\n\n";
  o += plots_note.empty()
           ? "allan_gyro.png, allan_accel.png: overlapping Allan deviation per axis with 1-sigma "
             "intervals and the fitted terms; acf_gyro.png, acf_accel.png: autocorrelation of the "
             "low-pass part with the fitted exponential. Data: allan.csv, acf.csv, summary.json.\n"
           : fmt::format("Figures not made: {}. The data are in allan.csv, acf.csv and summary.json "
                         "(plot them with analysis/plots/characterize_plots.py DIR).\n", plots_note);
  return o;
}

}  // namespace navmc
