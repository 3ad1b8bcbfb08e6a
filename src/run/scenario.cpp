#include "navmc/run/scenario.hpp"

#include "navmc/gnss/receiver_clock.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/units.hpp"
#include "scenario_toml_detail.hpp"

#include <cmath>

namespace navmc {

const char* to_string(Coupling c) {
  switch (c) {
    case Coupling::kTight: return "tight";
    case Coupling::kLoose: return "loose";
    case Coupling::kInsOnly: return "ins-only";
  }
  return "?";
}

const char* to_string(TrajectorySource s) {
  switch (s) {
    case TrajectorySource::kSegments: return "segments";
    case TrajectorySource::kProfile: return "profile";
    case TrajectorySource::kStationary: return "stationary";
  }
  return "?";
}

const char* to_string(InitMode m) {
  switch (m) {
    case InitMode::kTruthPlusP0: return "truth";
    case InitMode::kLeastSquares: return "lsq";
  }
  return "?";
}

std::optional<std::string> Scenario::validate() const {
  if (!(imu_rate_hz > 0.0 && std::isfinite(imu_rate_hz))) return "imu.rate_hz must be > 0 (Hz)";
  if (auto m = imu.validate()) return "imu: " + *m;
  if (auto m = gnss.validate()) return "gnss: " + *m;
  if (auto m = gnss.validate_for_imu_rate(imu_rate_hz)) return "gnss: " + *m;
  if (auto m = filter.validate()) return "filter: " + *m;
  if (record.every_n_gps_epochs < 1) return "record.every_n_gps_epochs must be >= 1";
  if (record.every_n_imu_steps < 0) return "record.every_n_imu_steps must be >= 1 (0 = GPS-rate records)";
  // With P propagated every N steps only, P between GPS epochs lags the state it would be
  // recorded with.
  if (record.every_n_imu_steps > 0 && filter.covariance_interval_steps != 1)
    return "record.every_n_imu_steps needs filter.covariance_interval_steps = 1 (P is otherwise "
           "not current between GPS epochs)";
  if (!(record.large_error_position > 0.0))
    return "record.large_error_position_m must be > 0 (m)";
  switch (trajectory.source) {
    case TrajectorySource::kSegments:
      if (auto m = trajectory.segments.validate()) return "trajectory: " + *m;
      break;
    case TrajectorySource::kStationary:
      if (auto m = trajectory.stationary.validate()) return "trajectory: " + *m;
      break;
    case TrajectorySource::kProfile:
      if (trajectory.profile_file.empty()) return "trajectory.profile_file is required for source = \"profile\"";
      break;
  }
  return std::nullopt;
}

namespace {

double mean3(const Eigen::Vector3d& v) { return v.mean(); }

// Bias process matching the truth: Gauss-Markov when the truth has an in-run GM term, otherwise
// a random walk (with zero PSD a constant bias, still estimable from its initial sigma).
filter::BiasProcess matched_bias(const InertialSensorErrors& s) {
  filter::BiasProcess b;
  if (s.gauss_markov_sigma.maxCoeff() > 0.0) {
    b.model = filter::BiasModel::kGaussMarkov;
    b.sigma = mean3(s.gauss_markov_sigma);
    b.tau = mean3(s.gauss_markov_tau);
  } else {
    b.model = filter::BiasModel::kRandomWalk;
    b.rw_psd = mean3(s.bias_random_walk.cwiseAbs2());
  }
  return b;
}

}  // namespace

filter::FilterConfig derive_filter_config(const ImuErrorModel& imu, const GnssConfig& gnss,
                                          const filter::FilterConfig& base) {
  filter::FilterConfig f = base;
  f.accel_vrw_psd = mean3(imu.accel.white_noise_density.cwiseAbs2());
  f.gyro_arw_psd = mean3(imu.gyro.white_noise_density.cwiseAbs2());
  f.accel_bias = matched_bias(imu.accel);
  f.gyro_bias = matched_bias(imu.gyro);
  const ImuNoisePsd psd = imu_noise_psd(imu);
  // P0 of the biases is the truth's run-to-run distribution; a bias-free truth still needs a
  // positive P0, so a floor far below any real sensor keeps P positive definite.
  f.initial_sigma.accel_bias = std::max(mean3(psd.accel_bias_initial_sigma), 1e-3 * units::kMicroG);
  f.initial_sigma.gyro_bias = std::max(mean3(psd.gyro_bias_initial_sigma), 1e-6 * units::kDegPerHour);
  const ClockPsd clk = clock_psd(gnss.clock.oscillator);
  f.clock_sf = clk.S_bias;
  f.clock_sg = clk.S_drift;
  if (gnss.clock.initial_bias_sigma > 0.0) f.initial_sigma.clock_bias = gnss.clock.initial_bias_sigma;
  if (gnss.clock.initial_drift_sigma > 0.0) f.initial_sigma.clock_drift = gnss.clock.initial_drift_sigma;
  return f;
}

Scenario default_scenario() {
  // Parsed once: the embedded text never changes, and a campaign asks for it per cell.
  static const Scenario builtin = [] {
    Scenario s = parse_scenario_string(builtin_scenario_text(), "builtin.toml", "");
    // Its [filter] tuning is the built-in default for its tactical truth, not a user's setting:
    // a campaign factor that changes the truth derives the filter anew (rederive_filter()).
    s.filter_keys.reset();
    return s;
  }();
  return builtin;
}

ImuErrorModel filter_imu_model(const Scenario& s) {
  if (s.filter_imu_grade.empty()) return s.imu;
  const std::string& g = s.filter_imu_grade;
  if (g.size() >= 5 && g.compare(g.size() - 5, 5, ".toml") == 0) return load_imu_grade_file(g);
  return imu_grade(g);
}

void rederive_filter(Scenario& s) {
  if (!s.filter_keys) {
    s.filter = derive_filter_config(filter_imu_model(s), s.gnss, s.filter);
    return;
  }
  // Re-reading the table is the one way to know which models its keys fixed, including keys
  // added to [filter] later.
  detail::parse_filter_table(s.filter_keys->table, s.filter_keys->base_dir, s);
}

bool Scenario::operator==(const Scenario& o) const {
  return name == o.name && description == o.description && seed == o.seed && trajectory == o.trajectory &&
         imu_rate_hz == o.imu_rate_hz && imu_grade == o.imu_grade && imu == o.imu && gnss == o.gnss &&
         coupling == o.coupling && init == o.init && filter_imu_grade == o.filter_imu_grade &&
         filter == o.filter && initial_error == o.initial_error && record == o.record;
}

}  // namespace navmc
