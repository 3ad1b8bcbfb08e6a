#include "navmc/gnss/lsq_solution.hpp"

#include "navmc/gnss/geometry.hpp"

#include "small_spd.hpp"

#include <cmath>
#include <vector>

namespace navmc {

namespace {


double weight(double sigma, bool weighted) {
  if (!weighted) return 1.0;
  return sigma > 0.0 ? 1.0 / (sigma * sigma) : 0.0;
}

}  // namespace

const char* to_string(LsqStatus status) {
  switch (status) {
    case LsqStatus::kOk: return "ok";
    case LsqStatus::kTooFewSatellites: return "too few satellites (< 4)";
    case LsqStatus::kSingularGeometry: return "singular geometry";
    case LsqStatus::kNotConverged: return "not converged";
  }
  return "?";
}

Eigen::Matrix4d normal_matrix(std::span<const SatelliteObservation> sats, const Eigen::Vector3d& r_eb_e,
                              bool weighted) {
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  for (const SatelliteObservation& s : sats) {
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, r_eb_e, Eigen::Vector3d::Zero());
    Eigen::Vector4d g;
    g << -los.u_bj_e, 1.0;
    N.noalias() += weight(s.sigma_pseudorange, weighted) * g * g.transpose();
  }
  return N;
}

bool lsq_gain(std::span<const SatelliteObservation> sats, const Eigen::Vector3d& r_eb_e, bool rate,
              Eigen::Matrix<double, 4, Eigen::Dynamic>& A, const LsqOptions& options) {
  if (sats.size() < 4) return false;
  Eigen::Matrix<double, 4, Eigen::Dynamic> GtW(4, static_cast<Eigen::Index>(sats.size()));
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  for (std::size_t j = 0; j < sats.size(); ++j) {
    const SatelliteObservation& s = sats[j];
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, r_eb_e, Eigen::Vector3d::Zero());
    Eigen::Vector4d g;
    g << -los.u_bj_e, 1.0;
    const double w = weight(rate ? s.sigma_pseudorange_rate : s.sigma_pseudorange, options.weighted);
    GtW.col(static_cast<Eigen::Index>(j)) = w * g;
    N.noalias() += w * g * g.transpose();
  }
  Eigen::Matrix4d N_inv;
  if (!detail::invert_spd4(N, N_inv)) return false;
  A = N_inv * GtW;
  return true;
}

PositionSolution solve_position(std::span<const SatelliteObservation> sats, const Eigen::Vector3d& r_guess,
                                double clock_guess, const LsqOptions& options, const EarthModel& earth) {
  PositionSolution sol;
  sol.n_used = static_cast<int>(sats.size());
  sol.r_eb_e = r_guess;
  sol.clock_bias = clock_guess;
  if (sats.size() < 4) {
    sol.status = LsqStatus::kTooFewSatellites;
    return sol;
  }
  sol.status = LsqStatus::kNotConverged;
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  for (int it = 0; it < options.max_iterations; ++it) {
    N.setZero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (const SatelliteObservation& s : sats) {
      const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, sol.r_eb_e, Eigen::Vector3d::Zero());
      Eigen::Vector4d g;
      g << -los.u_bj_e, 1.0;
      const double w = weight(s.sigma_pseudorange, options.weighted);
      const double residual = s.pseudorange - (los.range + sol.clock_bias);
      N.noalias() += w * g * g.transpose();
      b.noalias() += w * residual * g;
    }
    Eigen::Matrix4d N_inv;
    if (!detail::invert_spd4(N, N_inv)) {
      sol.status = LsqStatus::kSingularGeometry;
      return sol;
    }
    const Eigen::Vector4d dx = N_inv * b;
    sol.r_eb_e += dx.head<3>();
    sol.clock_bias += dx(3);
    sol.iterations = it + 1;
    if (dx.norm() < options.convergence) {
      sol.status = LsqStatus::kOk;
      break;
    }
  }
  // Covariance and DOP at the final point.
  N = normal_matrix(sats, sol.r_eb_e, options.weighted);
  if (!detail::invert_spd4(N, sol.covariance)) {
    sol.status = LsqStatus::kSingularGeometry;
    return sol;
  }
  std::vector<Eigen::Vector3d> u;
  u.reserve(sats.size());
  for (const SatelliteObservation& s : sats) {
    u.push_back(line_of_sight(s.r_ej_e, s.v_ej_e, sol.r_eb_e, Eigen::Vector3d::Zero()).u_bj_e);
  }
  const Geodetic g = earth.ecef_to_geodetic(sol.r_eb_e);
  sol.dop = compute_dop(u, EarthModel::C_n_e(g.lat, g.lon));
  return sol;
}

VelocitySolution solve_velocity(std::span<const SatelliteObservation> sats, const Eigen::Vector3d& r_eb_e,
                                const LsqOptions& options) {
  VelocitySolution sol;
  sol.n_used = static_cast<int>(sats.size());
  if (sats.size() < 4) {
    sol.status = LsqStatus::kTooFewSatellites;
    return sol;
  }
  // rhodot = u.(C(v_s + W r_s) - W r_r) - u.v_r + d: linear in [v_r, d] with rows [-u, 1].
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (const SatelliteObservation& s : sats) {
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, r_eb_e, Eigen::Vector3d::Zero());
    Eigen::Vector4d g;
    g << -los.u_bj_e, 1.0;
    const double w = weight(s.sigma_pseudorange_rate, options.weighted);
    N.noalias() += w * g * g.transpose();
    b.noalias() += w * (s.pseudorange_rate - los.range_rate) * g;
  }
  if (!detail::invert_spd4(N, sol.covariance)) {
    sol.status = LsqStatus::kSingularGeometry;
    return sol;
  }
  const Eigen::Vector4d x = sol.covariance * b;
  sol.v_eb_e = x.head<3>();
  sol.clock_drift = x(3);
  sol.status = LsqStatus::kOk;
  return sol;
}

}  // namespace navmc
