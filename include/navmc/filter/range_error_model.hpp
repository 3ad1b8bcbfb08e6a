#pragma once
/// @file
/// The model of one per-satellite range-error source of the augmented filter
/// (augmented_tc_ekf.hpp, FilterConfig::range_errors), shared by the filter and by LinCov
/// (include/navmc/lincov/lincov.hpp), so that both use one F, Q and H:
///   state r (m, the source's configured value: zenith delay, or the value at high elevation for
///   multipath), first-order Gauss-Markov with the filter's sigma and tau:
///   r_k = phi r_{k-1} + w, phi = exp(-T / tau), Q = sigma^2 (1 - phi^2) (exact discretisation),
///   d(pseudorange) / dr = pseudorange_sign * F(el) (SlantMap at a unit configured value).
/// The initial estimate of a new satellite's state is 0 with variance sigma^2.

#include "navmc/filter/filter_config.hpp"
#include "navmc/gnss/gps_error_sources.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace navmc::filter {

struct RangeErrorSourceModel {
  std::size_t table_index = 0;  ///< index into kGpsErrorSources
  double sign = 1.0;            ///< pseudorange_sign of the source
  double sigma = 0.0;           ///< filter's stationary 1-sigma (m), > 0
  double tau = 1.0;             ///< filter's correlation time (s), > 0
  SlantMap map{kGpsErrorSources[0]};

  /// Transition over T >= 0 (s).
  double phi(double T) const { return std::exp(-T / tau); }
  /// Process noise variance (m^2) over T, with phi = phi(T).
  double q(double phi_T) const { return sigma * sigma * (1.0 - phi_T * phi_T); }
  /// H entry of the pseudorange at elevation el (sin el, cos^2 el): sign F(el) (-).
  double h(double sin_el, double cos2_el) const {
    return sign * map.slant_value(map.state_scale(1.0), 1.0, sin_el, cos2_el);
  }
};

/// The modelled sources of `r` (enabled with sigma > 0) in table order, in out[0 .. return).
/// @throws std::invalid_argument for a source common to all satellites (none in the table today)
int range_error_sources(const RangeErrorStates& r,
                        std::array<RangeErrorSourceModel, kGpsErrorSourceCount>& out);

}  // namespace navmc::filter
