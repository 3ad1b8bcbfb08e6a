#include "navmc/imu/characterize.hpp"

#include "navmc/config/toml_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace navmc {

namespace {

constexpr std::size_t kMinSamples = 100;
constexpr std::size_t kMinBins = 4;
constexpr double kFirstPassBinS = 1.0;       // ACF bin of the first pass (s)
constexpr double kBinsPerTau = 20.0;         // second-pass bin = tau / this
constexpr double kFitLagsPerTau = 1.0;      // refinement fits lags up to this many tau (see header)
constexpr std::size_t kMinFitLags = 10;
constexpr int kRefinePasses = 4;
constexpr double kTauSettled = 0.05;
constexpr std::size_t kLagFraction = 5;      // at most n / this lags (estimates beyond are noise)
constexpr std::size_t kTauGrid = 400;
constexpr double kSqrt12 = 3.4641016151377544;
constexpr std::uint64_t kProgressEvery = 1 << 16;

const std::array<const char*, 6> kChannelNames = {"gyro_x",  "gyro_y",  "gyro_z",
                                                  "accel_x", "accel_y", "accel_z"};

// ACF of bin means of a GM (sigma = 1, correlation time tau) at lag k >= 1, minus the variance
// of the record mean (T = n bin), which mean removal subtracts from every lag.
double acf_model(std::size_t k, double bin, double tau, double record) {
  const double u = bin / tau;
  const double h = u < 1e-4 ? 1.0 + u * u / 12.0 : std::pow(2.0 * std::sinh(0.5 * u) / u, 2);
  const double r = record / tau;
  const double mean_var = (2.0 / r) * (1.0 - (1.0 - std::exp(-r)) / r);
  return std::exp(-static_cast<double>(k) * u) * h - mean_var;
}

struct TauFit {
  double ss = std::numeric_limits<double>::infinity();
  double sigma2 = 0.0;
};

TauFit eval_tau(const std::vector<double>& acf, std::size_t lags, double bin, double tau,
                double record) {
  double cm = 0.0, mm = 0.0, cc = 0.0;
  for (std::size_t k = 1; k <= lags; ++k) {
    const double m = acf_model(k, bin, tau, record);
    cm += acf[k] * m;
    mm += m * m;
    cc += acf[k] * acf[k];
  }
  TauFit f;
  f.sigma2 = mm > 0.0 ? std::max(cm / mm, 0.0) : 0.0;
  f.ss = cc - 2.0 * f.sigma2 * cm + f.sigma2 * f.sigma2 * mm;
  return f;
}

std::vector<double> rebin(const std::vector<double>& base, std::size_t factor) {
  std::vector<double> out(base.size() / factor);
  for (std::size_t i = 0; i < out.size(); ++i) {
    double s = 0.0;
    for (std::size_t j = 0; j < factor; ++j) s += base[i * factor + j];
    out[i] = s / static_cast<double>(factor);
  }
  return out;
}

}  // namespace

std::optional<std::string> CharacterizeOptions::validate() const {
  if (allan_substeps == 0 || (allan_substeps & (allan_substeps - 1)) != 0) {
    return fmt::format("allan_substeps must be a power of two >= 1, got {}", allan_substeps);
  }
  if (!(base_bin_s > 0.0 && std::isfinite(base_bin_s))) {
    return fmt::format("base_bin_s must be > 0 (s), got {}", base_bin_s);
  }
  if (lowpass_bin_s && !(*lowpass_bin_s >= base_bin_s && std::isfinite(*lowpass_bin_s))) {
    return fmt::format("lowpass_bin_s must be >= base_bin_s = {} s, got {} s", base_bin_s,
                       *lowpass_bin_s);
  }
  if (!(min_record_per_tau >= 1.0)) {
    return fmt::format("min_record_per_tau must be >= 1, got {}", min_record_per_tau);
  }
  if (!(significance > 0.0)) return fmt::format("significance must be > 0, got {}", significance);
  if (max_acf_lags < 10) return fmt::format("max_acf_lags must be >= 10, got {}", max_acf_lags);
  if (min_clusters < 2) return fmt::format("min_clusters must be >= 2, got {}", min_clusters);
  if (fit_min_cluster_samples < 1) return "fit_min_cluster_samples must be >= 1 (samples)";
  return std::nullopt;
}

