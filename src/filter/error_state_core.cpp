#include "navmc/filter/error_state_core.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/ins/strapdown.hpp"
#include "simd/packet8.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace navmc::filter {

using state::kAtt;
using state::kBa;
using state::kBg;
using state::kPos;
using state::kVel;

namespace {

using simd::add8;
using simd::fma8;
using simd::kLanes;
using simd::load8;
using simd::mul8;
using simd::store8;
using simd::V8;
using simd::zero8;

// The padded work rows of the update (kS doubles, a multiple of 8) are swept as whole packets:
// GCC 12 vectorises the plain loops across the wrong loop (gathers over the non-zeros of H),
// and a fixed number of full-width operations beats a remainder loop.
constexpr int packets(int n) { return n / kLanes; }

}  // namespace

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
  if (cfg_.has_augmented_states()) {
    throw std::invalid_argument("FilterConfig: optional states (scale factors) need the augmented "
                                "filter (AugmentedTcEkf), not the 15/17-state one");
  }
  if (!P0.allFinite() || !P0.isApprox(P0.transpose(), 1e-12) ||
      P0.llt().info() != Eigen::Success) {
    throw std::invalid_argument("P0 must be finite, symmetric and positive definite");
  }
  if constexpr (kHasClock) clock_ = clock0;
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
  // The IMU rate is normally constant: two exp() per rate change only (relative 1e-9 ignores the
  // last-bit jitter of dt = t_k+1 - t_k; the decay factors then differ by < 1e-9 dt / tau).
  if (!(std::abs(dt - decay_dt_) <= 1e-9 * decay_dt_)) {
    decay_dt_ = dt;
    decay_a_ = cfg_.accel_bias.model == BiasModel::kGaussMarkov ? std::exp(-dt / cfg_.accel_bias.tau)
                                                                : 1.0;
    decay_g_ = cfg_.gyro_bias.model == BiasModel::kGaussMarkov ? std::exp(-dt / cfg_.gyro_bias.tau)
                                                               : 1.0;
  }
  if (cfg_.accel_bias.model == BiasModel::kGaussMarkov) biases_.b_a *= decay_a_;
  if (cfg_.gyro_bias.model == BiasModel::kGaussMarkov) biases_.b_g *= decay_g_;
  if constexpr (kHasClock) clock_.bias += clock_.drift * dt;

  const Eigen::Matrix3d C_mid = 0.5 * (C_prev + nav_.C_b_e);
  if (acc_steps_ == 0 && cfg_.covariance_interval_steps == 1) {
    // P at the IMU rate: the step's own means, no accumulators.
    LinearizationPoint lp;
    lp.r_eb_e = nav_.r_eb_e;
    lp.C_b_e = C_mid;
    lp.f_ib_e = C_mid * (corrected.dv_ib_b * (1.0 / dt));
    lp.gravity_gradient = gravity_gradient_.at(*earth_, nav_.r_eb_e);
    propagate_covariance<Nx>(cfg_, *earth_, lp, dt, P_);
    P_time_ = nav_.t;
    check_health(false);
    return;
  }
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
  const double inv_T = 1.0 / acc_T_;  // one division instead of twelve
  lp.C_b_e = acc_C_dt_ * inv_T;
  lp.f_ib_e = acc_C_dv_ * inv_T;
  lp.gravity_gradient = gravity_gradient_.at(*earth_, nav_.r_eb_e);
  // Block-structured Phi P Phi^T + Q_d (process_model.hpp); same result as
  // discretize(error_dynamics(), Qc, T) to rounding, exactly symmetric, ~10x fewer operations.
  propagate_covariance<Nx>(cfg_, *earth_, lp, acc_T_, P_);
  P_time_ = nav_.t;
  acc_steps_ = 0;
  acc_T_ = 0.0;
  acc_C_dv_.setZero();
  acc_C_dt_.setZero();
  check_health(false);
}

