// The `[filter]` table: the filter's own stochastic model. Every model defaults to the one
// derive_filter_config() matches to the truth; a key replaces that one model only.
#include "navmc/gnss/receiver_clock.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/units.hpp"
#include "scenario_toml_detail.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace navmc::detail {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::optional<double> find_nonneg(const TomlTable& t, const std::string& key, const char* unit) {
  const std::optional<double> v = t.find_double(key);
  if (v && !(*v >= 0.0 && std::isfinite(*v))) t.fail(key, std::string("must be finite and >= 0 (") + unit + ")");
  return v;
}

std::optional<double> find_positive(const TomlTable& t, const std::string& key, const char* unit) {
  const std::optional<double> v = t.find_double(key);
  if (v && !(*v > 0.0 && std::isfinite(*v))) t.fail(key, std::string("must be finite and > 0 (") + unit + ")");
  return v;
}

// Key names and unit conversions of one bias triad.
struct BiasKeys {
  const char* triad;      // "accel" | "gyro"
  const char* unit;       // human unit of the bias (ug, dph)
  double to_si;           // human unit -> SI
  const char* rw_key;     // random-walk amplitude key (human unit / sqrt(s))
  const char* psd_key;    // random-walk PSD key (SI)
  const char* psd_unit;
};

filter::BiasProcess parse_bias(const TomlTable& t, const BiasKeys& k, const filter::BiasProcess& derived) {
  using filter::BiasModel;
  constexpr std::pair<const char*, BiasModel> kModels[] = {{"gauss-markov", BiasModel::kGaussMarkov},
                                                           {"random-walk", BiasModel::kRandomWalk},
                                                           {"random-constant", BiasModel::kRandomConstant}};
  const std::string p = k.triad;
  const std::string model_key = p + "_bias_model";
  const std::string sigma_key = p + "_bias_gm_sigma_" + k.unit;
  const std::string tau_key = p + "_bias_gm_tau_s";
  const std::optional<double> sigma = find_nonneg(t, sigma_key, k.unit);
  const std::optional<double> tau = find_positive(t, tau_key, "s");
  const std::optional<double> rw = find_nonneg(t, k.rw_key, (std::string(k.unit) + "/sqrt(s)").c_str());
  const std::optional<double> psd = find_nonneg(t, k.psd_key, k.psd_unit);
  if (rw && psd) t.fail(k.psd_key, std::string("give either ") + k.rw_key + " or " + k.psd_key + ", not both");
  const bool gm_keys = sigma || tau;
  const bool rw_keys = rw || psd;
  if (!gm_keys && !rw_keys && !t.has(model_key)) return derived;
  // Without a model key, the parameters name the model (a random-walk key alone keeps its
  // meaning from earlier releases: it replaces the matched bias model by a random walk).
  const BiasModel fallback = rw_keys ? BiasModel::kRandomWalk : gm_keys ? BiasModel::kGaussMarkov : derived.model;
  const BiasModel model = get_choice(t, model_key, fallback, kModels);
  filter::BiasProcess b{model, 0.0, 1.0, 0.0};
  switch (model) {
    case BiasModel::kGaussMarkov:
      if (rw_keys) t.fail(rw ? k.rw_key : k.psd_key, "is a random-walk parameter; " + model_key + " is \"gauss-markov\"");
      if (!sigma && derived.model != BiasModel::kGaussMarkov) t.fail_missing(sigma_key);
      if (!tau && derived.model != BiasModel::kGaussMarkov) t.fail_missing(tau_key);
      b.sigma = sigma ? *sigma * k.to_si : derived.sigma;
      b.tau = tau ? *tau : derived.tau;
      break;
    case BiasModel::kRandomWalk:
      if (gm_keys) t.fail(sigma ? sigma_key : tau_key, "is a Gauss-Markov parameter; " + model_key + " is \"random-walk\"");
      if (!rw_keys && derived.model != BiasModel::kRandomWalk) t.fail_missing(k.rw_key);
      b.rw_psd = rw ? (*rw * k.to_si) * (*rw * k.to_si) : psd ? *psd : derived.rw_psd;
      break;
    case BiasModel::kRandomConstant:
      if (gm_keys || rw_keys)
        t.fail(model_key, "\"random-constant\" has no parameters (its spread is the P0 key " + p + "_bias_initial_sigma_" + k.unit + ")");
      break;
  }
  return b;
}

