#include "navmc/imu/imu_simulator.hpp"

#include <cmath>
#include <stdexcept>

namespace navmc {

namespace {

constexpr std::uint16_t kAccelSub = 0;
constexpr std::uint16_t kGyroSub = 1;
constexpr std::uint16_t kGmInitialSub = 1;

bool nonzero(const Eigen::Vector3d& v) { return (v.array() != 0.0).any(); }

void require_valid(const ImuErrorModel& model) {
  if (auto m = model.validate()) throw std::invalid_argument("ImuErrorModel: " + *m);
}

Eigen::Vector3d draw3(const PhiloxStream& s, std::uint64_t first) {
  double z[3];
  s.normals(first, std::span<double>(z, 3));
  return Eigen::Vector3d(z[0], z[1], z[2]);
}

/// I + S + M for one triad; scale factors and off-diagonals drawn from substream `sub`.
Eigen::Matrix3d sensor_matrix(const InertialSensorErrors& e, const PhiloxStream& s) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity() + e.misalignment;
  A.diagonal() += e.scale_factor;
  if (nonzero(e.scale_factor_sigma)) {
    A.diagonal() += e.scale_factor_sigma.cwiseProduct(draw3(s, 0));
  }
  if (e.misalignment_sigma > 0.0) {
    double z[6];
    s.normals(3, std::span<double>(z, 6));
    // Off-diagonal order (0,1) (0,2) (1,0) (1,2) (2,0) (2,1): part of the stream contract.
    int j = 0;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        if (r != c) A(r, c) += e.misalignment_sigma * z[j++];
      }
    }
  }
  return A;
}

}  // namespace

ImuRunErrors draw_imu_run_errors(const ImuErrorModel& model, std::uint64_t campaign_seed,
                                 std::uint32_t run_index) {
  require_valid(model);
  ImuRunErrors run;
  run.accel_matrix = sensor_matrix(
      model.accel, PhiloxStream(campaign_seed, run_index, NoiseSource::kImuScaleMisalign, kAccelSub));
  run.gyro_matrix = sensor_matrix(
      model.gyro, PhiloxStream(campaign_seed, run_index, NoiseSource::kImuScaleMisalign, kGyroSub));
  run.gyro_g_sensitivity = model.gyro_g_sensitivity;
  if (model.gyro_g_sensitivity_sigma > 0.0) {
    const PhiloxStream s(campaign_seed, run_index, NoiseSource::kImuGSensitivity);
    double z[9];
    s.normals(0, std::span<double>(z, 9));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        run.gyro_g_sensitivity(r, c) += model.gyro_g_sensitivity_sigma * z[3 * r + c];
      }
    }
  }
  run.accel_bias_constant = model.accel.fixed_bias;
  if (nonzero(model.accel.turn_on_bias_sigma)) {
    const PhiloxStream s(campaign_seed, run_index, NoiseSource::kImuAccelTurnOn);
    run.accel_bias_constant += model.accel.turn_on_bias_sigma.cwiseProduct(draw3(s, 0));
  }
  run.gyro_bias_constant = model.gyro.fixed_bias;
  if (nonzero(model.gyro.turn_on_bias_sigma)) {
    const PhiloxStream s(campaign_seed, run_index, NoiseSource::kImuGyroTurnOn);
    run.gyro_bias_constant += model.gyro.turn_on_bias_sigma.cwiseProduct(draw3(s, 0));
  }
  return run;
}

ImuSimulator::ImuSimulator(const ImuErrorModel& model, std::uint64_t campaign_seed,
                           std::uint32_t run_index)
    : model_(model),
      run_(draw_imu_run_errors(model, campaign_seed, run_index)),
      accel_white_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuAccelWhite)},
      gyro_white_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuGyroWhite)},
      accel_gm_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuAccelMarkov)},
      gyro_gm_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuGyroMarkov)},
      accel_rw_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuAccelRandomWalk)},
      gyro_rw_{PhiloxStream(campaign_seed, run_index, NoiseSource::kImuGyroRandomWalk)} {
  accel_white_.active = nonzero(model_.accel.white_noise_density);
  gyro_white_.active = nonzero(model_.gyro.white_noise_density);
  accel_gm_.active = nonzero(model_.accel.gauss_markov_sigma);
  gyro_gm_.active = nonzero(model_.gyro.gauss_markov_sigma);
  accel_rw_.active = nonzero(model_.accel.bias_random_walk);
  gyro_rw_.active = nonzero(model_.gyro.bias_random_walk);
  // Start the Gauss-Markov biases in their stationary distribution N(0, sigma^2), so the bias
  // statistics do not depend on time since start.
  if (accel_gm_.active) {
    const PhiloxStream s(campaign_seed, run_index, NoiseSource::kImuAccelMarkov, kGmInitialSub);
    gm_a_ = model_.accel.gauss_markov_sigma.cwiseProduct(draw3(s, 0));
  }
  if (gyro_gm_.active) {
    const PhiloxStream s(campaign_seed, run_index, NoiseSource::kImuGyroMarkov, kGmInitialSub);
    gm_g_ = model_.gyro.gauss_markov_sigma.cwiseProduct(draw3(s, 0));
  }
  b_a_ = run_.accel_bias_constant + gm_a_;
  b_g_ = run_.gyro_bias_constant + gm_g_;
}

void ImuSimulator::refill(std::uint64_t k) {
  block_start_ = k - k % kBlock;
  for (Source* s : {&accel_white_, &gyro_white_, &accel_gm_, &gyro_gm_, &accel_rw_, &gyro_rw_}) {
    if (s->active) s->stream.normals(3 * block_start_, std::span<double>(s->buf));
  }
}

