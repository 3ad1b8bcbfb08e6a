#include "navmc/filter/tc_measurement_model.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/gnss/geometry.hpp"
#include "navmc/units.hpp"

#include <cmath>

namespace navmc::filter {

SatellitePrediction predict_satellite(const SatelliteObservation& sat, const NavState& nav,
                                      const ClockState& clock) {
  const LineOfSight los = line_of_sight(sat.r_ej_e, sat.v_ej_e, nav.r_eb_e, nav.v_eb_e);
  const Eigen::Vector3d& u = los.u_bj_e;
  SatellitePrediction p;
  p.pseudorange = los.range + clock.bias;
  p.pseudorange_rate = los.range_rate + clock.drift;

  p.H_pseudorange.segment<3>(state::kPos) = -u.transpose();
  p.H_pseudorange(state::kClkBias) = 1.0;

  // Relative velocity w (geometry.hpp, Groves 8.44) for the line-of-sight rotation term.
  const Eigen::Vector3d& w = los.v_rel_e;
  const Eigen::Vector3d omega_ie_e(0.0, 0.0, kOmegaIeGps);
  const Eigen::Vector3d w_perp = w - u.dot(w) * u;
  p.H_pseudorange_rate.segment<3>(state::kPos) =
      -w_perp.transpose() / los.range - u.transpose() * skew(omega_ie_e);
  p.H_pseudorange_rate.segment<3>(state::kVel) = -u.transpose();
  p.H_pseudorange_rate(state::kClkDrift) = 1.0;
  return p;
}

}  // namespace navmc::filter