void parse_clock(const TomlTable& t, filter::FilterConfig& f) {
  constexpr std::pair<const char*, OscillatorPreset> kClocks[] = {
      {"tcxo", OscillatorPreset::kTcxo}, {"ocxo", OscillatorPreset::kOcxo}, {"rubidium", OscillatorPreset::kRubidium}};
  const bool by_osc = t.has("clock") || t.has("clock_h0") || t.has("clock_h_minus2");
  const bool by_psd = t.has("clock_phase_psd_m2_per_s") || t.has("clock_freq_psd_m2_per_s3");
  if (by_osc && by_psd)
    t.fail(t.has("clock_phase_psd_m2_per_s") ? "clock_phase_psd_m2_per_s" : "clock_freq_psd_m2_per_s3",
           "give the filter's clock either as an oscillator (clock, clock_h0, clock_h_minus2) or as PSDs, not both");
  if (by_osc) {
    OscillatorModel osc = oscillator_preset(get_choice(t, "clock", OscillatorPreset::kTcxo, kClocks));
    osc.h0 = find_nonneg(t, "clock_h0", "s").value_or(osc.h0);
    osc.h_m2 = find_nonneg(t, "clock_h_minus2", "1/s").value_or(osc.h_m2);
    const ClockPsd psd = clock_psd(osc);
    f.clock_sf = psd.S_bias;
    f.clock_sg = psd.S_drift;
  }
  f.clock_sf = find_nonneg(t, "clock_phase_psd_m2_per_s", "m^2/s").value_or(f.clock_sf);
  f.clock_sg = find_nonneg(t, "clock_freq_psd_m2_per_s3", "m^2/s^3").value_or(f.clock_sg);
  f.initial_sigma.clock_bias = find_positive(t, "clock_bias_initial_sigma_m", "m").value_or(f.initial_sigma.clock_bias);
  f.initial_sigma.clock_drift =
      find_positive(t, "clock_drift_initial_sigma_mps", "m/s").value_or(f.initial_sigma.clock_drift);
}

// The filter's stochastic model on top of the matched derivation.
void parse_models(const TomlTable& t, filter::FilterConfig& f) {
  if (auto v = find_nonneg(t, "accel_velocity_random_walk_ug_per_sqrt_hz", "ug/sqrt(Hz)"))
    f.accel_vrw_psd = (*v * units::kMicroG) * (*v * units::kMicroG);
  if (auto v = find_nonneg(t, "gyro_angle_random_walk_deg_per_sqrt_h", "deg/sqrt(h)"))
    f.gyro_arw_psd = (*v * units::kDegPerSqrtHour) * (*v * units::kDegPerSqrtHour);
  f.accel_bias = parse_bias(t, {"accel", "ug", units::kMicroG, "accel_bias_random_walk_ug_per_sqrt_s",
                                "accel_bias_psd_m2_per_s5", "m^2/s^5"}, f.accel_bias);
  f.gyro_bias = parse_bias(t, {"gyro", "dph", units::kDegPerHour, "gyro_bias_random_walk_dph_per_sqrt_s",
                               "gyro_bias_psd_rad2_per_s3", "rad^2/s^3"}, f.gyro_bias);
  if (auto v = find_positive(t, "accel_bias_initial_sigma_ug", "ug")) f.initial_sigma.accel_bias = *v * units::kMicroG;
  if (auto v = find_positive(t, "gyro_bias_initial_sigma_dph", "deg/h"))
    f.initial_sigma.gyro_bias = *v * units::kDegPerHour;
  parse_clock(t, f);
  constexpr std::pair<const char*, filter::MeasurementSigma> kSigmas[] = {
      {"receiver", filter::MeasurementSigma::kReceiver}, {"tracking", filter::MeasurementSigma::kTracking}};
  f.measurement_sigma = get_choice(t, "measurement_sigma", f.measurement_sigma, kSigmas);
  f.pseudorange_sigma = find_positive(t, "pseudorange_sigma_m", "m").value_or(f.pseudorange_sigma);
  f.pseudorange_rate_sigma = find_positive(t, "pseudorange_rate_sigma_mps", "m/s").value_or(f.pseudorange_rate_sigma);
}

