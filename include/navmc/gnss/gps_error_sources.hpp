#pragma once
/// @file
/// The time-correlated GPS pseudorange errors (satellite clock/ephemeris residual, residual
/// ionosphere, residual troposphere, multipath) as ONE table, kGpsErrorSources. The
/// configuration (GnssConfig::errors), its TOML reader and validation, the simulator's states and
/// random streams, the receiver's UERE and the matched-model rule all iterate this table.
///
/// Adding a source: a GpsErrorSource value and a kGpsErrorSources entry (appended, so existing
/// results stay bitwise the same), a new NoiseSource id in random/philox_stream.hpp (never reuse
/// a number), and a new SlantMapping case in SlantMap only if no existing mapping fits; document
/// it in docs/gnss-models.md#correlated-pseudorange-errors, where the physics and parameter
/// choices of the existing sources are.
///
/// Every source is a first-order Gauss-Markov process x(t) of unit variance and correlation time
/// tau, started from its stationary distribution; on satellite j at elevation el its value in
/// the pseudorange is sign * F(el) * sigma * x_j(t), F the source's SlantMapping.

#include "navmc/random/philox_stream.hpp"
#include "navmc/units.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace navmc {

/// First-order Gauss-Markov error x_k = phi x_{k-1} + sigma sqrt(1 - phi^2) w_k, phi = exp(-dt/tau),
/// started from its stationary distribution.
struct GaussMarkovConfig {
  bool enabled = true;
  /// Stationary 1-sigma (m) of the configured value, >= 0: the zenith delay for a mapped path
  /// delay (iono, tropo), the value at el >= el_min scaled by 1/sin(el) (multipath), the range
  /// error itself (satellite clock/ephemeris).
  double sigma = 0.0;
  double tau = 1.0;  ///< correlation time (s), > 0