template <int Nx>
bool ErrorStateCore<Nx>::begin_update(std::uint32_t observed) {
  if (!health_.ok()) return false;
  if ((observed & ~kAllStates) != 0u) {
    throw std::invalid_argument("begin_update: observed-state mask has bits beyond the state");
  }
  flush_covariance();
  for (double& x : dx_) x = 0.0;
  if (!health_.ok()) return false;
  n_obs_ = n_unobs_ = n_deferred_ = 0;
  for (int j = 0; j < Nx; ++j) {
    if ((observed >> j) & 1u) {
      slot_[j] = n_obs_;
      obs_[n_obs_++] = j;
    } else {
      slot_[j] = -1;
      unobs_[n_unobs_++] = j;
    }
  }
  // W row o = column O[o] of P, zero-padded to kS (the padding stays zero through the updates).
  for (int o = 0; o < n_obs_; ++o) {
    const double* __restrict src = P_.data() + obs_[o] * Nx;
    double* __restrict dst = W_ + o * kS;
    for (int i = 0; i < Nx; ++i) dst[i] = src[i];
    for (int i = Nx; i < kS; ++i) dst[i] = 0.0;
  }
  in_update_ = true;
  return true;
}

template <int Nx>
ScalarInnovation ErrorStateCore<Nx>::process_scalar(const Row& H, double z, double R) {
  if (!in_update_) throw std::logic_error("process_scalar outside begin_update/finish_update");
  ScalarInnovation out;
  if (!health_.ok()) {
    out.normalized = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // TC rows have 4 (pseudorange) or 7 (rate) non-zeros out of 17: gather them once, so P H^T,
  // H P H^T and H dx cost O(nnz Nx) instead of O(Nx^2).
  int nz[Nx];
  int m = 0;
  for (int j = 0; j < Nx; ++j) {
    if (H(j) != 0.0) {
      if (slot_[j] < 0) {
        throw std::invalid_argument("process_scalar: H has a non-zero in state " +
                                    std::to_string(j) + ", outside the mask of begin_update()");
      }
      nz[m++] = j;
    }
  }
  // p = P H^T from the observed columns (W rows), whole padded vectors.
  alignas(64) double p[kS];
  {
    V8 acc[packets(kS)];
    for (V8& a : acc) a = zero8();
    for (int t = 0; t < m; ++t) {
      const double* Wt = W_ + slot_[nz[t]] * kS;
      const double ht = H(nz[t]);
      for (int q = 0; q < packets(kS); ++q) acc[q] = fma8(ht, load8(Wt + kLanes * q), acc[q]);
    }
    for (int q = 0; q < packets(kS); ++q) store8(p + kLanes * q, acc[q]);
  }
  double Hdx = 0.0;
  double HPHt = 0.0;
  for (int t = 0; t < m; ++t) {
    Hdx += H(nz[t]) * dx_[nz[t]];
    HPHt += H(nz[t]) * p[nz[t]];
  }
  const double S = HPHt + R;
  const double nu = z - Hdx;
  out.innovation = nu;
  out.variance = S;
  if (!(S > 0.0) || !std::isfinite(S) || !std::isfinite(nu)) {
    set_failure(std::isfinite(S) && std::isfinite(nu) ? FilterStatus::kNotPositiveDefinite
                                                      : FilterStatus::kNonFinite,
                "innovation variance not positive / not finite");
    out.normalized = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const double sqrt_S = std::sqrt(S);
  out.normalized = nu / sqrt_S;
  out.accepted = (nu * nu <= gate_threshold_ * S);
  if (!out.accepted) return out;

  if (n_deferred_ == kMaxDeferred) apply_deferred();
  const double inv_S = 1.0 / S;
  alignas(64) double k[kS];
  for (int q = 0; q < packets(kS); ++q) store8(k + kLanes * q, mul8(inv_S, load8(p + kLanes * q)));
  for (int q = 0; q < packets(kS); ++q) {
    store8(dx_ + kLanes * q, fma8(nu, load8(k + kLanes * q), load8(dx_ + kLanes * q)));
  }
  // Joseph form (I - K H) P (I - K H)^T + K R K^T expanded with p = P H^T, S = H p + R:
  //   = P - K p^T - p K^T + S K K^T = P + K (S K - p)^T - p K^T,
  // algebraically the Joseph form for any gain K (so insensitive to rounding in K to first
  // order), applied to the observed columns. Off the chain of dependent updates: the P(U, U)
  // term, which for the optimal gain is -p_U p_U^T / S, kept as g = p / sqrt(S) (its product
  // g_i g_j is symmetric in i, j, so the deferred block comes out exactly symmetric).
  for (int o = 0; o < n_obs_; ++o) {
    const int j = obs_[o];
    const double wj = S * k[j] - p[j], kj = k[j];
    double* c = W_ + o * kS;
    // c += wj k - kj p, rounded as wj k + (-kj p) then the sum.
    for (int q = 0; q < packets(kS); ++q) {
      const V8 d = fma8(wj, load8(k + kLanes * q), mul8(-kj, load8(p + kLanes * q)));
      store8(c + kLanes * q, add8(load8(c + kLanes * q), d));
    }
  }
  if (n_unobs_ > 0) {
    const double inv_sqrt_S = 1.0 / sqrt_S;
    double* g = G_ + n_deferred_ * kS;
    for (int q = 0; q < packets(kS); ++q) {
      store8(g + kLanes * q, mul8(inv_sqrt_S, load8(p + kLanes * q)));
    }
    ++n_deferred_;
  }
  return out;
}

template <int Nx>
void ErrorStateCore<Nx>::apply_deferred() {
  // P(U, U) -= sum_s g_s,U g_s,U^T: for each column u, one accumulation over the scalars with
  // full-width vectors over all rows (only the rows in U are kept).
  for (int b = 0; b < n_unobs_; ++b) {
    const int j = unobs_[b];
    alignas(64) double acc[kS];
    V8 sum[packets(kS)];
    for (V8& a : sum) a = zero8();
    for (int s = 0; s < n_deferred_; ++s) {
      const double* g = G_ + s * kS;
      const double gj = g[j];
      for (int q = 0; q < packets(kS); ++q) sum[q] = fma8(gj, load8(g + kLanes * q), sum[q]);
    }
    for (int q = 0; q < packets(kS); ++q) store8(acc + kLanes * q, sum[q]);
    double* __restrict c = P_.data() + j * Nx;
    for (int a = 0; a < n_unobs_; ++a) c[unobs_[a]] -= acc[unobs_[a]];
  }
  n_deferred_ = 0;
}

template <int Nx>
void ErrorStateCore<Nx>::finish_update() {
  if (!in_update_) return;  // no epoch open (e.g. begin_update() returned false)
  in_update_ = false;
  if (!health_.ok()) return;
  apply_deferred();
  // Write the observed columns back, exactly symmetric: P(i, o) = P(o, i) = W(o, i) for i in U,
  // the mean of the two Joseph-updated copies inside O x O.
  double* __restrict Pd = P_.data();
  for (int a = 0; a < n_obs_; ++a) {
    const int o = obs_[a];
    const double* __restrict w = W_ + a * kS;
    for (int b = 0; b < n_unobs_; ++b) {
      const int u = unobs_[b];
      Pd[o * Nx + u] = Pd[u * Nx + o] = w[u];
    }
    for (int b = a; b < n_obs_; ++b) {
      const int q = obs_[b];
      Pd[o * Nx + q] = Pd[q * Nx + o] = 0.5 * (w[q] + W_[b * kS + o]);
    }
  }
  const Eigen::Map<const Vec> dx(dx_);
  nav_.r_eb_e -= dx.template segment<3>(kPos);
  nav_.v_eb_e -= dx.template segment<3>(kVel);
  nav_.C_b_e = orthonormalize(exp_so3(dx.template segment<3>(kAtt)) * nav_.C_b_e);
  biases_.b_a -= dx.template segment<3>(kBa);
  biases_.b_g -= dx.template segment<3>(kBg);
  if constexpr (kHasClock) {
    clock_.bias -= dx(state::kClkBias);
    clock_.drift -= dx(state::kClkDrift);
  }
  for (double& x : dx_) x = 0.0;
  check_health(true);
}

namespace {

// Positive definiteness by a right-looking LDL^T elimination on a copy (no square roots).
// Columns are padded to a multiple of 8 doubles and every column update runs over the whole
// padded column: the rows above the diagonal then hold garbage that is never read, but each
// update is a fixed number of full-width vector operations instead of a loop with a variable
// trip count (measured ~3x faster than the triangular loops for N = 17). Same criterion as
// Eigen::LLT: fails on a pivot <= 0 or NaN.
// One elimination step at pivot k: rows <= k are never read again, so the column updates start
// at the packet holding row k + 1 (Q0, a constant per block of eight pivots).
template <int N, int kS, int Q0>
inline bool ldlt_pivots(double* A, int k_begin, int k_end) {
  constexpr int kP = packets(kS);
  for (int k = k_begin; k < k_end; ++k) {
    const double* ck = A + k * kS;
    const double d = ck[k];
    if (!(d > 0.0)) return false;
    const double inv = 1.0 / d;
    for (int j = k + 1; j < N; ++j) {
      double* cj = A + j * kS;
      const double f = ck[j] * inv;
      for (int q = Q0; q < kP; ++q) {
        store8(cj + kLanes * q, fma8(-f, load8(ck + kLanes * q), load8(cj + kLanes * q)));
      }
    }
  }
  return true;
}

template <int N>
bool positive_definite(const Eigen::Matrix<double, N, N>& P) {
  constexpr int kS = (N + 7) / 8 * 8;  // padded column length
  static_assert(kS <= 24, "pivot blocks below cover up to 24 states");
  alignas(64) double A[N * kS];
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) A[j * kS + i] = P.data()[j * N + i];
    for (int i = N; i < kS; ++i) A[j * kS + i] = 0.0;
  }
  // Pivots 0..6 update rows from 1 (packet 0), 7..14 from 8 (packet 1), 15.. from 16 (packet 2).
  if (!ldlt_pivots<N, kS, 0>(A, 0, std::min(N, 7))) return false;
  if constexpr (kS >= 16) {
    if (!ldlt_pivots<N, kS, 1>(A, 7, std::min(N, 15))) return false;
  }
  if constexpr (kS >= 24) {
    if (!ldlt_pivots<N, kS, 2>(A, 15, N)) return false;
  }
  if constexpr (kS < 24) {
    // kS = 16: pivots 15.. (if any) are covered by the packet-1 block above.
    if (N > 15 && !ldlt_pivots<N, kS, 1>(A, 15, N)) return false;
  }
  return true;
}

}  // namespace