// The optional state blocks (`states = [...]`) and their models. A scale-factor P0 defaults to
// the filter IMU's scale-factor distribution (max over the axes of sqrt(fixed^2 + sigma^2): the
// filter starts from s_hat = 0), i.e. matched to the truth unless a filter grade says otherwise.
void parse_scale_factor(const TomlTable& t, const char* triad, const InertialSensorErrors& imu,
                        filter::ScaleFactorStates& sf) {
  using filter::BiasModel;
  constexpr std::pair<const char*, BiasModel> kModels[] = {{"random-constant", BiasModel::kRandomConstant},
                                                           {"gauss-markov", BiasModel::kGaussMarkov}};
  const std::string p = triad;
  const std::string sigma_key = p + "_scale_factor_sigma_ppm", tau_key = p + "_scale_factor_tau_s";
  const std::string model_key = p + "_scale_factor_model";
  if (!sf.estimated) {
    for (const std::string& k : {sigma_key, tau_key, model_key})
      if (t.has(k)) t.fail(k, "needs \"" + p + "_scale_factor\" (or \"scale_factors\") in [filter] states");
    return;
  }
  const Eigen::Vector3d matched =
      (imu.scale_factor.array().square() + imu.scale_factor_sigma.array().square()).sqrt().matrix();
  const std::optional<double> sigma = find_positive(t, sigma_key, "ppm");
  if (!sigma && !(matched.maxCoeff() > 0.0))
    t.fail("states", "the filter's IMU has no " + p + " scale-factor error; give " + sigma_key +
                         " (P0 1-sigma and Gauss-Markov steady state, ppm)");
  sf.initial_sigma = sigma ? *sigma * 1e-6 : matched.maxCoeff();
  sf.process.model = get_choice(t, model_key, BiasModel::kRandomConstant, kModels);
  const std::optional<double> tau = find_positive(t, tau_key, "s");
  if (sf.process.model == BiasModel::kGaussMarkov) {
    if (!tau) t.fail_missing(tau_key);
    sf.process.sigma = sf.initial_sigma;
    sf.process.tau = *tau;
  } else if (tau) {
    t.fail(tau_key, "is a Gauss-Markov parameter; " + model_key + " is \"random-constant\"");
  }
}

// A misalignment block's P0 defaults, like a scale factor's, to the filter IMU's distribution of
// the off-diagonal elements of M (max over the six of sqrt(fixed^2 + sigma^2)). Its keys follow the
// grade file's: <triad>_misalignment_sigma_mrad | _arcsec (P0 1-sigma and Gauss-Markov steady
// state), <triad>_misalignment_model, <triad>_misalignment_tau_s.
void parse_misalignment(const TomlTable& t, const char* triad, const InertialSensorErrors& imu,
                        filter::MisalignmentStates& m) {
  using filter::BiasModel;
  constexpr std::pair<const char*, BiasModel> kModels[] = {{"random-constant", BiasModel::kRandomConstant},
                                                           {"gauss-markov", BiasModel::kGaussMarkov}};
  constexpr std::pair<const char*, double> kUnits[] = {{"mrad", 1e-3}, {"arcsec", units::kArcsec}};
  const std::string p = triad;
  const std::string base = p + "_misalignment_sigma_", tau_key = p + "_misalignment_tau_s";
  const std::string model_key = p + "_misalignment_model";
  if (!m.estimated) {
    for (const std::string& k : {base + "mrad", base + "arcsec", tau_key, model_key})
      if (t.has(k)) t.fail(k, "needs \"" + p + "_misalignment\" (or \"misalignments\") in [filter] states");
    return;
  }
  std::optional<double> sigma;
  std::string sigma_key;
  for (const auto& [suffix, to_si] : kUnits) {
    const std::string k = base + suffix;
    const std::optional<double> v = find_positive(t, k, suffix);
    if (!v) continue;
    if (sigma) t.fail(k, "give either " + sigma_key + " or " + k + ", not both");
    sigma = *v * to_si;
    sigma_key = k;
  }
  double matched = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c) matched = std::max(matched, std::hypot(imu.misalignment(r, c), imu.misalignment_sigma));
  if (!sigma && !(matched > 0.0))
    t.fail("states", "the filter's IMU has no " + p + " misalignment; give " + base +
                         "mrad (P0 1-sigma and Gauss-Markov steady state, mrad)");
  m.initial_sigma = sigma ? *sigma : matched;
  m.process.model = get_choice(t, model_key, BiasModel::kRandomConstant, kModels);
  const std::optional<double> tau = find_positive(t, tau_key, "s");
  if (m.process.model == BiasModel::kGaussMarkov) {
    if (!tau) t.fail_missing(tau_key);
    m.process.sigma = m.initial_sigma;
    m.process.tau = *tau;
  } else if (tau) {
    t.fail(tau_key, "is a Gauss-Markov parameter; " + model_key + " is \"random-constant\"");
  }
}

