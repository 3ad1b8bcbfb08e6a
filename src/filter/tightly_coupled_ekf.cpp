#include "navmc/filter/tightly_coupled_ekf.hpp"

#include "navmc/filter/tc_measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace navmc::filter {

TightlyCoupledEkf::TightlyCoupledEkf(const FilterConfig& cfg, const EarthModel& earth,
                                     const NavState& initial_estimate,
                                     const InertialBiases& initial_biases,
                                     const ClockState& initial_clock, const state::StateCov& P0)
    : core_(cfg, earth, initial_estimate, initial_biases, initial_clock, P0) {}

UpdateResult TightlyCoupledEkf::update(const GnssEpoch& epoch) {
  UpdateResult res;
  res.n_satellites = static_cast<int>(epoch.sats.size());
  // Pseudorange and rate rows touch position, velocity and clock only (tc_measurement_model.hpp).
  using Core = ErrorStateCore<state::kNx>;
  constexpr std::uint32_t kObserved = Core::state_mask(state::kPos, 3) |
                                      Core::state_mask(state::kVel, 3) |
                                      Core::state_mask(state::kClkBias, 2);
  if (epoch.sats.empty() || !core_.begin_update(kObserved)) {
    res.health = core_.health();
    return res;
  }
  const FilterConfig& cfg = core_.config();
  const bool use_rate = cfg.use_pseudorange_rate;
  res.scalars.reserve(epoch.sats.size() * (use_rate ? 2 : 1));
  // Every prediction uses the prior nominal state: the nominal state only changes in
  // finish_update(), and the sequential innovations are formed against dx inside the core.
  const NavState nav_prior = core_.nav();
  const ClockState clock_prior = core_.clock();
  // Validate the whole epoch before the first scalar update, so a bad observation never leaves
  // the filter half-updated.
  const bool tracking = cfg.measurement_sigma == MeasurementSigma::kTracking;
  auto sigma_rho = [&](const SatelliteObservation& sat) { return measurement_sigmas(cfg, sat).pseudorange; };
  auto sigma_rate = [&](const SatelliteObservation& sat) { return measurement_sigmas(cfg, sat).pseudorange_rate; };
  for (const SatelliteObservation& sat : epoch.sats) {
    const double s_rho = sigma_rho(sat);
    const double s_rate = sigma_rate(sat);
    if (!(s_rho > 0.0) || !std::isfinite(s_rho) ||
        (use_rate && (!(s_rate > 0.0) || !std::isfinite(s_rate)))) {
      throw std::invalid_argument(tracking ? "SatelliteObservation sigma_pseudorange_tracking(_rate) must be > 0"
                                           : "SatelliteObservation sigma_pseudorange(_rate) must be > 0");
    }
  }
  // Predictions first, a block of satellites at a time (tc_measurement_model.hpp): independent
  // of each other and of the updates (the block bounds the stack, any epoch size works).
  constexpr std::size_t kBlock = kPredictionBlock;
  SatellitePrediction pred[kBlock];
  for (std::size_t first = 0; first < epoch.sats.size(); first += kBlock) {
    const std::size_t n = std::min(kBlock, epoch.sats.size() - first);
    predict_satellites(epoch.sats.data() + first, static_cast<int>(n), nav_prior, clock_prior,
                       pred);
    for (std::size_t i = 0; i < n; ++i) {
      const SatelliteObservation& sat = epoch.sats[first + i];
      const SatellitePrediction& p = pred[i];
      const double s_rho = sigma_rho(sat);
      const double R_rho = s_rho * s_rho * cfg.pseudorange_variance_scale;
      res.add(core_.process_scalar(p.H_pseudorange, p.pseudorange - sat.pseudorange, R_rho),
             sat.prn, MeasurementKind::kPseudorange);
      if (use_rate) {
        const double s_rate = sigma_rate(sat);
        const double R_rate = s_rate * s_rate * cfg.pseudorange_rate_variance_scale;
        res.add(
               core_.process_scalar(p.H_pseudorange_rate,
                                    p.pseudorange_rate - sat.pseudorange_rate, R_rate),
               sat.prn, MeasurementKind::kPseudorangeRate);
      }
    }
  }
  core_.finish_update();
  res.performed = true;
  res.health = core_.health();
  return res;
}

}  // namespace navmc::filter
