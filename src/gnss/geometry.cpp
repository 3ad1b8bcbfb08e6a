#include "navmc/gnss/geometry.hpp"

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
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return Eigen::Vector3d(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
}

}  // namespace

LineOfSight line_of_sight(const Eigen::Vector3d& r_ej_e, const Eigen::Vector3d& v_ej_e,
                          const Eigen::Vector3d& r_eb_e, const Eigen::Vector3d& v_eb_e,
                          double omega_ie) {
  LineOfSight los;
  double tau = (r_ej_e - r_eb_e).norm() / units::kSpeedOfLight;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int it = 0; it < kMaxLightTimeIterations; ++it) {
    d = sagnac_rotate(omega_ie * tau, r_ej_e) - r_eb_e;
    const double tau_new = d.norm() / units::kSpeedOfLight;
    const bool done = std::abs(tau_new - tau) < kLightTimeTolerance;
    tau = tau_new;
    if (done) break;
  }
  const double angle = omega_ie * tau;
  d = sagnac_rotate(angle, r_ej_e) - r_eb_e;
  los.range = d.norm();
  los.u_bj_e = d / los.range;
  // Groves (8.44): inertial-frame relative velocity resolved in e(t_rx).
  const Eigen::Vector3d v_sat =
      sagnac_rotate(angle, Eigen::Vector3d(v_ej_e + earth_rate_cross(omega_ie, r_ej_e)));
  const Eigen::Vector3d v_rx = v_eb_e + earth_rate_cross(omega_ie, r_eb_e);
  los.range_rate = los.u_bj_e.dot(v_sat - v_rx);
  return los;
}

}  // namespace navmc