AutocorrelationFit fit_autocorrelation(const std::vector<double>& bins_in, double bin_s,
                                       std::size_t max_lags, std::optional<std::size_t> fit_lags) {
  AutocorrelationFit f;
  f.bin_s = bin_s;
  const std::size_t n = bins_in.size();
  if (n < kMinBins * kLagFraction) return f;
  double mean = 0.0;
  for (double v : bins_in) mean += v;
  mean /= static_cast<double>(n);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = bins_in[i] - mean;
  const std::size_t lags = std::min(max_lags, n / kLagFraction);
  f.acf.assign(lags + 1, 0.0);
  // Direct O(n * lags) sum; lags <= max_acf_lags keeps this at ~1e8 operations for 8 h records.
  for (std::size_t k = 0; k <= lags; ++k) {
    double s = 0.0;
    for (std::size_t i = 0; i + k < n; ++i) s += y[i] * y[i + k];
    f.acf[k] = s / static_cast<double>(n - k);
  }
  f.lag_s.resize(lags + 1);
  for (std::size_t k = 0; k <= lags; ++k) f.lag_s[k] = static_cast<double>(k) * bin_s;
  if (fit_lags) {
    f.fit_lags = std::clamp<std::size_t>(*fit_lags, 1, lags);
  } else {
    // Window up to the 1/e crossing of the normalised ACF (the classic correlation-time
    // reading): fitting beyond ~tau only adds the estimator's correlated noise.
    std::size_t k0 = lags;
    for (std::size_t k = 1; k <= lags; ++k) {
      if (f.acf[k] <= f.acf[1] * std::exp(-1.0)) {
        k0 = k;
        break;
      }
    }
    f.fit_lags = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::ceil(kFitLagsPerTau * static_cast<double>(k0))), kMinFitLags, lags);
  }
  const std::size_t fit_n = f.fit_lags;
  const double record = static_cast<double>(n) * bin_s;
  // Grid search of tau over [bin / 2, 10 T] (log-spaced), then golden section in the bracket.
  const double lo = 0.5 * bin_s, hi = 10.0 * record;
  std::vector<double> grid(kTauGrid);
  std::size_t best = 0;
  std::vector<double> ss(kTauGrid);
  for (std::size_t i = 0; i < kTauGrid; ++i) {
    grid[i] = lo * std::pow(hi / lo, static_cast<double>(i) / static_cast<double>(kTauGrid - 1));
    ss[i] = eval_tau(f.acf, fit_n, bin_s, grid[i], record).ss;
    if (ss[i] < ss[best]) best = i;
  }
  double a = std::log(grid[best > 0 ? best - 1 : 0]);
  double b = std::log(grid[std::min(best + 1, kTauGrid - 1)]);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (eval_tau(f.acf, fit_n, bin_s, std::exp(c), record).ss <
        eval_tau(f.acf, fit_n, bin_s, std::exp(d), record).ss) {
      b = d;
    } else {
      a = c;
    }
  }
  f.tau = std::exp(0.5 * (a + b));
  const TauFit tf = eval_tau(f.acf, fit_n, bin_s, f.tau, record);
  f.sigma = std::sqrt(tf.sigma2);
  f.converged = tf.sigma2 > 0.0 && best > 0 && best + 1 < kTauGrid;
  f.model.resize(lags + 1);
  for (std::size_t k = 0; k <= lags; ++k) f.model[k] = tf.sigma2 * acf_model(k, bin_s, f.tau, record);
  f.sigma_rel_sigma = std::sqrt(f.tau / record);
  f.tau_rel_sigma = std::sqrt(2.0 * f.tau / record);
  return f;
}

StaticCharacterizer::StaticCharacterizer(double rate_hz, const CharacterizeOptions& options)
    : rate_hz_(rate_hz), options_(options) {
  if (!(rate_hz > 0.0 && std::isfinite(rate_hz))) {
    throw std::invalid_argument(fmt::format("StaticCharacterizer: rate must be > 0 (Hz), got {}", rate_hz));
  }
  if (const std::optional<std::string> m = options.validate()) {
    throw std::invalid_argument("CharacterizeOptions: " + *m);
  }
  bin_samples_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(options.base_bin_s * rate_hz)));
  for (std::size_t i = 0; i < 6; ++i) channels_.emplace_back(options.allan_substeps);
}

