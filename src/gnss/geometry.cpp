#include "navmc/gnss/geometry.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/units.hpp"

#include <cmath>

namespace navmc {

namespace {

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

// Groves (8.44): inertial-frame relative velocity resolved in e(t_rx), the satellite's rotated by
// the Sagnac angle; needs los.u_bj_e.
void set_range_rate(LineOfSight& los, const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                    const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e, double angle,
                    double omega_ie) {
  const Eigen::Vector3d v_sat =
      sagnac_rotate(angle, Eigen::Vector3d(v_ej_e + earth_rate_cross(omega_ie, r_ej_e)));
  const Eigen::Vector3d v_rx = v_eb_e + earth_rate_cross(omega_ie, r_eb_e);
  los.v_rel_e = v_sat - v_rx;
  los.range_rate = los.u_bj_e.dot(los.v_rel_e);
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
  set_range_rate(los, r_ej_e, v_ej_e, r_eb_e, v_eb_e, angle, omega_ie);
  return los;
}

LineOfSight line_of_sight(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                          const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                          double omega_ie) {
  // Start from the first-order Sagnac term (RTKLIB geodist()): the error left, ~ (w tau)^2 |r| / c,
  // is ~ 1e-11 s for GPS. The map tau -> |C(w tau) r_ej_e - r_eb_e| / c contracts by
  // q <= w |r_ej_e| / c (6.5e-6 for GPS), so after a step d the error is <= q d / (1 - q): stop
  // when that is below the tolerance (one step for GPS, where the plain start needed two or three).
  // 1/c as a constant factor: three divisions fewer on the dependency chain of each satellite
  // (tau changes by < 1 ulp, i.e. < 1e-17 s).
  constexpr double inv_c = 1.0 / units::kSpeedOfLight;
  double tau = ((r_ej_e - r_eb_e).norm() + omega_ie * (r_ej_e.x() * r_eb_e.y() - r_ej_e.y() * r_eb_e.x()) * inv_c) * inv_c;
  const double q = std::abs(omega_ie) * r_ej_e.norm() * inv_c;
  // The last step evaluates the geometry at tau and yields tau_new; the geometry at tau_new is
  // that at tau moved by the rotation increment da = w (tau_new - tau) (|da| <= 1e-11 rad when the
  // test passes for GPS): C(a + da) x = C(a) x + da (y', -x', 0) with (x', y') = C(a) x, to
  // (da)^2 |x| ~ 1e-15 m, and the range to first order in |da r| <= 3e-4 m (second order
  // ~ 1e-15 m). This replaces a second rotation, square root and division.
  Eigen::Vector3d r_rot = r_ej_e;
  Eigen::Vector3d d = r_ej_e - r_eb_e;
  double range = 0.0;
  double tau_eval = tau;
  for (int it = 0; it < kMaxLightTimeIterations; ++it) {
    tau_eval = tau;
    r_rot = sagnac_rotate(omega_ie * tau, r_ej_e);
    d = r_rot - r_eb_e;
    range = d.norm();
    const double tau_new = range * inv_c;
    const bool done = std::abs(tau_new - tau) * q <= kLightTimeTolerance * (1.0 - q);
    tau = tau_new;
    if (done) break;
  }
  const double da = omega_ie * (tau - tau_eval);
  const Eigen::Vector3d dd(da * r_rot.y(), -da * r_rot.x(), 0.0);
  if (!(dd.squaredNorm() <= kMaxLinearLightTimeShift * kMaxLinearLightTimeShift)) {
    // Not reached for GNSS geometry; exact evaluation for anything else.
    return line_of_sight_for_light_time(r_ej_e, v_ej_e, r_eb_e, v_eb_e, tau, omega_ie);
  }
  LineOfSight los;
  const double inv_range0 = 1.0 / range;
  d += dd;
  los.range = range + d.dot(dd) * inv_range0 - 0.5 * dd.squaredNorm() * inv_range0;
  // 1 / range_new to first order in the relative change (~1e-11): second order ~1e-22.
  const double inv_range = inv_range0 * (1.0 - (los.range - range) * inv_range0);
  los.u_bj_e = d * inv_range;
  set_range_rate(los, r_ej_e, v_ej_e, r_eb_e, v_eb_e, omega_ie * tau, omega_ie);
  return los;
}

}  // namespace navmc
