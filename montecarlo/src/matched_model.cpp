#include "navmc/montecarlo/matched_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace navmc::mc {
namespace {

// Equal up to rounding of the same derivation (the scenario's config went through the same
// arithmetic, so only representation noise can differ).
constexpr MatchedModelCondition kConditions[] = {
    {"variance scales 1", "filter variance scales (pseudorange, pseudorange rate, process noise) all 1"},
    {"filter models = truth models (IMU noise, bias processes, clock)",
     "the filter's IMU white-noise PSDs, bias processes, bias P0 and (tight coupling) clock PSDs and P0 "
     "equal those `derive_filter_config` derives from the truth (effective values, whatever filter grade or "
     "`[filter]` key produced them)"},
    {"no unmodelled IMU terms",
     "the truth IMU has no term the filter does not model (fixed bias, scale factor unless estimated by "
     "random-constant scale-factor states with the truth's per-run sigma, misalignment unless estimated by "
     "random-constant misalignment states with the truth's per-run sigma, g-sensitivity, quantization)"},
    // Brief kept from earlier releases (it is part of every matched cell's stored reason).
    {"no correlated GPS errors",
     "iono, tropo, satellite clock and multipath errors each off, or estimated by range-error states with "
     "the same Gauss-Markov sigma and tau and R = the tracking noise"},
    {"init from P0", "`filter.init = \"truth\"` (initial errors drawn from P0)"},
    // Jamming's C/N0-dependent tracking noise is not the filter's R.
    {"no jamming", "no jamming"},
};

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

// Effective models: a random walk of zero PSD is a random constant.
bool same_bias(const filter::BiasProcess& a, const filter::BiasProcess& b) {
  using filter::BiasModel;
  const bool a_gm = a.model == BiasModel::kGaussMarkov, b_gm = b.model == BiasModel::kGaussMarkov;
  if (a_gm != b_gm) return false;
  if (!a_gm) return same(a.driving_psd(), b.driving_psd());
  return same(a.sigma, b.sigma) && same(a.tau, b.tau);
}

// Scale factors are modelled when the filter estimates them as random constants with the truth's
// per-run distribution (no fixed part, the same sigma on every axis as the filter's P0).
bool scale_factor_modelled(const InertialSensorErrors& e, const filter::ScaleFactorStates& sf) {
  return sf.estimated && sf.process.model == filter::BiasModel::kRandomConstant && e.scale_factor.isZero() &&
         same(e.scale_factor_sigma.minCoeff(), sf.initial_sigma) && same(e.scale_factor_sigma.maxCoeff(), sf.initial_sigma);
}

// Misalignments likewise: random-constant misalignment states, no fixed part, P0 = the per-run sigma.
bool misalignment_modelled(const InertialSensorErrors& e, const filter::MisalignmentStates& m) {
  return m.estimated && m.process.model == filter::BiasModel::kRandomConstant && e.misalignment.isZero() &&
         same(e.misalignment_sigma, m.initial_sigma);
}

void unmodelled(const InertialSensorErrors& e, const char* what, const filter::ScaleFactorStates& sf,
                const filter::MisalignmentStates& m, std::vector<std::string>& why) {
  if (!e.fixed_bias.isZero()) why.push_back(fmt::format("{} fixed bias", what));
  if ((!e.scale_factor.isZero() || !e.scale_factor_sigma.isZero()) && !scale_factor_modelled(e, sf))
    why.push_back(fmt::format("{} scale factor", what));
  if ((!e.misalignment.isZero() || e.misalignment_sigma != 0.0) && !misalignment_modelled(e, m))
    why.push_back(fmt::format("{} misalignment", what));
  if (e.quantization != 0.0) why.push_back(fmt::format("{} quantization", what));
}

}  // namespace

std::span<const MatchedModelCondition> matched_model_conditions() { return kConditions; }

