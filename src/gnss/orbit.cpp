#include "navmc/gnss/orbit.hpp"

#include "navmc/gnss/geometry.hpp"

#include <cmath>

namespace navmc {

namespace {
constexpr double kKeplerTolerance = 1e-13;  // rad, RTKLIB eph2pos() RTOL_KEPLER
constexpr int kKeplerMaxIterations = 30;    // RTKLIB MAX_ITER_KEPLER
// Relativistic clock constant F = -2 sqrt(mu) / c^2 (s/sqrt(m)), IS-GPS-200 20.3.3.3.3.1.
constexpr double kRelativisticF = -4.442807633e-10;
}  // namespace

SatelliteState evaluate_orbit(const OrbitElements& el, double tk) {
  const double A = el.sqrt_a * el.sqrt_a;
  const double n = std::sqrt(kGmGps / (A * A * A)) + el.delta_n;
  const double M = el.M0 + n * tk;
  double E = M;
  for (int it = 0; it < kKeplerMaxIterations; ++it) {
    const double dE = (E - el.e * std::sin(E) - M) / (1.0 - el.e * std::cos(E));
    E -= dE;
    if (std::abs(dE) < kKeplerTolerance) break;
  }
  const double sinE = std::sin(E);
  const double cosE = std::cos(E);
  const double one_m_ecosE = 1.0 - el.e * cosE;
  const double sq1me2 = std::sqrt(1.0 - el.e * el.e);
  const double nu = std::atan2(sq1me2 * sinE, cosE - el.e);
  const double u = nu + el.omega;
  const double r = A * one_m_ecosE;
  const double i = el.i0 + el.idot * tk;
  const double Omega = el.Omega0 + (el.Omega_dot - kOmegaIeGps) * tk - kOmegaIeGps * el.t_ref.tow;

  const double cosu = std::cos(u), sinu = std::sin(u);
  const double cosO = std::cos(Omega), sinO = std::sin(Omega);
  const double cosi = std::cos(i), sini = std::sin(i);
  const double xp = r * cosu;
  const double yp = r * sinu;

  SatelliteState s;
  s.r_ej_e = Eigen::Vector3d(xp * cosO - yp * cosi * sinO, xp * sinO + yp * cosi * cosO, yp * sini);

  // Analytic velocity (Remondi bc_velo; gps-sdr-sim satpos()), no harmonic terms.
  const double Edot = n / one_m_ecosE;
  const double phidot = sq1me2 * Edot / one_m_ecosE;
  const double udot = phidot;
  const double rdot = A * el.e * sinE * Edot;
  const double idot = el.idot;
  const double xpdot = rdot * cosu - yp * udot;
  const double ypdot = rdot * sinu + xp * udot;
  const double Omegadot = el.Omega_dot - kOmegaIeGps;
  const double tmp = ypdot * cosi - yp * sini * idot;
  s.v_ej_e = Eigen::Vector3d(-Omegadot * s.r_ej_e.y() + xpdot * cosO - tmp * sinO,
                             Omegadot * s.r_ej_e.x() + xpdot * sinO + tmp * cosO,
                             yp * cosi * idot + ypdot * sini);

  s.clock_bias = el.af0 + el.af1 * tk + kRelativisticF * el.e * el.sqrt_a * sinE;
  s.clock_drift = el.af1 + kRelativisticF * el.e * el.sqrt_a * cosE * Edot;
  return s;
}

}  // namespace navmc