void StaticCharacterizer::add(const Eigen::Vector3d& omega_ib_b, const Eigen::Vector3d& f_ib_b) {
  const bool close_bin = in_bin_ + 1 == bin_samples_;
  for (std::size_t i = 0; i < 6; ++i) {
    Channel& c = channels_[i];
    const double raw = i < 3 ? omega_ib_b[static_cast<Eigen::Index>(i)]
                             : f_ib_b[static_cast<Eigen::Index>(i - 3)];
    if (n_ == 0) c.offset = raw;  // keeps theta and the sums small (gravity is ~1e4 x the noise)
    const double y = raw - c.offset;
    c.allan.add(y);
    c.sum += y;
    c.sum_sq += y * y;
    c.bin_sum += y;
    c.bin_sum_sq += y * y;
    if (close_bin) {
      const double nb = static_cast<double>(bin_samples_);
      const double bin_mean = c.bin_sum / nb;
      // Residual SS about the bin mean; values are offset-removed noise, so no cancellation.
      c.hf_ss += std::max(c.bin_sum_sq - nb * bin_mean * bin_mean, 0.0);
      c.bins.push_back(bin_mean);
      c.bin_sum = 0.0;
      c.bin_sum_sq = 0.0;
    }
  }
  in_bin_ = close_bin ? 0 : in_bin_ + 1;
  ++n_;
}

ChannelCharacterization StaticCharacterizer::finish_channel(const Channel& c, std::size_t index) const {
  ChannelCharacterization r;
  r.name = kChannelNames[index];
  r.is_gyro = index < 3;
  const double n = static_cast<double>(n_);
  const double dt = 1.0 / rate_hz_;
  const double record = n * dt;
  const double m = c.sum / n;
  r.mean = c.offset + m;
  r.std_dev = std::sqrt(std::max(c.sum_sq / n - m * m, 0.0) * n / (n - 1.0));
  r.allan = c.allan.result(dt);
  r.slopes = read_allan_slopes(r.allan, options_.min_clusters);
  r.fit_without_gm = fit_allan_terms(r.allan, std::nullopt, options_.min_clusters, options_.fit_min_cluster_samples);
  if (bin_samples_ > 1) {
    const double dof = static_cast<double>(c.bins.size() * (bin_samples_ - 1));
    r.white_high_frequency = std::sqrt(c.hf_ss / dof * dt);
  } else {
    r.white_high_frequency = std::numeric_limits<double>::quiet_NaN();
  }

  // Autocorrelation of the low-pass part: fixed bin if given, else 1 s then tau / 20.
  const double base = static_cast<double>(bin_samples_) * dt;
  const auto factor_for = [&](double bin_s) {
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(bin_s / base)));
  };
  if (options_.lowpass_bin_s) {
    const std::size_t f = factor_for(*options_.lowpass_bin_s);
    r.acf = fit_autocorrelation(rebin(c.bins, f), base * static_cast<double>(f), options_.max_acf_lags);
  } else {
    const std::size_t f1 = factor_for(kFirstPassBinS);
    r.acf = fit_autocorrelation(rebin(c.bins, f1), base * static_cast<double>(f1), options_.max_acf_lags);
    // Refine: bin tau / 20, fit window kFitLagsPerTau tau, until tau moves by < 5 %.
    for (int pass = 0; pass < kRefinePasses && r.acf.converged; ++pass) {
      const std::size_t f2 = factor_for(r.acf.tau / kBinsPerTau);
      const double bin2 = base * static_cast<double>(f2);
      const std::size_t lags = std::max(
          kMinFitLags, static_cast<std::size_t>(std::ceil(kFitLagsPerTau * r.acf.tau / bin2)));
      AutocorrelationFit next = fit_autocorrelation(rebin(c.bins, f2), bin2,
                                                    std::min(5 * lags, options_.max_acf_lags), lags);
      if (!next.converged) break;
      const bool settled = std::abs(next.tau / r.acf.tau - 1.0) < kTauSettled;
      r.acf = std::move(next);
      if (settled) break;
    }
  }

  // Gauss-Markov decision (see the file comment of characterize.hpp).
  const AutocorrelationFit& a = r.acf;
  if (!a.converged) {
    r.gm_decision = "autocorrelation fit did not converge (no positive exponential found)";
  } else {
    r.fit_with_gm = fit_allan_terms(r.allan, a.tau, options_.min_clusters, options_.fit_min_cluster_samples);
    const double gm2 = r.fit_with_gm.gm_sigma * r.fit_with_gm.gm_sigma;
    const double z = r.fit_with_gm.gm_sq_sigma > 0.0 ? gm2 / r.fit_with_gm.gm_sq_sigma : 0.0;
    if (a.tau < 2.0 * a.bin_s) {
      r.gm_decision = fmt::format("fitted tau {:.3g} s is shorter than two bins ({:.3g} s): white noise, not GM", a.tau, 2.0 * a.bin_s);
    } else if (record / a.tau < options_.min_record_per_tau) {
      r.gm_decision = fmt::format(
          "fitted tau {:.3g} s exceeds record / {:g} = {:.3g} s: over this record it is a random walk, not an identifiable GM",
          a.tau, options_.min_record_per_tau, record / options_.min_record_per_tau);
    } else if (z < options_.significance) {
      r.gm_decision = fmt::format(
          "GM amplitude in the Allan fit at tau {:.3g} s is {:.2f} standard errors (< {:g}): not significant",
          a.tau, z, options_.significance);
    } else {
      r.gm_detected = true;
      r.gm_decision = fmt::format(
          "retained: tau {:.3g} s spans record/{:.0f}; Allan-fit GM amplitude {:.1f} standard errors",
          a.tau, record / a.tau, z);
    }
  }
  const AllanTermFit& fit = r.gm_detected ? r.fit_with_gm : r.fit_without_gm;
  r.white = fit.white;
  if (r.gm_detected) {
    r.gm_sigma = a.sigma;
    r.gm_tau = a.tau;
  }
  const double k2 = fit.rate_random_walk * fit.rate_random_walk;
  r.rrw_significant = fit.rrw_sq_sigma > 0.0 && k2 >= options_.significance * fit.rrw_sq_sigma;
  if (r.rrw_significant) r.rate_random_walk = fit.rate_random_walk;
  const double q2 = fit.quantization * fit.quantization;
  r.quantization_significant =
      fit.quantization_sq_sigma > 0.0 && q2 >= options_.significance * fit.quantization_sq_sigma;
  if (r.quantization_significant) r.quantization_lsb = kSqrt12 * fit.quantization;
  return r;
}