MatchedModel matched_model(const Scenario& s) {
  std::vector<std::string> why;
  const filter::FilterConfig& f = s.filter;
  // The `r_scale` factor scales both measurement variances alike: name it once.
  if (f.pseudorange_variance_scale != 1.0) why.push_back(fmt::format("r_scale = {}", f.pseudorange_variance_scale));
  if (f.pseudorange_rate_variance_scale != f.pseudorange_variance_scale && f.pseudorange_rate_variance_scale != 1.0)
    why.push_back(fmt::format("pseudorange-rate variance scale = {}", f.pseudorange_rate_variance_scale));
  if (f.process_noise_scale != 1.0) why.push_back(fmt::format("q_scale = {}", f.process_noise_scale));
  // An absolute sigma replaces the receiver's R. (The tracking-only sigma is the receiver's when it
  // reports tracking sigmas; with correlated GPS errors the rule below already fails.)
  if (s.coupling == Coupling::kTight) {
    if (f.pseudorange_sigma > 0.0) why.push_back(fmt::format("filter pseudorange sigma fixed at {} m", f.pseudorange_sigma));
    if (f.pseudorange_rate_sigma > 0.0)
      why.push_back(fmt::format("filter pseudorange-rate sigma fixed at {} m/s", f.pseudorange_rate_sigma));
  }
  // Effective models, not keys: the filter's stochastic model is compared with the one matched to
  // the truth, whatever grade name or `[filter]` key produced it (a filter grade with the truth's
  // noise and bias processes is matched).
  {
    const filter::FilterConfig d = derive_filter_config(s.imu, s.gnss, f);
    if (!same(f.accel_vrw_psd, d.accel_vrw_psd) || !same(f.gyro_arw_psd, d.gyro_arw_psd))
      why.push_back("filter IMU white-noise PSD differs from the truth's");
    if (!same_bias(f.accel_bias, d.accel_bias) || !same_bias(f.gyro_bias, d.gyro_bias))
      why.push_back("filter bias process differs from the truth's");
    if (!same(f.initial_sigma.accel_bias, d.initial_sigma.accel_bias) ||
        !same(f.initial_sigma.gyro_bias, d.initial_sigma.gyro_bias))
      why.push_back("filter bias P0 differs from the truth's initial bias distribution");
    if (s.coupling == Coupling::kTight && (!same(f.clock_sf, d.clock_sf) || !same(f.clock_sg, d.clock_sg)))
      why.push_back("filter clock PSDs differ from the receiver oscillator's");
    if (s.coupling == Coupling::kTight && (!same(f.initial_sigma.clock_bias, d.initial_sigma.clock_bias) ||
                                           !same(f.initial_sigma.clock_drift, d.initial_sigma.clock_drift)))
      why.push_back("filter clock P0 differs from the receiver clock's initial distribution");
  }
  unmodelled(s.imu.accel, "accel", f.accel_scale_factor, f.accel_misalignment, why);
  unmodelled(s.imu.gyro, "gyro", f.gyro_scale_factor, f.gyro_misalignment, why);
  if (!s.imu.gyro_g_sensitivity.isZero() || s.imu.gyro_g_sensitivity_sigma != 0.0)
    why.push_back("gyro g-sensitivity");
  for (const GpsErrorSourceSpec& spec : kGpsErrorSources) {
    const GaussMarkovConfig& g = s.gnss.error(spec.id);
    if (!(g.enabled && g.sigma > 0.0)) continue;
    // Modelled by range-error states with the same process (and R the tracking noise alone).
    const GaussMarkovConfig& m = f.range_errors.sources[static_cast<std::size_t>(spec.id)];
    if (f.range_errors.estimated && m.enabled && same(m.sigma, g.sigma) && same(m.tau, g.tau)) {
      if (f.measurement_sigma != filter::MeasurementSigma::kTracking && s.gnss.reported_sigma == ReportedSigma::kUere)
        why.push_back(fmt::format("correlated GPS error ({}) is a state but R is not the tracking noise", spec.key));
      continue;
    }
    why.push_back(fmt::format("correlated GPS error ({}) treated as white", spec.key));
  }
  if (s.init != InitMode::kTruthPlusP0) why.push_back("filter.init is not \"truth\" (initial error not drawn from P0)");
  if (s.initial_error.any()) why.push_back("[filter.initial_error] fixes initial errors (not drawn from P0)");
  if (!s.gnss.jamming.profile.empty()) why.push_back("jamming");
  MatchedModel m;
  if (why.empty()) {
    m.matched = true;
    m.reason = "rule: ";
    for (const MatchedModelCondition& c : kConditions) m.reason += (&c == kConditions ? "" : ", ") + std::string(c.brief);
    return m;
  }
  m.reason = "not matched: ";
  for (std::size_t i = 0; i < why.size(); ++i) m.reason += (i ? "; " : "") + why[i];
  return m;
}

}  // namespace navmc::mc
