#include "navmc/gnss/geometry.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/units.hpp"

#include <cmath>

namespace navmc {

namespace {

constexpr double kLightTimeTolerance = 1e-12;  // s, header contract
constexpr int kMaxLightTimeIterations = 10;

// Omega_ie x r for Omega_ie = [0, 0, w].
Eigen::Vector3d earth_rate_cross(double w, const Eigen::Vector3d& r) {
  return Eigen::Vector3d(-w * r.y(), w * r.x(), 0.0);
}

// C_sagnac(tau) applied to r: rotates e(t_tx) coordinates into e(t_rx), Groves (8.36).
Eigen::Vector3d sagnac_rotate(double angle, const Eigen::Vector3d& r) {
  double s, c;
  sin_cos(angle, s, c);  // GPS: w tau ~ 6e-6 rad, series branch (exact to rounding)
  return Eigen::Vector3d(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
}

}  // namespace

double sagnac_range(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& r_eb_e, double tau, double omega_ie) {
  return (sagnac_rotate(omega_ie * tau, r_ej_e) - r_eb_e).norm();
}

LineOfSight line_of_sight_for_light_time(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                                         const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                                         double tau, double omega_ie) {
  LineOfSight los;
  const double angle = omega_ie * tau;
  const Eigen::Vector3d d = sagnac_rotate(angle, r_ej_e) - r_eb_e;
  los.range = d.norm();
  los.u_bj_e = d / los.range;
  // Groves (8.44): inertial-frame relative velocity resolved in e(t_rx).
  const Eigen::Vector3d v_sat =
      sagnac_rotate(angle, Eigen::Vector3d(v_ej_e + earth_rate_cross(omega_ie, r_ej_e)));
  const Eigen::Vector3d v_rx = v_eb_e + earth_rate_cross(omega_ie, r_eb_e);
  los.v_rel_e = v_sat - v_rx;
  los.range_rate = los.u_bj_e.dot(los.v_rel_e);
  return los;
}

LineOfSight line_of_sight(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                          const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                          double omega_ie) {
  // Start from the first-order Sagnac term (RTKLIB geodist()): the error left, ~ (w tau)^2 |r| / c,
  // is ~ 1e-11 s for GPS. The map tau -> |C(w tau) r_ej_e - r_eb_e| / c contracts by
  // q <= w |r_ej_e| / c (6.5e-6 for GPS), so after a step d the error is <= q d / (1 - q): stop
  // when that is below the tolerance (one step for GPS, where the plain start needed two or three).
  const double c = units::kSpeedOfLight;
  double tau = ((r_ej_e - r_eb_e).norm() + omega_ie * (r_ej_e.x() * r_eb_e.y() - r_ej_e.y() * r_eb_e.x()) / c) / c;
  const double q = std::abs(omega_ie) * r_ej_e.norm() / c;
  for (int it = 0; it < kMaxLightTimeIterations; ++it) {
    const double tau_new = sagnac_range(r_ej_e, r_eb_e, tau, omega_ie) / c;
    const bool done = std::abs(tau_new - tau) * q <= kLightTimeTolerance * (1.0 - q);
    tau = tau_new;
    if (done) break;
  }
  return line_of_sight_for_light_time(r_ej_e, v_ej_e, r_eb_e, v_eb_e, tau, omega_ie);
}

}  // namespace navmc