template <int Nx>
void ErrorStateCore<Nx>::check_health(bool factorize) {
  if (!health_.ok()) return;
  // The diagonal is summed (a NaN or Inf makes the sum non-finite). After a propagation step
  // that is all: a non-finite off-diagonal entry reaches the diagonal within a few steps through
  // Phi P Phi^T. After an update P is also factorised, and with a finite diagonal the LDL^T
  // fails on any NaN or Inf in the (exactly symmetric) P: every lower-triangle entry (i, k)
  // enters pivot i through the multiplier of column i at step k. Only then is the whole P
  // scanned, to report which of the two it was.
  // The nominal state goes into the same sum: ~40 numbers below 1e8, so only a NaN or Inf makes
  // it non-finite.
  const double sum = P_.diagonal().sum() + nav_.r_eb_e.sum() + nav_.v_eb_e.sum() +
                     nav_.C_b_e.sum() + biases_.b_a.sum() + biases_.b_g.sum() + clock_.bias +
                     clock_.drift;
  if (!std::isfinite(sum)) {
    set_failure(FilterStatus::kNonFinite, "non-finite state or covariance");
    return;
  }
  if (factorize && !positive_definite<Nx>(P_)) {
    if (!P_.allFinite()) {
      set_failure(FilterStatus::kNonFinite, "non-finite state or covariance");
    } else {
      set_failure(FilterStatus::kNotPositiveDefinite, "P not positive definite (LDL^T pivot <= 0)");
    }
    return;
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