  bool operator==(const GaussMarkovConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// Index into kGpsErrorSources, GnssConfig::errors and SatelliteTruth::errors. Results depend on
/// the table order (matched-model reasons list the sources in it; see kGpsErrorSumOrder for the
/// sums): append new sources at the end.
enum class GpsErrorSource : std::uint8_t { kIono = 0, kTropo = 1, kSatClock = 2, kMultipath = 3 };

/// F(el): from the configured sigma to the satellite's slant sigma.
enum class SlantMapping : std::uint8_t {
  kNone,         ///< F = 1 (not a path delay: satellite clock and ephemeris)
  /// F = 1 / sqrt(1 - k cos^2 el), thin-shell obliquity factor with k = (R_E / (R_E + h))^2 for a
  /// shell at height h (Groves 2nd ed. eqs. 9.79-9.80)
  kObliquity,
  /// F = 1 / sin(max(el, el_min)): grows towards the horizon, capped at el_min
  kInverseSine,
};

/// Whether each satellite has its own process or all satellites share one.
enum class ErrorScope : std::uint8_t { kPerSatellite, kCommon };

/// One correlated error source.
struct GpsErrorSourceSpec {
  GpsErrorSource id;
  const char* key;        ///< TOML enable flag (bool) in `[gnss]`, and the source's name in messages
  const char* sigma_key;  ///< TOML key of GaussMarkovConfig::sigma (m)
  const char* tau_key;    ///< TOML key of GaussMarkovConfig::tau (s)
  /// Philox stream of the source's process, substream = PRN, sample 0 = stationary initial state,
  /// sample k = driving noise of the step into epoch k.
  NoiseSource stream;
  SlantMapping mapping;
  double mapping_parameter;  ///< k for kObliquity (-), el_min for kInverseSine (rad), unused for kNone
  /// +1: a positive value lengthens the pseudorange (path delays, multipath); -1: a satellite
  /// clock running ahead of its broadcast correction shortens it (rho contains -c dt_sv).
  double pseudorange_sign;
  ErrorScope scope;
  GaussMarkovConfig defaults;  ///< GnssConfig's default
};

inline constexpr auto kGpsErrorSources = std::to_array<GpsErrorSourceSpec>({
    // Ionosphere: shell at 350 km, k = (6378 / 6728)^2 = 0.899.
    {GpsErrorSource::kIono, "iono", "iono_zenith_sigma_m", "iono_tau_s", NoiseSource::kGnssIono,
     SlantMapping::kObliquity, 0.899, 1.0, ErrorScope::kPerSatellite, {true, 2.0, 1800.0}},
    // Troposphere: (R_E + h) / R_E = 1.001, k = 1 / 1.001^2 = 0.998.
    {GpsErrorSource::kTropo, "tropo", "tropo_zenith_sigma_m", "tropo_tau_s", NoiseSource::kGnssTropo,
     SlantMapping::kObliquity, 0.998, 1.0, ErrorScope::kPerSatellite, {true, 0.2, 3600.0}},
    {GpsErrorSource::kSatClock, "sat_clock", "sat_clock_sigma_m", "sat_clock_tau_s", NoiseSource::kGnssSatellite,
     SlantMapping::kNone, 0.0, -1.0, ErrorScope::kPerSatellite, {true, 1.0, 7200.0}},
    {GpsErrorSource::kMultipath, "multipath", "multipath_sigma_m", "multipath_tau_s", NoiseSource::kGnssMultipath,
     SlantMapping::kInverseSine, 5.0 * units::kDeg, 1.0, ErrorScope::kPerSatellite, {true, 0.2, 20.0}},
});
inline constexpr std::size_t kGpsErrorSourceCount = kGpsErrorSources.size();

constexpr const GpsErrorSourceSpec& gps_error_spec(GpsErrorSource s) {
  return kGpsErrorSources[static_cast<std::size_t>(s)];
}

namespace detail {
constexpr bool table_is_indexed_by_id() {
  for (std::size_t i = 0; i < kGpsErrorSourceCount; ++i) {
    if (static_cast<std::size_t>(kGpsErrorSources[i].id) != i) return false;
  }
  return true;
}
}  // namespace detail
static_assert(detail::table_is_indexed_by_id(), "kGpsErrorSources[i].id must be i");

/// The order in which the sources are added to the pseudorange and to the UERE variance: those
/// that shorten the pseudorange (satellite clock) first, then the others in table order, as the
/// measurement equation is written, rho = range + c (dt_rx - dt_sv) + I + T + M + n. The reported
/// UERE sigmas depend on this order bitwise (terms of similar size); the pseudorange sum hardly
/// can (every addend is rounded to the grid of the ~2e7 m range), but uses the same order.
inline constexpr std::array<std::size_t, kGpsErrorSourceCount> kGpsErrorSumOrder = [] {
  std::array<std::size_t, kGpsErrorSourceCount> order{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kGpsErrorSourceCount; ++i) {
    if (kGpsErrorSources[i].pseudorange_sign < 0.0) order[n++] = i;
  }
  for (std::size_t i = 0; i < kGpsErrorSourceCount; ++i) {
    if (!(kGpsErrorSources[i].pseudorange_sign < 0.0)) order[n++] = i;
  }
  return order;
}();

/// GnssConfig's default error configuration, from the table.
constexpr std::array<GaussMarkovConfig, kGpsErrorSourceCount> default_gps_errors() {
  std::array<GaussMarkovConfig, kGpsErrorSourceCount> a{};
  for (std::size_t i = 0; i < kGpsErrorSourceCount; ++i) a[i] = kGpsErrorSources[i].defaults;
  return a;
}

/// One source's mapping, ready to evaluate at a satellite given sin(el) and cos^2(el) =
/// 1 - sin^2(el). The simulator keeps either the configured value in metres (sigma x) or, for
/// kInverseSine, the unit-variance x, and forms slant values and variances in the arithmetic
/// order the stored results were made with: these forms are part of the bitwise reproducibility
/// contract, change them only with a format change.
class SlantMap {
 public:
  explicit SlantMap(const GpsErrorSourceSpec& spec)
      : kind_(spec.mapping),
        k_(spec.mapping == SlantMapping::kObliquity ? spec.mapping_parameter : 0.0),
        sin_min_(spec.mapping == SlantMapping::kInverseSine ? std::sin(spec.mapping_parameter) : 0.0) {}

  /// Factor from the unit-variance process to the simulator's state: sigma, or 1 for kInverseSine.
  double state_scale(double sigma) const { return kind_ == SlantMapping::kInverseSine ? 1.0 : sigma; }

  /// Slant value (m) of the simulator's state `state` (state_scale(sigma) x).
  double slant_value(double state, double sigma, double sin_el, double cos2_el) const {
    switch (kind_) {
      case SlantMapping::kNone: return state;
      case SlantMapping::kObliquity: return state / std::sqrt(1.0 - k_ * cos2_el);
      case SlantMapping::kInverseSine: return sigma / std::max(sin_el, sin_min_) * state;
    }
    return state;
  }

  /// var + (F(el) sigma)^2.
  double add_slant_variance(double var, double sigma, double sin_el, double cos2_el) const {
    switch (kind_) {
      case SlantMapping::kNone: return var + sigma * sigma;
      case SlantMapping::kObliquity: return var + sigma * sigma / (1.0 - k_ * cos2_el);
      case SlantMapping::kInverseSine: {
        const double m = sigma / std::max(sin_el, sin_min_);
        return var + m * m;
      }
    }
    return var;
  }

 private:
  SlantMapping kind_;
  double k_;
  double sin_min_;
};

/// A source on one satellite as a first-order Gauss-Markov range error, for estimators that
/// model it (range-error states, linear covariance analysis).
struct SlantGaussMarkov {
  double sigma = 0.0;  ///< stationary 1-sigma on the pseudorange (m); 0 if the source is disabled
  double tau = 0.0;    ///< correlation time (s)
  bool per_satellite = true;  ///< true: an independent process per satellite; false: one for all
  double pseudorange_sign = 1.0;  ///< the source's GpsErrorSourceSpec::pseudorange_sign
};

/// Slant sigma and tau of `source` configured as `gm` on a satellite at `elevation` (rad,
/// [-pi/2, pi/2]). sigma = F(el) gm.sigma, the stationary sigma the simulator draws that
/// satellite's error from at that elevation (and the term the UERE adds); as the satellite moves
/// the simulated error is F(el(t)) sigma x(t), so a constant-sigma model is exact only for a fixed
/// elevation.
SlantGaussMarkov slant_gauss_markov(GpsErrorSource source, const GaussMarkovConfig& gm, double elevation);

}  // namespace navmc
