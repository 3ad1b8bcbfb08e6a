#pragma once
/// @file
/// Overlapping Allan deviation of integrated sensor output (IEEE Std 952-1997 Annex C;
/// El-Sheimy et al., IEEE TIM 57(1) 2008, eq. (4)).
///
/// Given increments x_i (e.g. dv in m/s or dtheta in rad) at a fixed period dt, form the
/// integrated signal theta_j = sum_{i<j} x_i (j = 0..N) and for cluster size m (tau = m dt)
///   sigma^2(tau) = sum_{k=0}^{N-2m} (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2
///                  / (2 tau^2 (N - 2m + 1)).
/// The result is in rate units (m/s^2 or rad/s). For white rate noise of density q,
/// sigma(tau) = q / sqrt(tau). Relative standard deviation of the estimate for white rate noise
/// is about 1/sqrt(2 edf) with edf ~ 3 (N - 1) / (2 m) (Riley, NIST SP 1065, Table 12, white FM).

#include <cstddef>
#include <span>
#include <vector>

namespace navmc {

/// Overlapping Allan deviation at tau = m * dt.
/// @param[in] increments per-sample increments (any unit U; result is U/s)
/// @param[in] dt sample period (s), > 0
/// @param[in] m cluster size, 1 <= m <= increments.size() / 2
/// @throws std::invalid_argument on out-of-range dt or m.
double overlapping_allan_deviation(std::span<const double> increments, double dt, std::size_t m);

/// Overlapping Allan deviation for each cluster size in `ms` (same rules as above).
std::vector<double> overlapping_allan_deviation(std::span<const double> increments, double dt,
                                                std::span<const std::size_t> ms);

}  // namespace navmc
