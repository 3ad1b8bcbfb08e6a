#include "navmc/filter/filter_config.hpp"

#include "navmc/filter/filter_types.hpp"

#include <cmath>

namespace navmc::filter {

namespace {

bool finite_nonneg(double x) { return std::isfinite(x) && x >= 0.0; }
bool finite_pos(double x) { return std::isfinite(x) && x > 0.0; }

std::optional<std::string> validate_bias(const BiasProcess& b, const std::string& name,
                                         const std::string& unit) {
  if (b.model == BiasModel::kGaussMarkov) {
    if (!finite_nonneg(b.sigma)) return name + ".sigma must be finite and >= 0 (" + unit + ")";
    if (!finite_pos(b.tau)) return name + ".tau must be finite and > 0 (s)";
  } else if (b.model == BiasModel::kRandomWalk && !finite_nonneg(b.rw_psd)) {
    return name + ".rw_psd must be finite and >= 0 ((" + unit + ")^2/s)";
  }
  return std::nullopt;
}

// A scale-factor (unit "-") or misalignment (unit "rad") block.
std::optional<std::string> validate_scale_factor(const ScaleFactorStates& sf, const std::string& name,
                                                 const std::string& unit = "-") {
  if (!sf.estimated) return std::nullopt;
  if (auto m = validate_bias(sf.process, name, unit)) return m;
  if (!finite_pos(sf.initial_sigma)) return name + ".initial_sigma must be finite and > 0 (" + unit + ")";
  return std::nullopt;
}

}  // namespace

double BiasProcess::driving_psd() const {
  switch (model) {
    case BiasModel::kGaussMarkov: return 2.0 * sigma * sigma / tau;
    case BiasModel::kRandomWalk: return rw_psd;
    case BiasModel::kRandomConstant: return 0.0;
  }
  return 0.0;
}

double BiasProcess::beta() const { return model == BiasModel::kGaussMarkov ? 1.0 / tau : 0.0; }

std::optional<std::string> FilterConfig::validate() const {
  if (!finite_nonneg(accel_vrw_psd)) return "accel_vrw_psd must be finite and >= 0 ((m/s^2)^2/Hz)";
  if (!finite_nonneg(gyro_arw_psd)) return "gyro_arw_psd must be finite and >= 0 ((rad/s)^2/Hz)";
  if (auto m = validate_bias(accel_bias, "accel_bias", "m/s^2")) return m;
  if (auto m = validate_bias(gyro_bias, "gyro_bias", "rad/s")) return m;
  if (!finite_nonneg(clock_sf)) return "clock_sf must be finite and >= 0 (m^2/s)";
  if (!finite_nonneg(clock_sg)) return "clock_sg must be finite and >= 0 (m^2/s^3)";
  const InitialSigmas& s = initial_sigma;
  if (!finite_pos(s.position)) return "initial_sigma.position must be finite and > 0 (m)";
  if (!finite_pos(s.velocity)) return "initial_sigma.velocity must be finite and > 0 (m/s)";
  if (!finite_pos(s.attitude)) return "initial_sigma.attitude must be finite and > 0 (rad)";
  if (!finite_pos(s.accel_bias)) return "initial_sigma.accel_bias must be finite and > 0 (m/s^2)";
  if (!finite_pos(s.gyro_bias)) return "initial_sigma.gyro_bias must be finite and > 0 (rad/s)";
  if (!finite_pos(s.clock_bias)) return "initial_sigma.clock_bias must be finite and > 0 (m)";
  if (!finite_pos(s.clock_drift)) return "initial_sigma.clock_drift must be finite and > 0 (m/s)";
  if (!finite_nonneg(pseudorange_sigma)) return "pseudorange_sigma must be finite and >= 0 (m; 0 = from the receiver)";
  if (!finite_nonneg(pseudorange_rate_sigma)) {
    return "pseudorange_rate_sigma must be finite and >= 0 (m/s; 0 = from the receiver)";
  }
  if (!finite_pos(pseudorange_variance_scale)) {
    return "pseudorange_variance_scale must be finite and > 0 (-)";
  }
  if (!finite_pos(pseudorange_rate_variance_scale)) {
    return "pseudorange_rate_variance_scale must be finite and > 0 (-)";
  }
  if (!finite_nonneg(process_noise_scale)) return "process_noise_scale must be finite and >= 0 (-)";
  if (!(gate_probability >= 0.0 && gate_probability < 1.0)) {
    return "gate_probability must be in [0, 1) (-; 0 = gating off)";
  }
  if (covariance_interval_steps < 1) return "covariance_interval_steps must be >= 1 (IMU steps)";
  if (auto m = validate_scale_factor(accel_scale_factor, "accel_scale_factor")) return m;
  if (auto m = validate_scale_factor(gyro_scale_factor, "gyro_scale_factor")) return m;
  if (auto m = validate_scale_factor(accel_misalignment, "accel_misalignment", "rad")) return m;
  if (auto m = validate_scale_factor(gyro_misalignment, "gyro_misalignment", "rad")) return m;
  if (range_errors.estimated) {
    if (!finite_nonneg(range_errors.hold_s)) return "range_errors.hold_s must be finite and >= 0 (s)";
    for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
      const GaussMarkovConfig& g = range_errors.sources[e];
      const std::string name = std::string("range_errors.") + kGpsErrorSources[e].key;
      if (g.enabled && !finite_nonneg(g.sigma)) return name + ".sigma must be finite and >= 0 (m)";
      if (g.enabled && !finite_pos(g.tau)) return name + ".tau must be finite and > 0 (s)";
    }
    if (range_errors.source_count() == 0) return "range_errors: no source modelled (enable one with sigma > 0)";
  }
  return std::nullopt;
}

state::StateCov FilterConfig::initial_covariance() const {
  const InitialSigmas& s = initial_sigma;
  state::StateVec d;
  d.segment<3>(state::kPos).setConstant(s.position * s.position);
  d.segment<3>(state::kVel).setConstant(s.velocity * s.velocity);
  d.segment<3>(state::kAtt).setConstant(s.attitude * s.attitude);
  d.segment<3>(state::kBa).setConstant(s.accel_bias * s.accel_bias);
  d.segment<3>(state::kBg).setConstant(s.gyro_bias * s.gyro_bias);
  d(state::kClkBias) = s.clock_bias * s.clock_bias;
  d(state::kClkDrift) = s.clock_drift * s.clock_drift;
  return d.asDiagonal();
}

const char* to_string(FilterStatus s) {
  switch (s) {
    case FilterStatus::kOk: return "ok";
    case FilterStatus::kNonFinite: return "non_finite";
    case FilterStatus::kNotPositiveDefinite: return "not_positive_definite";
  }
  return "unknown";
}

}  // namespace navmc::filter