// Range-error states model the receiver's correlated sources as configured in [gnss] (matched).
// Their R is the tracking noise alone, unless measurement_sigma is given.
void parse_range_errors(const TomlTable& t, const GnssConfig& gnss, filter::FilterConfig& f) {
  filter::RangeErrorStates& r = f.range_errors;
  if (!r.estimated) {
    if (t.has("range_error_hold_s")) t.fail("range_error_hold_s", "needs \"range_errors\" in [filter] states");
    return;
  }
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) r.sources[e] = gnss.error(kGpsErrorSources[e].id);
  if (r.source_count() == 0)
    t.fail("states", "\"range_errors\": [gnss] has no correlated error source on (iono, tropo, sat_clock, multipath)");
  r.hold_s = find_nonneg(t, "range_error_hold_s", "s").value_or(r.hold_s);
  if (!t.has("measurement_sigma")) f.measurement_sigma = filter::MeasurementSigma::kTracking;
}

void parse_states(const TomlTable& t, const ImuErrorModel& filter_imu, const GnssConfig& gnss,
                  filter::FilterConfig& f) {
  static const char* const kKnown =
      "accel_scale_factor, gyro_scale_factor, scale_factors, accel_misalignment, gyro_misalignment, misalignments, "
      "range_errors";
  if (t.has("states")) {
    for (const std::string& name : t.get_string_array("states")) {
      bool known = false;
      const auto when = [&](bool match, bool& flag) {
        if (match) flag = known = true;
      };
      when(name == "accel_scale_factor" || name == "scale_factors", f.accel_scale_factor.estimated);
      when(name == "gyro_scale_factor" || name == "scale_factors", f.gyro_scale_factor.estimated);
      when(name == "accel_misalignment" || name == "misalignments", f.accel_misalignment.estimated);
      when(name == "gyro_misalignment" || name == "misalignments", f.gyro_misalignment.estimated);
      when(name == "range_errors", f.range_errors.estimated);
      if (!known) t.fail("states", fmt::format("unknown state block \"{}\" (known: {})", name, kKnown));
    }
  }
  parse_scale_factor(t, "accel", filter_imu.accel, f.accel_scale_factor);
  parse_scale_factor(t, "gyro", filter_imu.gyro, f.gyro_scale_factor);
  parse_misalignment(t, "accel", filter_imu.accel, f.accel_misalignment);
  parse_misalignment(t, "gyro", filter_imu.gyro, f.gyro_misalignment);
  parse_range_errors(t, gnss, f);
}

std::optional<Eigen::Vector3d> find_vec3(const TomlTable& t, const std::string& key, double to_si) {
  if (!t.has(key)) return std::nullopt;
  const std::vector<double> v = t.get_double_array(key);
  if (v.size() != 3) t.fail(key, fmt::format("must be an array of 3 numbers, got {}", v.size()));
  for (double x : v)
    if (!std::isfinite(x)) t.fail(key, "must be finite");
  return Eigen::Vector3d(v[0], v[1], v[2]) * to_si;
}

InitialErrorSpec parse_initial_error(const TomlTable& t) {
  InitialErrorSpec e;
  e.position_ned = find_vec3(t, "position_ned_m", 1.0);
  e.velocity_ned = find_vec3(t, "velocity_ned_mps", 1.0);
  e.attitude_ned = find_vec3(t, "attitude_ned_deg", units::kDeg);
  e.attitude_rpy = find_vec3(t, "attitude_rpy_deg", units::kDeg);
  if (e.attitude_ned && e.attitude_rpy) t.fail("attitude_rpy_deg", "give either attitude_ned_deg or attitude_rpy_deg, not both");
  e.accel_bias = find_vec3(t, "accel_bias_ug", units::kMicroG);
  e.gyro_bias = find_vec3(t, "gyro_bias_dph", units::kDegPerHour);
  e.clock_bias = t.find_double("clock_bias_m");
  e.clock_drift = t.find_double("clock_drift_mps");
  if (e.clock_bias && !std::isfinite(*e.clock_bias)) t.fail("clock_bias_m", "must be finite (m)");
  if (e.clock_drift && !std::isfinite(*e.clock_drift)) t.fail("clock_drift_mps", "must be finite (m/s)");
  t.finish();
  return e;
}

}  // namespace

