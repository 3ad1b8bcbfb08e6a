#include "navmc/attitude/rotation.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/lincov/lincov.hpp"
#include "navmc/units.hpp"

#include <cmath>

namespace navmc::lincov {

Eigen::Matrix<double, 9, Eigen::Dynamic> ned_map(const NavState& truth, int n_states, const EarthModel& earth) {
  const Geodetic g = earth.ecef_to_geodetic(truth.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const Euler e = dcm_to_euler(C_n_e.transpose() * truth.C_b_e);
  // A small rotation d theta (NED) of C_b_n changes z-y-x Euler angles by J^-1 d theta, J the
  // Euler-rate matrix; C_hat_b_n = (I - [psi_n x]) C_b_n is the rotation -psi_n.
  Eigen::Matrix3d J;
  J.col(0) << std::cos(e.yaw) * std::cos(e.pitch), std::sin(e.yaw) * std::cos(e.pitch), -std::sin(e.pitch);
  J.col(1) << -std::sin(e.yaw), std::cos(e.yaw), 0.0;
  J.col(2) << 0.0, 0.0, 1.0;
  Eigen::Matrix<double, 9, Eigen::Dynamic> M = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, n_states);
  M.block<3, 3>(0, state::kPos) = C_n_e.transpose();
  M.block<3, 3>(3, state::kVel) = C_n_e.transpose();
  M.block<3, 3>(6, state::kAtt) = -J.inverse() * C_n_e.transpose() / units::kDeg;
  return M;
}

NedMoments ned_moments(const LinCovRecord& r, const NavState& truth, const EarthModel& earth) {
  const auto M = ned_map(truth, static_cast<int>(r.error_moment.rows()), earth);
  NedMoments out;
  out.error = M * r.error_moment * M.transpose();
  out.filter = M * r.filter_covariance * M.transpose();
  out.mean = r.error_mean.size() == M.cols() ? Eigen::Matrix<double, 9, 1>(M * r.error_mean)
                                             : Eigen::Matrix<double, 9, 1>::Zero();
  return out;
}

}  // namespace navmc::lincov
