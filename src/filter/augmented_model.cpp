#include "navmc/filter/augmented_model.hpp"

namespace navmc::filter {

AugmentedOffsets AugmentedOffsets::of(const FilterConfig& cfg) {
  AugmentedOffsets o;
  if (cfg.accel_scale_factor.estimated) {
    o.accel_sf = o.n;
    o.n += 3;
  }
  if (cfg.gyro_scale_factor.estimated) {
    o.gyro_sf = o.n;
    o.n += 3;
  }
  if (cfg.accel_misalignment.estimated) {
    o.accel_misalignment = o.n;
    o.n += 6;
  }
  if (cfg.gyro_misalignment.estimated) {
    o.gyro_misalignment = o.n;
    o.n += 6;
  }
  return o;
}

AugMat augmented_error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                const AugmentedOffsets& off, const AugmentedLinearization& lin) {
  AugMat F = AugMat::Zero(off.n, off.n);
  F.topLeftCorner<state::kNx, state::kNx>() = error_dynamics(cfg, earth, lin.base);
  if (off.accel_sf >= 0) {
    F.block<3, 3>(state::kVel, off.accel_sf) = -lin.C_diag_f;
    F.block<3, 3>(off.accel_sf, off.accel_sf).diagonal().setConstant(-cfg.accel_scale_factor.process.beta());
  }
  if (off.gyro_sf >= 0) {
    F.block<3, 3>(state::kAtt, off.gyro_sf) = lin.C_diag_omega;
    F.block<3, 3>(off.gyro_sf, off.gyro_sf).diagonal().setConstant(-cfg.gyro_scale_factor.process.beta());
  }
  if (off.accel_misalignment >= 0) {
    F.block<3, 6>(state::kVel, off.accel_misalignment) = -lin.C_M_f;
    F.block<6, 6>(off.accel_misalignment, off.accel_misalignment).diagonal().setConstant(-cfg.accel_misalignment.process.beta());
  }
  if (off.gyro_misalignment >= 0) {
    F.block<3, 6>(state::kAtt, off.gyro_misalignment) = lin.C_M_omega;
    F.block<6, 6>(off.gyro_misalignment, off.gyro_misalignment).diagonal().setConstant(-cfg.gyro_misalignment.process.beta());
  }
  return F;
}

AugMat augmented_process_noise(const FilterConfig& cfg, const AugmentedOffsets& off) {
  AugMat Qc = AugMat::Zero(off.n, off.n);
  Qc.topLeftCorner<state::kNx, state::kNx>() = continuous_process_noise(cfg);
  const double s = cfg.process_noise_scale;
  if (off.accel_sf >= 0) {
    Qc.block<3, 3>(off.accel_sf, off.accel_sf).diagonal().setConstant(s * cfg.accel_scale_factor.process.driving_psd());
  }
  if (off.gyro_sf >= 0) {
    Qc.block<3, 3>(off.gyro_sf, off.gyro_sf).diagonal().setConstant(s * cfg.gyro_scale_factor.process.driving_psd());
  }
  if (off.accel_misalignment >= 0) {
    Qc.block<6, 6>(off.accel_misalignment, off.accel_misalignment).diagonal().setConstant(s * cfg.accel_misalignment.process.driving_psd());
  }
  if (off.gyro_misalignment >= 0) {
    Qc.block<6, 6>(off.gyro_misalignment, off.gyro_misalignment).diagonal().setConstant(s * cfg.gyro_misalignment.process.driving_psd());
  }
  return Qc;
}

void discretize_augmented(const AugMat& F, const AugMat& Qc, double T, AugMat& Phi, AugMat& Qd) {
  const Eigen::Index n = F.rows();
  AugMat FT = F * T;
  Phi = AugMat::Identity(n, n);
  Phi += FT;
  AugMat FT2(n, n);
  FT2.noalias() = FT * FT;
  Phi += 0.5 * FT2;
  AugMat A(n, n);
  A.noalias() = F * Qc;
  AugMat At = A.transpose();
  A += At;  // F Qc + Qc F^T (Qc symmetric)
  AugMat FA(n, n);
  FA.noalias() = F * A;
  Qd = Qc * T + A * (0.5 * T * T);
  Qd += (FA + FA.transpose()) * (T * T * T / 6.0);
}

}  // namespace navmc::filter
