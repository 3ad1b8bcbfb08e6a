#pragma once
// Shared helpers for the INS tests: errors in the local NED frame and a vertical-channel hold.

#include <Eigen/Core>

#include "navmc/attitude/rotation.hpp"
#include "navmc/earth/earth_model.hpp"
#include "navmc/ins/nav_state.hpp"

namespace navmc::test {

struct NedError {
  Eigen::Vector3d dr_n = Eigen::Vector3d::Zero();  // position error, NED at truth (m)
  Eigen::Vector3d dv_n = Eigen::Vector3d::Zero();  // velocity error, NED at truth (m/s)
  double attitude = 0.0;                           // |log(C_true^T C_ins)| (rad)
};

inline NedError ned_error(const EarthModel& earth, const NavState& ins, const NavState& truth) {
  const Geodetic g = earth.ecef_to_geodetic(truth.r_eb_e);
  const Eigen::Matrix3d C_e_n = EarthModel::C_n_e(g.lat, g.lon).transpose();
  NedError e;
  e.dr_n = C_e_n * (ins.r_eb_e - truth.r_eb_e);
  e.dv_n = C_e_n * (ins.v_eb_e - truth.v_eb_e);
  e.attitude = log_so3(truth.C_b_e.transpose() * ins.C_b_e).norm();
  return e;
}

// The free-inertial vertical channel diverges (time constant sqrt(R / 2g) ~ 9.5 min). This hold
// resets the INS height and down velocity to truth after each step, leaving the horizontal
// channels free: position is moved along the local vertical at the INS position, and the down
// component of velocity (NED at the INS position) is replaced by the truth's.
inline void hold_vertical(const EarthModel& earth, NavState& ins, const NavState& truth) {
  Geodetic g = earth.ecef_to_geodetic(ins.r_eb_e);
  g.h = earth.ecef_to_geodetic(truth.r_eb_e).h;
  ins.r_eb_e = earth.geodetic_to_ecef(g);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  Eigen::Vector3d v_n = C_n_e.transpose() * ins.v_eb_e;
  v_n.z() = (C_n_e.transpose() * truth.v_eb_e).z();
  ins.v_eb_e = C_n_e * v_n;
}

}  // namespace navmc::test