Eigen::Vector3d ImuSimulator::normals3(const Source& s) const {
  const std::size_t j = 3 * static_cast<std::size_t>(k_ - block_start_);
  return Eigen::Vector3d(s.buf[j], s.buf[j + 1], s.buf[j + 2]);
}

void ImuSimulator::update_dt_constants(double dt) {
  cached_dt_ = dt;
  sqrt_dt_ = std::sqrt(dt);
  for (int i = 0; i < 3; ++i) {
    // Exact first-order Gauss-Markov discretization; -expm1 keeps precision when dt << tau.
    phi_a_[i] = std::exp(-dt / model_.accel.gauss_markov_tau[i]);
    phi_g_[i] = std::exp(-dt / model_.gyro.gauss_markov_tau[i]);
    drive_a_[i] = model_.accel.gauss_markov_sigma[i] *
                  std::sqrt(-std::expm1(-2.0 * dt / model_.accel.gauss_markov_tau[i]));
    drive_g_[i] = model_.gyro.gauss_markov_sigma[i] *
                  std::sqrt(-std::expm1(-2.0 * dt / model_.gyro.gauss_markov_tau[i]));
  }
  // White noise of PSD q^2 integrated over dt has variance q^2 dt (Groves (4.20)).
  white_a_ = model_.accel.white_noise_density * sqrt_dt_;
  white_g_ = model_.gyro.white_noise_density * sqrt_dt_;
  rw_step_a_ = model_.accel.bias_random_walk * sqrt_dt_;
  rw_step_g_ = model_.gyro.bias_random_walk * sqrt_dt_;
}

namespace {

/// Quantize `x` plus the carried residual to multiples of `lsb`; the new residual carries the
/// rounding error into the next interval so the running sum stays within lsb/2 of the truth.
void quantize(Eigen::Vector3d& x, Eigen::Vector3d& residual, double lsb) {
  for (int i = 0; i < 3; ++i) {
    const double u = x[i] + residual[i];
    const double q = lsb * std::nearbyint(u / lsb);
    residual[i] = u - q;
    x[i] = q;
  }
}

}  // namespace

ImuIncrement ImuSimulator::measure(const ImuIncrement& truth) {
  if (!(truth.dt > 0.0)) throw std::invalid_argument("ImuSimulator::measure: dt must be > 0 (s)");
  // Truth intervals are differences of sample times (~1e-13 s rounding at t ~ 1e3 s, i.e. 1e-11
  // of a 10 ms step): refresh the exp/sqrt constants only on a real rate change (relative 1e-9;
  // the noise scales then differ from exact by < 1e-9 relative).
  if (!(std::abs(truth.dt - cached_dt_) <= 1e-9 * cached_dt_)) update_dt_constants(truth.dt);
  if (k_ < block_start_ || k_ - block_start_ >= kBlock) refill(k_);

  // Bias over this interval (fixed + turn-on + GM + random walk), held constant within it.
  b_a_ = run_.accel_bias_constant + gm_a_ + rw_a_;
  b_g_ = run_.gyro_bias_constant + gm_g_ + rw_g_;

  ImuIncrement out;
  out.t = truth.t;
  out.dt = truth.dt;
  out.dv_ib_b = run_.accel_matrix * truth.dv_ib_b + b_a_ * truth.dt;
  out.dtheta_ib_b = run_.gyro_matrix * truth.dtheta_ib_b +
                    run_.gyro_g_sensitivity * truth.dv_ib_b + b_g_ * truth.dt;
  if (accel_white_.active) out.dv_ib_b += white_a_.cwiseProduct(normals3(accel_white_));
  if (gyro_white_.active) out.dtheta_ib_b += white_g_.cwiseProduct(normals3(gyro_white_));
  if (model_.accel.quantization > 0.0) {
    quantize(out.dv_ib_b, quant_residual_v_, model_.accel.quantization);
  }
  if (model_.gyro.quantization > 0.0) {
    quantize(out.dtheta_ib_b, quant_residual_theta_, model_.gyro.quantization);
  }

  // Propagate the in-run biases to the next interval.
  if (accel_gm_.active) {
    gm_a_ = phi_a_.cwiseProduct(gm_a_) + drive_a_.cwiseProduct(normals3(accel_gm_));
  }
  if (gyro_gm_.active) {
    gm_g_ = phi_g_.cwiseProduct(gm_g_) + drive_g_.cwiseProduct(normals3(gyro_gm_));
  }
  if (accel_rw_.active) rw_a_ += rw_step_a_.cwiseProduct(normals3(accel_rw_));
  if (gyro_rw_.active) rw_g_ += rw_step_g_.cwiseProduct(normals3(gyro_rw_));
  ++k_;
  return out;
}

ImuSimulation simulate_imu(const ImuErrorModel& model, std::span<const ImuIncrement> truth,
                           std::uint64_t campaign_seed, std::uint32_t run_index) {
  ImuSimulator sim(model, campaign_seed, run_index);
  ImuSimulation out;
  out.run_errors = sim.run_errors();
  out.measured.reserve(truth.size());
  out.accel_bias.reserve(truth.size());
  out.gyro_bias.reserve(truth.size());
  for (const ImuIncrement& inc : truth) {
    out.measured.push_back(sim.measure(inc));
    out.accel_bias.push_back(sim.accel_bias());
    out.gyro_bias.push_back(sim.gyro_bias());
  }
  return out;
}

}  // namespace navmc