void parse_filter_table(const TomlTable& t, const std::string& base_dir, Scenario& s) {
  constexpr std::pair<const char*, Coupling> kCouplings[] = {
      {"tight", Coupling::kTight}, {"loose", Coupling::kLoose}, {"ins-only", Coupling::kInsOnly}};
  constexpr std::pair<const char*, InitMode> kInits[] = {{"truth", InitMode::kTruthPlusP0},
                                                         {"lsq", InitMode::kLeastSquares}};
  s.coupling = get_choice(t, "coupling", s.coupling, kCouplings);
  s.init = get_choice(t, "init", s.init, kInits);
  ImuErrorModel filter_imu = s.imu;
  if (t.has("imu_grade")) {
    const std::string g = t.get_string("imu_grade");
    try {
      if (ends_with(g, ".toml")) {
        s.filter_imu_grade = resolve_path(g, base_dir);
        if (!std::filesystem::is_regular_file(s.filter_imu_grade))
          t.fail("imu_grade", "grade file not found: " + s.filter_imu_grade);
      } else {
        s.filter_imu_grade = g;
      }
      filter_imu = filter_imu_model(s);
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      t.fail("imu_grade", e.what());
    }
  }
  // Each value is checked where it is read, so the message names its own key and line.
  auto positive = [&](const char* key, double fallback, const char* unit) {
    const double v = t.get_double(key, fallback);
    if (!(v > 0.0 && std::isfinite(v))) t.fail(key, std::string("must be finite and > 0 (") + unit + ")");
    return v;
  };
  filter::FilterConfig base;
  filter::InitialSigmas& p0 = base.initial_sigma;
  p0.position = positive("position_sigma_m", p0.position, "m");
  p0.velocity = positive("velocity_sigma_mps", p0.velocity, "m/s");
  p0.attitude = positive("attitude_sigma_deg", p0.attitude / units::kDeg, "deg") * units::kDeg;
  base.pseudorange_variance_scale = positive("pseudorange_variance_scale", base.pseudorange_variance_scale, "-");
  base.pseudorange_rate_variance_scale =
      positive("pseudorange_rate_variance_scale", base.pseudorange_rate_variance_scale, "-");
  base.process_noise_scale = positive("process_noise_scale", base.process_noise_scale, "-");
  base.gate_probability = t.get_double("gate_probability", base.gate_probability);
  if (!(base.gate_probability >= 0.0 && base.gate_probability < 1.0))
    t.fail("gate_probability", "must be in [0, 1) (probability; 0 disables the gate)");
  base.use_pseudorange_rate = t.get_bool("use_pseudorange_rate", base.use_pseudorange_rate);
  base.covariance_interval_steps =
      static_cast<int>(t.get_int("covariance_interval_steps", base.covariance_interval_steps));
  if (base.covariance_interval_steps < 1) t.fail("covariance_interval_steps", "must be >= 1 (IMU steps)");
  if (t.has("divergence_position_sigma_m"))
    t.fail("divergence_position_sigma_m",
           "removed: a large filter uncertainty is a result, not a divergence (only a numerical failure, "
           "non-finite or not positive semi-definite, ends a run; see record.large_error_position_m)");
  s.filter = derive_filter_config(filter_imu, s.gnss, base);
  parse_models(t, s.filter);
  parse_states(t, filter_imu, s.gnss, s.filter);
  if (s.filter.has_augmented_states() && s.coupling != Coupling::kTight)
    t.fail("states", "optional states need filter.coupling = \"tight\" (the augmented filter is tightly coupled)");
  if (auto e = t.find_table("initial_error")) s.initial_error = parse_initial_error(*e);
  // Fallback for derived values that no single key controls.
  if (auto m = s.filter.validate())
    throw ConfigError(t.source_name() + ": [filter]: invalid derived filter settings: " + *m);
  t.finish();
}

}  // namespace navmc::detail

namespace navmc {

std::vector<std::string> scenario_warnings(const Scenario& s) {
  std::vector<std::string> w;
  if (s.coupling == Coupling::kInsOnly) return w;
  const filter::InitialSigmas& p0 = s.filter.initial_sigma;
  if (p0.accel_bias < kNearZeroAccelBiasP0)
    w.push_back(fmt::format(
        "[filter] accelerometer bias P0 is {:.3g} ug (near zero): the filter will hardly estimate an accelerometer "
        "bias. The filter's IMU grade has no run-to-run bias distribution (turn_on_bias_sigma); set "
        "[filter] accel_bias_initial_sigma_ug if the truth has a bias",
        p0.accel_bias / units::kMicroG));
  if (p0.gyro_bias < kNearZeroGyroBiasP0)
    w.push_back(fmt::format(
        "[filter] gyro bias P0 is {:.3g} deg/h (near zero): the filter will hardly estimate a gyro bias. The "
        "filter's IMU grade has no run-to-run bias distribution (turn_on_bias_sigma); set "
        "[filter] gyro_bias_initial_sigma_dph if the truth has a bias",
        p0.gyro_bias / units::kDegPerHour));
  return w;
}

}  // namespace navmc
