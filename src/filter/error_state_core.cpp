// GCC 12 false positives inside its own AVX-512 intrinsics when Eigen's GEMM kernel is inlined
// with -march=native (GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "navmc/filter/error_state_core.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/ins/strapdown.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace navmc::filter {

using state::kAtt;
using state::kBa;
using state::kBg;
using state::kPos;
using state::kVel;

double chi_square_gate_threshold(double probability) {
  if (probability == 0.0) return std::numeric_limits<double>::infinity();
  if (!(probability > 0.0 && probability < 1.0)) {
    throw std::invalid_argument("gate_probability must be in [0, 1) (-)");
  }
  return boost::math::quantile(boost::math::chi_squared(1.0), probability);
}

template <int Nx>
ErrorStateCore<Nx>::ErrorStateCore(const FilterConfig& cfg, const EarthModel& earth,
                                   const NavState& nav0, const InertialBiases& biases0,
                                   const ClockState& clock0, const Cov& P0)
    : cfg_(cfg), earth_(&earth), nav_(nav0), biases_(biases0), P_(P0), P_time_(nav0.t) {
  if (auto msg = cfg_.validate()) throw std::invalid_argument("FilterConfig: " + *msg);
  if (!P0.allFinite() || !P0.isApprox(P0.transpose(), 1e-12) ||
      P0.llt().info() != Eigen::Success) {
    throw std::invalid_argument("P0 must be finite, symmetric and positive definite");
  }
  if constexpr (kHasClock) clock_ = clock0;
  Qc_ = continuous_process_noise(cfg_).template topLeftCorner<Nx, Nx>();
  gate_threshold_ = chi_square_gate_threshold(cfg_.gate_probability);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

template <int Nx>
void ErrorStateCore<Nx>::propagate(const ImuIncrement& measured) {
  if (!(measured.dt > 0.0) || !std::isfinite(measured.dt)) {
    throw std::invalid_argument("ImuIncrement.dt must be finite and > 0 (s)");
  }
  if (!health_.ok()) return;
  const double dt = measured.dt;
  ImuIncrement corrected = measured;
  corrected.dv_ib_b -= biases_.b_a * dt;
  corrected.dtheta_ib_b -= biases_.b_g * dt;

  const Eigen::Matrix3d C_prev = nav_.C_b_e;
  nav_ = strapdown_update(*earth_, nav_, corrected);

  // Estimates follow the mean bias dynamics so that the error obeys d(db)/dt = -beta db + w.
  if (cfg_.accel_bias.model == BiasModel::kGaussMarkov) {
    biases_.b_a *= std::exp(-dt / cfg_.accel_bias.tau);
  }
  if (cfg_.gyro_bias.model == BiasModel::kGaussMarkov) {
    biases_.b_g *= std::exp(-dt / cfg_.gyro_bias.tau);
  }
  if constexpr (kHasClock) clock_.bias += clock_.drift * dt;

  const Eigen::Matrix3d C_mid = 0.5 * (C_prev + nav_.C_b_e);
  acc_C_dv_ += C_mid * corrected.dv_ib_b;
  acc_C_dt_ += C_mid * dt;
  acc_T_ += dt;
  ++acc_steps_;
  if (acc_steps_ >= cfg_.covariance_interval_steps) flush_covariance();
}

template <int Nx>
void ErrorStateCore<Nx>::flush_covariance() {
  if (acc_steps_ == 0) return;
  LinearizationPoint lp;
  lp.r_eb_e = nav_.r_eb_e;
  lp.C_b_e = acc_C_dt_ / acc_T_;
  lp.f_ib_e = acc_C_dv_ / acc_T_;
  lp.gravity_gradient = gravity_gradient_.at(*earth_, nav_.r_eb_e);
  const Cov F = error_dynamics(cfg_, *earth_, lp).template topLeftCorner<Nx, Nx>();
  const Discretized<Nx> d = discretize<Nx>(F, Qc_, acc_T_);
  P_ = d.Phi * P_ * d.Phi.transpose() + d.Qd;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  P_time_ = nav_.t;
  acc_steps_ = 0;
  acc_T_ = 0.0;
  acc_C_dv_.setZero();
  acc_C_dt_.setZero();
  check_health(false);
}

template <int Nx>
bool ErrorStateCore<Nx>::begin_update() {
  if (!health_.ok()) return false;
  flush_covariance();
  dx_.setZero();
  return health_.ok();
}

template <int Nx>
ScalarInnovation ErrorStateCore<Nx>::process_scalar(const Row& H, double z, double R) {
  ScalarInnovation out;
  const Vec PHt = P_ * H.transpose();
  const double S = H.dot(PHt) + R;
  const double nu = z - H.dot(dx_);
  out.innovation = nu;
  out.variance = S;
  if (!(S > 0.0) || !std::isfinite(S) || !std::isfinite(nu)) {
    set_failure(std::isfinite(S) && std::isfinite(nu) ? FilterStatus::kNotPositiveDefinite
                                                      : FilterStatus::kNonFinite,
                "innovation variance not positive / not finite");
    out.normalized = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.normalized = nu / std::sqrt(S);
  out.accepted = (nu * nu <= gate_threshold_ * S);
  if (!out.accepted) return out;

  const Vec K = PHt / S;
  dx_ += K * nu;
  // Joseph form (I - K H) P (I - K H)^T + K R K^T, in O(Nx^2) for a scalar measurement.
  const Cov A = P_ - K * PHt.transpose();  // (I - K H) P, using H P = (P H^T)^T
  const Vec AHt = A * H.transpose();
  P_ = A - AHt * K.transpose() + (R * K) * K.transpose();
  return out;
}

template <int Nx>
void ErrorStateCore<Nx>::finish_update() {
  if (!health_.ok()) return;
  nav_.r_eb_e -= dx_.template segment<3>(kPos);
  nav_.v_eb_e -= dx_.template segment<3>(kVel);
  nav_.C_b_e = orthonormalize(exp_so3(dx_.template segment<3>(kAtt)) * nav_.C_b_e);
  biases_.b_a -= dx_.template segment<3>(kBa);
  biases_.b_g -= dx_.template segment<3>(kBg);
  if constexpr (kHasClock) {
    clock_.bias -= dx_(state::kClkBias);
    clock_.drift -= dx_(state::kClkDrift);
  }
  dx_.setZero();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  check_health(true);
}

template <int Nx>
void ErrorStateCore<Nx>::check_health(bool factorize) {
  if (!health_.ok()) return;
  if (!P_.allFinite() || !nav_.r_eb_e.allFinite() || !nav_.v_eb_e.allFinite() ||
      !nav_.C_b_e.allFinite() || !biases_.b_a.allFinite() || !biases_.b_g.allFinite() ||
      !std::isfinite(clock_.bias) || !std::isfinite(clock_.drift)) {
    set_failure(FilterStatus::kNonFinite, "non-finite state or covariance");
    return;
  }
  if (factorize && P_.llt().info() != Eigen::Success) {
    set_failure(FilterStatus::kNotPositiveDefinite, "P not positive definite (LLT failed)");
    return;
  }
  const double pos_sigma = std::sqrt(P_.template block<3, 3>(kPos, kPos).trace());
  if (pos_sigma > cfg_.divergence_position_sigma) {
    set_failure(FilterStatus::kBoundExceeded,
                "position sigma above FilterConfig::divergence_position_sigma");
  }
}

template <int Nx>
void ErrorStateCore<Nx>::set_failure(FilterStatus s, const char* reason) {
  if (!health_.ok()) return;  // keep the first cause
  health_.status = s;
  health_.reason = reason;
}

template class ErrorStateCore<state::kNx>;
template class ErrorStateCore<state::kNxInertial>;

}  // namespace navmc::filter
