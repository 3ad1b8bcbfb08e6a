// GCC 12 false positives inside its own AVX-512 intrinsics when Eigen's GEMM kernel is inlined
// with -march=native (GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "navmc/filter/process_model.hpp"

#include "navmc/attitude/rotation.hpp"

namespace navmc::filter {

using state::kAtt;
using state::kBa;
using state::kBg;
using state::kClkBias;
using state::kClkDrift;
using state::kPos;
using state::kVel;

Eigen::Matrix3d gravity_gradient(const EarthModel& earth, const Eigen::Vector3d& r_eb_e) {
  // Step 10 m: truncation ~ (h / |r|)^2 Gamma ~ 1e-17 1/s^2, round-off ~ 1e-15 / 20 ~ 1e-16 1/s^2.
  constexpr double kStep = 10.0;
  Eigen::Matrix3d G;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(j) = kStep;
    G.col(j) = (earth.gravity_ecef(r_eb_e + d) - earth.gravity_ecef(r_eb_e - d)) / (2.0 * kStep);
  }
  // Gravity is a potential gradient: symmetrise away the round-off.
  return 0.5 * (G + G.transpose());
}

const Eigen::Matrix3d& GravityGradientCache::at(const EarthModel& earth,
                                                const Eigen::Vector3d& r_eb_e) {
  if (!valid_ || (r_eb_e - r_).squaredNorm() > kRefreshDistance * kRefreshDistance) {
    gamma_ = gravity_gradient(earth, r_eb_e);
    r_ = r_eb_e;
    valid_ = true;
  }
  return gamma_;
}

state::StateCov error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                               const LinearizationPoint& lp) {
  state::StateCov F = state::StateCov::Zero();
  const Eigen::Matrix3d Omega_ie = skew(earth.omega_ie_e());
  F.block<3, 3>(kPos, kVel).setIdentity();
  F.block<3, 3>(kVel, kPos) = lp.gravity_gradient;
  F.block<3, 3>(kVel, kVel) = -2.0 * Omega_ie;
  F.block<3, 3>(kVel, kAtt) = skew(lp.f_ib_e);
  F.block<3, 3>(kVel, kBa) = -lp.C_b_e;
  F.block<3, 3>(kAtt, kAtt) = -Omega_ie;
  F.block<3, 3>(kAtt, kBg) = lp.C_b_e;
  F.block<3, 3>(kBa, kBa) = -cfg.accel_bias.beta() * Eigen::Matrix3d::Identity();
  F.block<3, 3>(kBg, kBg) = -cfg.gyro_bias.beta() * Eigen::Matrix3d::Identity();
  F(kClkBias, kClkDrift) = 1.0;
  return F;
}

state::StateCov continuous_process_noise(const FilterConfig& cfg) {
  state::StateCov Qc = state::StateCov::Zero();
  const double s = cfg.process_noise_scale;
  Qc.block<3, 3>(kVel, kVel).diagonal().setConstant(s * cfg.accel_vrw_psd);
  Qc.block<3, 3>(kAtt, kAtt).diagonal().setConstant(s * cfg.gyro_arw_psd);
  Qc.block<3, 3>(kBa, kBa).diagonal().setConstant(s * cfg.accel_bias.driving_psd());
  Qc.block<3, 3>(kBg, kBg).diagonal().setConstant(s * cfg.gyro_bias.driving_psd());
  Qc(kClkBias, kClkBias) = s * cfg.clock_sf;
  Qc(kClkDrift, kClkDrift) = s * cfg.clock_sg;
  return Qc;
}

template <int N>
Discretized<N> discretize(const Eigen::Matrix<double, N, N>& F,
                          const Eigen::Matrix<double, N, N>& Qc, double T) {
  using Mat = Eigen::Matrix<double, N, N>;
  const Mat FT = F * T;
  Discretized<N> d;
  d.Phi = Mat::Identity() + FT + 0.5 * FT * FT;
  const Mat FQ = F * Qc;
  const Mat A = FQ + FQ.transpose();  // F Qc + Qc F^T (Qc symmetric)
  const Mat FA = F * A;
  d.Qd = Qc * T + A * (0.5 * T * T) + (FA + FA.transpose()) * (T * T * T / 6.0);
  return d;
}

template Discretized<state::kNx> discretize<state::kNx>(const state::StateCov&,
                                                        const state::StateCov&, double);
template Discretized<state::kNxInertial> discretize<state::kNxInertial>(
    const Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>&,
    const Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>&, double);

}  // namespace navmc::filter
