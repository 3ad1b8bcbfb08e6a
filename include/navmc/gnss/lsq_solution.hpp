#pragma once
/// @file
/// Single-epoch least-squares GPS solutions: position + clock bias (Gauss-Newton on the
/// pseudoranges) and velocity + clock drift (linear, from the pseudorange rates), with the same
/// Sagnac-consistent model as the simulator (line_of_sight()). Never throws on poor geometry:
/// the status says why there is no solution.

#include "navmc/earth/earth_model.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/gnss/sky.hpp"

#include <Eigen/Core>

#include <span>

namespace navmc {

enum class LsqStatus {
  kOk = 0,
  kTooFewSatellites,  ///< fewer than 4 observations
  kSingularGeometry,  ///< G^T W G not invertible (a Cholesky pivot below 1e-12 of the largest diagonal)
  kNotConverged,      ///< Gauss-Newton did not converge in max_iterations
};

const char* to_string(LsqStatus status);

struct LsqOptions {
  /// true: W = diag(1/sigma^2) from sigma_pseudorange(_rate), covariance in m^2 / (m/s)^2;
  /// false: W = I, covariance = (G^T G)^-1, i.e. for a unit (1 m or 1 m/s) sigma.
  bool weighted = true;
  int max_iterations = 20;
  double convergence = 1e-4;  ///< stop when the position+clock update is below this (m)
};

struct PositionSolution {
  LsqStatus status = LsqStatus::kTooFewSatellites;
  Eigen::Vector3d r_eb_e = Eigen::Vector3d::Zero();  ///< (m, ECEF)
  double clock_bias = 0.0;                           ///< c dt_rx (m)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< [r_eb_e, clock_bias] (m^2)
  Dop dop;
  int n_used = 0;
  int iterations = 0;
};

struct VelocitySolution {
  LsqStatus status = LsqStatus::kTooFewSatellites;
  Eigen::Vector3d v_eb_e = Eigen::Vector3d::Zero();  ///< (m/s, ECEF)
  double clock_drift = 0.0;                          ///< c ddt_rx (m/s)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< [v_eb_e, clock_drift] ((m/s)^2)
  int n_used = 0;
};

/// Rows of the geometry matrix G = [-u_bj_e^T, 1] at r_eb_e (ECEF), for σ²(GᵀG)⁻¹ predictions.
/// Shares the design matrix with solve_position (Sagnac-rotated line of sight).
Eigen::Matrix4d normal_matrix(std::span<const SatelliteObservation> sats,
                              const Eigen::Vector3d& r_eb_e, bool weighted);

/// The linear map of the least-squares solutions near r_eb_e (ECEF, m): for small measurement
/// errors d, the solution error is A d with A = (G^T W G)^-1 G^T W (4 x n, rows: position (m) and
/// clock bias (m) for the pseudoranges; velocity (m/s) and clock drift (m/s) for the rates, with
/// `rate`), G and W as in solve_position / solve_velocity. For linear covariance analysis.
/// @return false (A untouched) with fewer than 4 satellites or a singular geometry
bool lsq_gain(std::span<const SatelliteObservation> sats, const Eigen::Vector3d& r_eb_e, bool rate,
              Eigen::Matrix<double, 4, Eigen::Dynamic>& A, const LsqOptions& options = {});

/// @param r_guess, clock_guess  starting point (the Earth centre works for GPS)
PositionSolution solve_position(std::span<const SatelliteObservation> sats,
                                const Eigen::Vector3d& r_guess = Eigen::Vector3d::Zero(),
                                double clock_guess = 0.0, const LsqOptions& options = {},
                                const EarthModel& earth = EarthModel::wgs84());

/// @param r_eb_e receiver position (e.g. from solve_position) (m, ECEF)
VelocitySolution solve_velocity(std::span<const SatelliteObservation> sats,
                                const Eigen::Vector3d& r_eb_e, const LsqOptions& options = {});

}  // namespace navmc
