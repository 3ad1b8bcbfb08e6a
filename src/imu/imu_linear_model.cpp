#include "navmc/imu/imu_linear_model.hpp"

namespace navmc {

namespace {

void push_if_nonzero(std::vector<ImuComponent>& out, const ImuComponent& c) {
  if (c.mean != 0.0 || c.variance > 0.0 || c.driving_psd > 0.0) out.push_back(c);
}

void triad_components(const InertialSensorErrors& s, ImuTriad triad, std::vector<ImuComponent>& out) {
  for (int i = 0; i < 3; ++i) {
    ImuComponent c;
    c.triad = triad;
    c.row = c.col = i;
    c.kind = ImuComponentKind::kBiasConstant;
    c.mean = s.fixed_bias(i);
    c.variance = s.turn_on_bias_sigma(i) * s.turn_on_bias_sigma(i);
    push_if_nonzero(out, c);

    ImuComponent gm = c;
    gm.kind = ImuComponentKind::kBiasGaussMarkov;
    gm.mean = 0.0;
    gm.beta = 1.0 / s.gauss_markov_tau(i);
    gm.variance = s.gauss_markov_sigma(i) * s.gauss_markov_sigma(i);
    gm.driving_psd = s.gauss_markov_psd()(i);
    push_if_nonzero(out, gm);

    ImuComponent rw = c;
    rw.kind = ImuComponentKind::kBiasRandomWalk;
    rw.mean = 0.0;
    rw.variance = 0.0;
    rw.driving_psd = s.bias_random_walk(i) * s.bias_random_walk(i);
    push_if_nonzero(out, rw);
  }
  for (int i = 0; i < 3; ++i) {
    ImuComponent c;
    c.triad = triad;
    c.kind = ImuComponentKind::kScaleFactor;
    c.row = c.col = i;
    c.mean = s.scale_factor(i);
    c.variance = s.scale_factor_sigma(i) * s.scale_factor_sigma(i);
    push_if_nonzero(out, c);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      ImuComponent c;
      c.triad = triad;
      c.kind = ImuComponentKind::kMisalignment;
      c.row = i;
      c.col = j;
      c.mean = s.misalignment(i, j);
      c.variance = s.misalignment_sigma * s.misalignment_sigma;
      push_if_nonzero(out, c);
    }
}

}  // namespace

std::vector<ImuComponent> imu_linear_components(const ImuErrorModel& model) {
  std::vector<ImuComponent> out;
  triad_components(model.accel, ImuTriad::kAccel, out);
  triad_components(model.gyro, ImuTriad::kGyro, out);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      ImuComponent c;
      c.triad = ImuTriad::kGyro;
      c.kind = ImuComponentKind::kGSensitivity;
      c.row = i;
      c.col = j;
      c.mean = model.gyro_g_sensitivity(i, j);
      c.variance = model.gyro_g_sensitivity_sigma * model.gyro_g_sensitivity_sigma;
      push_if_nonzero(out, c);
    }
  return out;
}

}  // namespace navmc