Characterization StaticCharacterizer::finish() const {
  if (n_ < kMinSamples || channels_[0].bins.size() < kMinBins) {
    throw std::invalid_argument(fmt::format(
        "characterisation needs at least {} samples and {} bins of {} s, got {} samples", kMinSamples,
        kMinBins, options_.base_bin_s, n_));
  }
  Characterization out;
  out.rate_hz = rate_hz_;
  out.samples = n_;
  out.duration_s = static_cast<double>(n_) / rate_hz_;
  for (std::size_t i = 0; i < 6; ++i) out.channels[i] = finish_channel(channels_[i], i);
  for (int t = 0; t < 2; ++t) {
    InertialSensorErrors& e = t == 0 ? out.model.gyro : out.model.accel;
    bool all_quant = true;
    double lsb = 0.0;
    for (int a = 0; a < 3; ++a) {
      const ChannelCharacterization& c = out.channels[static_cast<std::size_t>(3 * t + a)];
      e.white_noise_density[a] = c.white;
      if (c.gm_detected) {
        e.gauss_markov_sigma[a] = c.gm_sigma;
        e.gauss_markov_tau[a] = c.gm_tau;
      }
      e.bias_random_walk[a] = c.rate_random_walk;
      all_quant = all_quant && c.quantization_significant;
      lsb += c.quantization_lsb / 3.0;
    }
    if (all_quant) e.quantization = lsb;
  }
  return out;
}

StaticLogCharacterization characterize_static_log(const std::string& path,
                                                  const StaticLogOptions& log_options,
                                                  const CharacterizeOptions& options,
                                                  const CharacterizeProgress& progress) {
  StaticLogReader reader(path, log_options);
  StaticCharacterizer ch(reader.rate_hz(), options);
  StaticSample s;
  while (reader.next(s)) {
    ch.add(s.omega_ib_b, s.f_ib_b);
    if (progress && reader.stats().samples % kProgressEvery == 0) progress(reader.stats(), reader.file_size());
  }
  if (progress) progress(reader.stats(), reader.file_size());
  StaticLogCharacterization out;
  out.path = path;
  out.log = reader.stats();
  if (ch.samples() < kMinSamples) {
    throw ConfigError(fmt::format("{}: only {} valid samples; a static characterisation needs hours of data", path, ch.samples()));
  }
  try {
    out.result = ch.finish();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", path, e.what()));
  }
  return out;
}

}  // namespace navmc
