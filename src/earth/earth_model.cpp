#include "navmc/earth/earth_model.hpp"

#include <cmath>

namespace navmc {
namespace {

// q(u) of the level ellipsoid's second-degree term, H&M (2-58) with b replaced by u:
// q = 0.5 * [(1 + 3 u^2/E^2) atan(E/u) - 3 u / E].
double q_of_u(double u, double E) {
  const double x = E / u;
  return 0.5 * ((1.0 + 3.0 / (x * x)) * std::atan(x) - 3.0 / x);
}

// dq/du. Written out rather than via q' of H&M so the gradient below is a plain chain rule.
double dq_du(double u, double E) {
  const double E2 = E * E;
  const double at = std::atan(E / u);
  return 0.5 * (6.0 * u / E2 * at - (4.0 * E2 + 6.0 * u * u) / (E * (u * u + E2)));
}

}  // namespace

EarthModel::EarthModel(const EllipsoidParams& p) : p_(p) {
  b_ = p_.a * (1.0 - p_.f);
  e2_ = p_.f * (2.0 - p_.f);
  E_ = std::sqrt(p_.a * p_.a - b_ * b_);
  q0_ = q_of_u(b_, E_);
  const Eigen::Vector3d equator(p_.a, 0.0, 0.0);
  const Eigen::Vector3d pole(0.0, 0.0, b_);
  gamma_a_ = gravity_ecef(equator).norm();
  gamma_b_ = gravity_ecef(pole).norm();
}

const EarthModel& EarthModel::wgs84() {
  static const EarthModel kWgs84{EllipsoidParams::wgs84()};
  return kWgs84;
}

Eigen::Vector3d EarthModel::geodetic_to_ecef(const Geodetic& g) const {
  const double s = std::sin(g.lat), c = std::cos(g.lat);
  const double N = transverse_radius(g.lat);
  return {(N + g.h) * c * std::cos(g.lon), (N + g.h) * c * std::sin(g.lon),
          (N * (1.0 - e2_) + g.h) * s};
}

Geodetic EarthModel::ecef_to_geodetic(const Eigen::Vector3d& r) const {
  const double p = std::hypot(r.x(), r.y());
  Geodetic g;
  g.lon = (p > 0.0) ? std::atan2(r.y(), r.x()) : 0.0;
  // Fixed point lat = atan2(z + e^2 N sin(lat), p). The map contracts by about e^2 per step, so
  // eight steps from the (1 - e^2) start leave < 1e-15 rad.
  double lat = std::atan2(r.z(), p * (1.0 - e2_));
  for (int i = 0; i < 8; ++i) {
    const double N = transverse_radius(lat);
    lat = std::atan2(r.z() + e2_ * N * std::sin(lat), p);
  }
  const double s = std::sin(lat), c = std::cos(lat);
  const double N = transverse_radius(lat);
  g.lat = lat;
  // Projection onto the normal; valid at the poles where p = 0 (no division by cos(lat)).
  g.h = p * c + r.z() * s - N * (1.0 - e2_ * s * s);
  return g;
}

double EarthModel::meridian_radius(double lat) const {
  const double s = std::sin(lat);
  const double d = 1.0 - e2_ * s * s;
  return p_.a * (1.0 - e2_) / (d * std::sqrt(d));
}

double EarthModel::transverse_radius(double lat) const {
  const double s = std::sin(lat);
  return p_.a / std::sqrt(1.0 - e2_ * s * s);
}

Eigen::Matrix3d EarthModel::C_n_e(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d C;
  // Columns are the north, east and down unit vectors resolved in e.
  C << -sl * co, -so, -cl * co,
       -sl * so,  co, -cl * so,
        cl,      0.0, -sl;
  return C;
}

Eigen::Vector3d EarthModel::gravity_ecef(const Eigen::Vector3d& r) const {
  // Ellipsoidal-harmonic coordinates (u, beta, lon): x = sqrt(u^2+E^2) cos(beta) cos(lon), ...,
  // z = u sin(beta). Normal potential, H&M (2-62):
  //   U = GM/E atan(E/u) + w^2 a^2 q/(2 q0) (sin^2 beta - 1/3) + w^2 (u^2 + E^2) cos^2 beta / 2.
  // gravity = grad U = sum_i (dU/dq_i) / h_i^2 * dr/dq_i in orthogonal coordinates.
  const double E = E_, E2 = E_ * E_;
  const double w2 = p_.omega_ie * p_.omega_ie;
  const double p = std::hypot(r.x(), r.y());
  const double r2 = r.squaredNorm();
  const double d = r2 - E2;
  const double u2 = 0.5 * (d + std::sqrt(d * d + 4.0 * E2 * r.z() * r.z()));
  const double u = std::sqrt(u2);
  const double v = std::sqrt(u2 + E2);  // sqrt(u^2 + E^2)
  const double beta = std::atan2(r.z() * v, u * p);
  const double sb = std::sin(beta), cb = std::cos(beta);
  const double cos_lon = (p > 0.0) ? r.x() / p : 1.0;
  const double sin_lon = (p > 0.0) ? r.y() / p : 0.0;

  const double a2 = p_.a * p_.a;
  const double q = q_of_u(u, E);
  const double dU_du = -p_.GM / (u2 + E2) + 0.5 * w2 * a2 * dq_du(u, E) / q0_ * (sb * sb - 1.0 / 3.0) +
                       w2 * u * cb * cb;
  const double dU_dbeta = (w2 * a2 * q / q0_ - w2 * (u2 + E2)) * sb * cb;

  const Eigen::Vector3d dr_du(u / v * cb * cos_lon, u / v * cb * sin_lon, sb);
  const Eigen::Vector3d dr_dbeta(-v * sb * cos_lon, -v * sb * sin_lon, u * cb);
  const double h_u2 = (u2 + E2 * sb * sb) / (u2 + E2);
  const double h_beta2 = u2 + E2 * sb * sb;
  return dU_du / h_u2 * dr_du + dU_dbeta / h_beta2 * dr_dbeta;
}

double EarthModel::gravity_on_surface(double lat) const {
  // Somigliana (H&M 2-78): exact on the ellipsoid.
  const double s2 = std::sin(lat) * std::sin(lat), c2 = 1.0 - s2;
  return (p_.a * gamma_a_ * c2 + b_ * gamma_b_ * s2) / std::sqrt(p_.a * p_.a * c2 + b_ * b_ * s2);
}

}  // namespace navmc
