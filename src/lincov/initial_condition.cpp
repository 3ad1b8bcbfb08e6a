#include "initial_condition.hpp"

#include "navmc/attitude/rotation.hpp"

namespace navmc::lincov::detail {

FixedInitialError fixed_initial_error(const InitialErrorSpec& spec, const NavState& truth0, const EarthModel& earth) {
  FixedInitialError f;
  const Geodetic g = earth.ecef_to_geodetic(truth0.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const auto set3 = [&](int off, const Eigen::Vector3d& v) {
    f.value.segment<3>(off) = v;
    for (int i = 0; i < 3; ++i) f.fixed[static_cast<std::size_t>(off + i)] = true;
  };
  if (spec.position_ned) set3(state::kPos, C_n_e * *spec.position_ned);
  if (spec.velocity_ned) set3(state::kVel, C_n_e * *spec.velocity_ned);
  if (spec.attitude_ned) set3(state::kAtt, C_n_e * *spec.attitude_ned);
  if (spec.attitude_rpy) {
    // The run's definition exactly (not linearised): C_hat = exp(-[psi x]) C, psi = -log(C_hat C^T).
    const Euler t = dcm_to_euler(C_n_e.transpose() * truth0.C_b_e);
    const Eigen::Matrix3d C_hat_b_e =
        C_n_e * euler_to_dcm({t.roll + (*spec.attitude_rpy)(0), t.pitch + (*spec.attitude_rpy)(1),
                              t.yaw + (*spec.attitude_rpy)(2)});
    set3(state::kAtt, -log_so3(C_hat_b_e * truth0.C_b_e.transpose()));
  }
  if (spec.accel_bias) set3(state::kBa, *spec.accel_bias);
  if (spec.gyro_bias) set3(state::kBg, *spec.gyro_bias);
  if (spec.clock_bias) {
    f.value(state::kClkBias) = *spec.clock_bias;
    f.fixed[state::kClkBias] = true;
  }
  if (spec.clock_drift) {
    f.value(state::kClkDrift) = *spec.clock_drift;
    f.fixed[state::kClkDrift] = true;
  }
  return f;
}

}  // namespace navmc::lincov::detail
