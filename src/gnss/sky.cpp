#include "navmc/gnss/sky.hpp"

#include "navmc/units.hpp"

#include "small_spd.hpp"

#include <algorithm>
#include <cmath>

namespace navmc {

ElevationAzimuth elevation_azimuth(const Eigen::Matrix3d& C_n_e, const Eigen::Vector3d& u_bj_e) {
  const Eigen::Vector3d u_n = C_n_e.transpose() * u_bj_e;
  ElevationAzimuth ea;
  ea.elevation = std::asin(std::clamp(-u_n.z(), -1.0, 1.0));
  double az = std::atan2(u_n.y(), u_n.x());
  if (az < 0.0) az += 2.0 * units::kPi;
  ea.azimuth = az;
  return ea;
}

ElevationAzimuth elevation_azimuth(const EarthModel& earth, const Eigen::Vector3d& r_eb_e,
                                   const Eigen::Vector3d& u_bj_e) {
  const Geodetic g = earth.ecef_to_geodetic(r_eb_e);
  return elevation_azimuth(EarthModel::C_n_e(g.lat, g.lon), u_bj_e);
}

Dop compute_dop(std::span<const Eigen::Vector3d> u_bj_e, const Eigen::Matrix3d& C_n_e) {
  Dop dop;
  if (u_bj_e.size() < 4) return dop;
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  for (const Eigen::Vector3d& u : u_bj_e) {
    Eigen::Vector4d g;
    g << -u, 1.0;
    N.noalias() += g * g.transpose();
  }
  Eigen::Matrix4d Q;
  if (!detail::invert_spd4(N, Q)) return dop;
  const Eigen::Matrix3d Q_n = C_n_e.transpose() * Q.topLeftCorner<3, 3>() * C_n_e;
  dop.gdop = std::sqrt(Q.trace());
  dop.pdop = std::sqrt(Q.topLeftCorner<3, 3>().trace());
  dop.hdop = std::sqrt(Q_n(0, 0) + Q_n(1, 1));
  dop.vdop = std::sqrt(Q_n(2, 2));
  dop.tdop = std::sqrt(Q(3, 3));
  dop.valid = true;
  return dop;
}

}  // namespace navmc
