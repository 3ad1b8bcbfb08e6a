#include "navmc/earth/earth_model.hpp"

#include <cmath>

namespace navmc {
namespace {

// q(u) of the level ellipsoid's second-degree term, H&M (2-58) with b replaced by u, and dq/du:
//   q = 0.5 * [(1 + 3 u^2/E^2) atan(E/u) - 3 u / E].
// With x = E/u and y = x^2 the closed form cancels ~6 of its 16 digits near the Earth (3/x ~ 37
// against q ~ 7e-5). Its series, from atan x = sum (-1)^n x^(2n+1) / (2n+1),
//   q = x^3 sum_k a_k y^k,  a_k = 2 (-1)^k (k+1) / (4 (k+2)^2 - 1)   (q ~ 2 x^3 / 15),
//   dq/du = -(x^3 / u) sum_k (3 + 2k) a_k y^k,
// has no cancellation and no atan: for y <= 0.0075 (u >= 0.95 b, i.e. above ~ -300 km height)
// ten terms leave < y^10 / 20 < 1e-22 relative. Below that, the closed form.
struct QTerms {
  double qu, dq;  // q(u) u (m), dq/du (1/m)
};
constexpr int kQTerms = 10;
constexpr double kQSeriesMaxY = 0.0075;
struct QCoefficients {
  double P[kQTerms];  // a_k
  double Q[kQTerms];  // (3 + 2k) a_k
};
constexpr QCoefficients make_q_coefficients() {
  QCoefficients c{};
  for (int k = 0; k < kQTerms; ++k) {
    c.P[k] = 2.0 * ((k % 2) ? -1.0 : 1.0) * (k + 1) / (4.0 * (k + 2) * (k + 2) - 1.0);
    c.Q[k] = (3.0 + 2.0 * k) * c.P[k];
  }
  return c;
}
constexpr QCoefficients kQc = make_q_coefficients();
QTerms q_terms(double u2, double u, double E) {
  const double inv_E = 1.0 / E;  // independent of u: off the dependency chain
  const double y = E * E / u2;   // from u^2: no wait for the square root
  if (y <= kQSeriesMaxY) {
    // Even and odd powers as two interleaved Horner chains in y^2 (half the latency of one).
    static_assert(kQTerms % 2 == 0);
    const double z = y * y;
    double Pe = kQc.P[kQTerms - 2], Po = kQc.P[kQTerms - 1];
    double Qe = kQc.Q[kQTerms - 2], Qo = kQc.Q[kQTerms - 1];
    for (int k = kQTerms - 4; k >= 0; k -= 2) {
      Pe = Pe * z + kQc.P[k];
      Po = Po * z + kQc.P[k + 1];
      Qe = Qe * z + kQc.Q[k];
      Qo = Qo * z + kQc.Q[k + 1];
    }
    // q u = x^3 u P = E y P and x^3 / u = y^2 / E.
    return {E * y * (Pe + y * Po), -(z * inv_E) * (Qe + y * Qo)};
  }
  const double x = E / u;
  const double at = std::atan(x);
  const double E2 = E * E;
  return {0.5 * ((1.0 + 3.0 * u2 / E2) * at - 3.0 * u / E) * u,
          0.5 * (6.0 * u / E2 * at - (4.0 * E2 + 6.0 * u2) / (E * (u2 + E2)))};
}

}  // namespace

EarthModel::EarthModel(const EllipsoidParams& p) : p_(p) {
  b_ = p_.a * (1.0 - p_.f);
  e2_ = p_.f * (2.0 - p_.f);
  E_ = std::sqrt(p_.a * p_.a - b_ * b_);
  q0_ = q_terms(b_ * b_, b_, E_).qu / b_;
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
  // sqrt(x^2 + y^2) rather than std::hypot (slow in glibc): no overflow for any position below 1e150 m.
  const double p = std::sqrt(r.x() * r.x() + r.y() * r.y());
  const double z = r.z();
  Geodetic g;
  g.lon = (p > 0.0) ? std::atan2(r.y(), r.x()) : 0.0;
  if (p == 0.0 && z == 0.0) {  // the centre: lat = 0, h = -a, as the trigonometric form gives
    g.h = -p_.a;
    return g;
  }
  // Fixed point lat = atan2(z + e^2 N(lat) sin(lat), p), carried without trigonometry as
  // S = p tan(lat) (so (p, S) points along the normal): N sin(lat) = a S / sqrt(p^2 + (1 - e^2) S^2),
  //   S <- z + e^2 a S / sqrt(p^2 + (1 - e^2) S^2),
  // the same iterates as the atan2 form, but one sqrt and one division per step and no division
  // by p (valid at the poles). Start S = z / (1 - e^2), exact on the ellipsoid. The map contracts
  // by about e^2 = 0.0067 per step, so the start error (< 1e-3 rad up to 1e6 m height) is
  // < 1e-15 rad after eight steps; stop earlier once a step changes S by < 1e-15 (p + |z|), which
  // leaves a latitude error below e^2 times 1e-15 rad (typically after 2-4 steps).
  const double one_m_e2 = 1.0 - e2_;
  const double e2a = e2_ * p_.a;
  const double tol = 1e-15 * (p + std::abs(z));
  double S = z / one_m_e2;
  for (int i = 0; i < 8; ++i) {
    const double S_new = z + e2a * S / std::sqrt(p * p + one_m_e2 * S * S);
    const bool done = std::abs(S_new - S) <= tol;
    S = S_new;
    if (done) break;
  }
  g.lat = std::atan2(S, p);
  const double rho = std::sqrt(p * p + S * S);
  const double s = S / rho, c = p / rho;
  // Projection onto the normal; N (1 - e^2 s^2) = a sqrt(1 - e^2 s^2).
  g.h = p * c + z * s - p_.a * std::sqrt(1.0 - e2_ * s * s);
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
  // gravity = grad U = sum_i (dU/dq_i) / h_i^2 * dr/dq_i in orthogonal coordinates, with
  // h_beta^2 = u^2 + E^2 sin^2 beta, h_u^2 = h_beta^2 / v^2, v^2 = u^2 + E^2:
  //   g_horizontal = (dU/du / h_u^2) (u / v) cos beta - (dU/dbeta / h_beta^2) v sin beta,
  //   g_z          = (dU/du / h_u^2) sin beta + (dU/dbeta / h_beta^2) u cos beta.
  // With sin beta = z v / h, cos beta = u p / h, h^2 = D = z^2 v^2 + u^2 p^2 (p = horizontal
  // distance) and D h_beta^2 = N = z^2 v^4 + u^4 p^2, everything but one common factor
  // F = v / (h N) = sqrt(v^2 D) / (D N) is rational in (x, y, z, u):
  //   g_x,y = F (x, y) (G0 u^2 - Kqu z^2 v^2),   g_z = F z (G0 v^2 + Kqu u^2 p^2),
  //   G0 = D dU/du = -GM D / v^2 + (w^2 a^2 / (2 q0)) dq/du (z^2 v^2 - D / 3) + w^2 u^3 p^2,
  //   Kqu = (w^2 a^2 q / q0 - w^2 v^2) u.
  // Three square roots and two divisions (and one in q_terms) where the angle form needs five
  // and seven; longitude drops out (no division by p, nothing special at the poles).
  const double E2 = E_ * E_;
  const double w2 = p_.omega_ie * p_.omega_ie;
  const double a2 = p_.a * p_.a;
  const double p2 = r.x() * r.x() + r.y() * r.y();
  const double Z = r.z() * r.z();
  const double d = p2 + Z - E2;
  const double u2 = 0.5 * (d + std::sqrt(d * d + 4.0 * E2 * Z));
  const double u = std::sqrt(u2);
  const double v2 = u2 + E2;
  const QTerms qt = q_terms(u2, u, E_);
  const double D = Z * v2 + u2 * p2;
  const double N = Z * v2 * v2 + u2 * u2 * p2;
  const double k1 = 0.5 * w2 * a2 / q0_;
  const double G0 = -p_.GM * D / v2 + k1 * qt.dq * (Z * v2 - D / 3.0) + w2 * u * u2 * p2;
  const double Kqu = 2.0 * k1 * qt.qu - w2 * v2 * u;
  const double F = std::sqrt(v2 * D) / (D * N);
  const double Th = F * (G0 * u2 - Kqu * Z * v2);
  const double Tz = F * (G0 * v2 + Kqu * u2 * p2);
  return Eigen::Vector3d(Th * r.x(), Th * r.y(), Tz * r.z());
}

double EarthModel::gravity_on_surface(double lat) const {
  // Somigliana (H&M 2-78): exact on the ellipsoid.
  const double s2 = std::sin(lat) * std::sin(lat), c2 = 1.0 - s2;
  return (p_.a * gamma_a_ * c2 + b_ * gamma_b_ * s2) / std::sqrt(p_.a * p_.a * c2 + b_ * b_ * s2);
}

}  // namespace navmc
