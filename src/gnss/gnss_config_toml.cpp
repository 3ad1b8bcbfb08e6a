#include "navmc/gnss/gnss_config_toml.hpp"

#include "navmc/units.hpp"

#include <cmath>
#include <string>

namespace navmc {

namespace {

int get_int32(const TomlTable& t, const std::string& key, int fallback) {
  const long long v = t.get_int(key, fallback);
  if (v < -2147483647LL || v > 2147483647LL) t.fail(key, "value out of range");
  return static_cast<int>(v);
}

void read_gm(const TomlTable& t, const GpsErrorSourceSpec& spec, GaussMarkovConfig& gm) {
  gm.enabled = t.get_bool(spec.key, gm.enabled);
  gm.sigma = t.get_double(spec.sigma_key, gm.sigma);
  gm.tau = t.get_double(spec.tau_key, gm.tau);
}

// Rethrow a validate() message with the file/line of the key it names, when that key is here.
[[noreturn]] void fail_validation(const TomlTable& t, const std::string& message) {
  const std::string key = message.substr(0, message.find(' '));
  if (t.has(key)) t.fail(key, message.substr(key.size() + 1));
  throw ConfigError(t.source_name() + ": [gnss] " + message);
}

}  // namespace

GnssConfig gnss_config_from_toml(const TomlTable& t) {
  GnssConfig c;
  static const std::pair<const char*, ConstellationKind> kKinds[] = {
      {"gps24", ConstellationKind::kGps24}, {"walker", ConstellationKind::kWalker},
      {"yuma", ConstellationKind::kYuma}, {"sem", ConstellationKind::kSem},
      {"rinex", ConstellationKind::kRinexNav}};
  c.constellation.kind = get_choice(t, "constellation", c.constellation.kind, kKinds);
  c.constellation.almanac_file = t.get_string("almanac_file", c.constellation.almanac_file);
  c.constellation.rinex_nav_file = t.get_string("rinex_nav_file", c.constellation.rinex_nav_file);
  if (auto w = t.find_table("walker")) {
    WalkerParams& p = c.constellation.walker;
    p.n_satellites = get_int32(*w, "n_satellites", p.n_satellites);
    p.n_planes = get_int32(*w, "n_planes", p.n_planes);
    p.phasing = get_int32(*w, "phasing", p.phasing);
    p.inclination = w->get_double("inclination_deg", p.inclination / units::kDeg) * units::kDeg;
    p.semi_major_axis = w->get_double("semi_major_axis_km", p.semi_major_axis / 1e3) * 1e3;
    p.raan0 = w->get_double("raan0_deg", p.raan0 / units::kDeg) * units::kDeg;
    if (auto e = c.validate(); e && e->rfind("walker.", 0) == 0) {
      const std::string key = e->substr(7, e->find(' ') - 7);
      if (w->has(key)) w->fail(key, e->substr(e->find(' ') + 1));
    }
    w->finish();
  }
  c.start_time.week = get_int32(t, "start_week", c.start_time.week);
  c.start_time.tow = t.get_double("start_tow_s", c.start_time.tow);
  c.epoch_offset = t.get_double("epoch_offset_s", c.epoch_offset);
  c.rate_hz = t.get_double("gps_rate_hz", c.rate_hz);
  c.elevation_mask = t.get_double("elevation_mask_deg", c.elevation_mask / units::kDeg) * units::kDeg;
  c.dropout_probability = t.get_double("dropout_probability", c.dropout_probability);
  constexpr std::pair<const char*, ReportedSigma> kReported[] = {{"tracking", ReportedSigma::kTracking},
                                                                 {"uere", ReportedSigma::kUere}};
  c.reported_sigma = get_choice(t, "reported_sigma", c.reported_sigma, kReported);

  TrackingConfig& tr = c.tracking;
  static const std::pair<const char*, TrackingNoiseModel> kModels[] = {
      {"constant", TrackingNoiseModel::kConstant}, {"elevation", TrackingNoiseModel::kElevation},
      {"cn0", TrackingNoiseModel::kCn0}};
  tr.noise_enabled = t.get_bool("tracking_noise", tr.noise_enabled);
  tr.model = get_choice(t, "tracking_noise_model", tr.model, kModels);
  tr.code_sigma = t.get_double("code_sigma_m", tr.code_sigma);
  tr.rate_sigma = t.get_double("rate_sigma_mps", tr.rate_sigma);
  tr.cn0_zenith_dbhz = t.get_double("cn0_zenith_dbhz", tr.cn0_zenith_dbhz);
  tr.antenna_rolloff_db = t.get_double("antenna_rolloff_db", tr.antenna_rolloff_db);
  tr.dll_bandwidth_hz = t.get_double("dll_bandwidth_hz", tr.dll_bandwidth_hz);
  tr.dll_spacing_chips = t.get_double("dll_spacing_chips", tr.dll_spacing_chips);
  tr.dll_integration = t.get_double("dll_integration_ms", tr.dll_integration * 1e3) * 1e-3;
  tr.fll_bandwidth_hz = t.get_double("fll_bandwidth_hz", tr.fll_bandwidth_hz);
  tr.fll_integration = t.get_double("fll_integration_ms", tr.fll_integration * 1e3) * 1e-3;
  tr.loss_threshold_dbhz = t.get_double("loss_threshold_dbhz", tr.loss_threshold_dbhz);
  tr.reacquisition_hysteresis_db = t.get_double("reacquisition_hysteresis_db", tr.reacquisition_hysteresis_db);
  tr.reacquisition_delay = t.get_double("reacquisition_delay_s", tr.reacquisition_delay);

  for (const GpsErrorSourceSpec& spec : kGpsErrorSources) read_gm(t, spec, c.error(spec.id));

  static const std::pair<const char*, OscillatorPreset> kClocks[] = {
      {"tcxo", OscillatorPreset::kTcxo}, {"ocxo", OscillatorPreset::kOcxo},
      {"rubidium", OscillatorPreset::kRubidium}};
  c.clock.oscillator = oscillator_preset(get_choice(t, "clock", OscillatorPreset::kTcxo, kClocks));
  c.clock.oscillator.h0 = t.get_double("clock_h0", c.clock.oscillator.h0);
  c.clock.oscillator.h_m2 = t.get_double("clock_h_minus2", c.clock.oscillator.h_m2);
  c.clock.enabled = t.get_bool("clock_noise", c.clock.enabled);
  c.clock.initial_bias = t.get_double("clock_initial_bias_m", c.clock.initial_bias);
  c.clock.initial_drift = t.get_double("clock_initial_drift_mps", c.clock.initial_drift);
  c.clock.initial_bias_sigma = t.get_double("clock_initial_bias_sigma_m", c.clock.initial_bias_sigma);
  c.clock.initial_drift_sigma = t.get_double("clock_initial_drift_sigma_mps", c.clock.initial_drift_sigma);

  if (auto j = t.find_table("jamming")) {
    const std::vector<double> times = j->get_double_array("time_s", {});
    const std::vector<double> js = j->get_double_array("js_db", {});
    if (times.size() != js.size()) {
      j->fail("js_db", "needs as many values (" + std::to_string(js.size()) + ") as time_s (" +
                           std::to_string(times.size()) + ")");
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (i > 0 && !(times[i] > times[i - 1])) j->fail("time_s", "times must increase strictly");
      if (!(times[i] >= 0.0)) j->fail("time_s", "times must be >= 0 s");
      c.jamming.profile.push_back(JammingPoint{times[i], js[i]});
    }
    c.jamming.q_factor = j->get_double("q_factor", c.jamming.q_factor);
    if (!(c.jamming.q_factor > 0.0)) j->fail("q_factor", "must be > 0");
    j->finish();
  }

  static const std::pair<const char*, OutageKind> kOutKinds[] = {{"full", OutageKind::kFull},
                                                                 {"partial", OutageKind::kPartial}};
  static const std::pair<const char*, SelectionRule> kRules[] = {
      {"highest", SelectionRule::kHighest}, {"random", SelectionRule::kRandom}, {"list", SelectionRule::kList}};
  for (const TomlTable& o : t.array_of_tables("outage")) {
    OutageConfig oc;
    oc.start = o.get_double("start_s");
    oc.duration = o.get_double("duration_s");
    oc.kind = get_choice(o, "kind", oc.kind, kOutKinds);
    oc.rule = get_choice(o, "rule", oc.rule, kRules);
    oc.keep = get_int32(o, "keep", oc.keep);
    for (double p : o.get_double_array("prns", {})) {
      if (p != std::floor(p) || p < 1 || p > 63) o.fail("prns", "PRNs must be integers in 1..63");
      oc.prns.push_back(static_cast<int>(p));
    }
    if (!(oc.start >= 0.0)) o.fail("start_s", "must be >= 0 (s)");
    if (!(oc.duration > 0.0)) o.fail("duration_s", "must be > 0 (s)");
    if (oc.kind == OutageKind::kPartial) {
      if (oc.rule == SelectionRule::kList && oc.prns.empty()) o.fail("prns", "required for rule = \"list\"");
      if (oc.rule != SelectionRule::kList && !o.has("keep")) o.fail("kind", "partial outage needs `keep`");
      if (oc.keep < 0) o.fail("keep", "must be >= 0");
    }
    o.finish();
    c.outages.push_back(oc);
  }
  t.finish();
  if (auto e = c.validate()) fail_validation(t, *e);
  return c;
}

}  // namespace navmc
