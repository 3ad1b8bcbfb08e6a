#include "navmc/filter/augmented_tc_ekf.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/filter/error_state_core.hpp"
#include "navmc/filter/tc_measurement_model.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"
#include "navmc/ins/strapdown.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace navmc::filter {

namespace {

// Mean-dynamics decay of a block's estimate over dt: exp(-dt / tau) for GM, 1 otherwise.
double decay(const BiasProcess& p, double dt) {
  return p.model == BiasModel::kGaussMarkov ? std::exp(-dt / p.tau) : 1.0;
}

// (I + diag(s) + M)^-1 (meas - b dt) of one triad. Without misalignment states the matrix is
// diagonal and the inverse an exact per-axis division (kept so those layouts do not change).
Eigen::Vector3d correct_increment(const Eigen::Vector3d& meas, const Eigen::Vector3d& bias_dt,
                                  const Eigen::Vector3d& s, const Eigen::Matrix3d& m, bool misaligned) {
  if (!misaligned) return (meas - bias_dt).cwiseQuotient(Eigen::Vector3d::Ones() + s);
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity() + m;
  A.diagonal() += s;
  return A.inverse() * (meas - bias_dt);
}

// acc.col(k) += C e_x u_y for the misalignment elements (x, y) (augmented_model.hpp).
void accumulate_misalignment(const Eigen::Matrix3d& C, const Eigen::Vector3d& u, Eigen::Matrix<double, 3, 6>& acc) {
  for (int k = 0; k < 6; ++k) acc.col(k) += C.col(kMisalignmentElements[k][0]) * u(kMisalignmentElements[k][1]);
}

// m(x, y) -= dm_k over a block's six states.
void feed_back_misalignment(const AugVec& dx, int offset, Eigen::Matrix3d& m) {
  for (int k = 0; k < 6; ++k) m(kMisalignmentElements[k][0], kMisalignmentElements[k][1]) -= dx(offset + k);
}

}  // namespace

state::Layout AugmentedTcEkf::layout_of(const FilterConfig& cfg) {
  return state::Layout::tightly_coupled_augmented(cfg.accel_scale_factor.estimated,
                                                   cfg.gyro_scale_factor.estimated,
                                                   cfg.accel_misalignment.estimated,
                                                   cfg.gyro_misalignment.estimated);
}

AugMat AugmentedTcEkf::initial_covariance(const FilterConfig& cfg) {
  const AugmentedOffsets off = AugmentedOffsets::of(cfg);
  AugMat P0 = AugMat::Zero(off.n, off.n);
  P0.topLeftCorner<state::kNx, state::kNx>() = cfg.initial_covariance();
  const double sa = cfg.accel_scale_factor.initial_sigma, sg = cfg.gyro_scale_factor.initial_sigma;
  if (off.accel_sf >= 0) P0.block<3, 3>(off.accel_sf, off.accel_sf).diagonal().setConstant(sa * sa);
  if (off.gyro_sf >= 0) P0.block<3, 3>(off.gyro_sf, off.gyro_sf).diagonal().setConstant(sg * sg);
  const double ma = cfg.accel_misalignment.initial_sigma, mg = cfg.gyro_misalignment.initial_sigma;
  if (off.accel_misalignment >= 0)
    P0.block<6, 6>(off.accel_misalignment, off.accel_misalignment).diagonal().setConstant(ma * ma);
  if (off.gyro_misalignment >= 0)
    P0.block<6, 6>(off.gyro_misalignment, off.gyro_misalignment).diagonal().setConstant(mg * mg);
  return P0;
}

AugmentedTcEkf::AugmentedTcEkf(const FilterConfig& cfg, const EarthModel& earth,
                               const NavState& nav0, const InertialBiases& biases0,
                               const ClockState& clock0, const ImuScaleFactors& sf0,
                               const AugMat& P0)
    : cfg_(cfg), earth_(&earth), layout_(layout_of(cfg)), nav_(nav0), biases_(biases0),
      clock_(clock0), sf_(sf0), P_(P0), P_time_(nav0.t) {
  if (auto msg = cfg_.validate()) throw std::invalid_argument("FilterConfig: " + *msg);
  off_ = AugmentedOffsets::of(cfg_);
  n_ = off_.n;
  i_sa_ = off_.accel_sf;
  i_sg_ = off_.gyro_sf;
  i_ma_ = off_.accel_misalignment;
  i_mg_ = off_.gyro_misalignment;
  if (sf_.m_a.diagonal().cwiseAbs().maxCoeff() != 0.0 || sf_.m_g.diagonal().cwiseAbs().maxCoeff() != 0.0) {
    throw std::invalid_argument("AugmentedTcEkf: misalignment estimates must have a zero diagonal (rad)");
  }
  if (n_ != layout_.size() || n_ > kMaxAugmentedStates) {
    throw std::logic_error("AugmentedTcEkf: layout and offsets disagree");
  }
  if (P0.rows() != n_ || P0.cols() != n_) {
    throw std::invalid_argument("AugmentedTcEkf: P0 must be " + std::to_string(n_) + " x " +
                                std::to_string(n_) + " for this configuration's states");
  }
  if (!P0.allFinite() || !P0.isApprox(P0.transpose(), 1e-12) ||
      P0.llt().info() != Eigen::Success) {
    throw std::invalid_argument("P0 must be finite, symmetric and positive definite");
  }
  gate_threshold_ = chi_square_gate_threshold(cfg_.gate_probability);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  dx_ = AugVec::Zero(n_);
  setup_range_block();
}

void AugmentedTcEkf::propagate(const ImuIncrement& measured) {
  if (!(measured.dt > 0.0) || !std::isfinite(measured.dt)) {
    throw std::invalid_argument("ImuIncrement.dt must be finite and > 0 (s)");
  }
  if (!health_.ok()) return;
  const double dt = measured.dt;
  // (I + S_hat + M_hat)^-1 (meas - b_hat dt).
  ImuIncrement corrected = measured;
  corrected.dv_ib_b = correct_increment(measured.dv_ib_b, biases_.b_a * dt, sf_.s_a, sf_.m_a, i_ma_ >= 0);
  corrected.dtheta_ib_b =
      correct_increment(measured.dtheta_ib_b, biases_.b_g * dt, sf_.s_g, sf_.m_g, i_mg_ >= 0);

  const Eigen::Matrix3d C_prev = nav_.C_b_e;
  nav_ = strapdown_update(*earth_, nav_, corrected);

  // Estimates follow each block's mean dynamics, so the errors obey d(dx)/dt = F dx + w.
  biases_.b_a *= decay(cfg_.accel_bias, dt);
  biases_.b_g *= decay(cfg_.gyro_bias, dt);
  if (i_sa_ >= 0) sf_.s_a *= decay(cfg_.accel_scale_factor.process, dt);
  if (i_sg_ >= 0) sf_.s_g *= decay(cfg_.gyro_scale_factor.process, dt);
  if (i_ma_ >= 0) sf_.m_a *= decay(cfg_.accel_misalignment.process, dt);
  if (i_mg_ >= 0) sf_.m_g *= decay(cfg_.gyro_misalignment.process, dt);
  clock_.bias += clock_.drift * dt;

  const Eigen::Matrix3d C_mid = 0.5 * (C_prev + nav_.C_b_e);
  acc_C_dv_ += C_mid * corrected.dv_ib_b;
  acc_C_dt_ += C_mid * dt;
  acc_C_diag_dv_ += C_mid * corrected.dv_ib_b.asDiagonal();
  acc_C_diag_dtheta_ += C_mid * corrected.dtheta_ib_b.asDiagonal();
  if (i_ma_ >= 0) accumulate_misalignment(C_mid, corrected.dv_ib_b, acc_C_M_dv_);
  if (i_mg_ >= 0) accumulate_misalignment(C_mid, corrected.dtheta_ib_b, acc_C_M_dtheta_);
  acc_T_ += dt;
  ++acc_steps_;
  if (acc_steps_ >= cfg_.covariance_interval_steps) flush_covariance();
}

void AugmentedTcEkf::flush_covariance() {
  if (acc_steps_ == 0 || !health_.ok()) return;
  const double inv_T = 1.0 / acc_T_;
  AugmentedLinearization lin;
  lin.base.r_eb_e = nav_.r_eb_e;
  lin.base.C_b_e = acc_C_dt_ * inv_T;
  lin.base.f_ib_e = acc_C_dv_ * inv_T;
  lin.base.gravity_gradient = gravity_gradient_.at(*earth_, nav_.r_eb_e);
  lin.C_diag_f = acc_C_diag_dv_ * inv_T;
  lin.C_diag_omega = acc_C_diag_dtheta_ * inv_T;
  lin.C_M_f = acc_C_M_dv_ * inv_T;
  lin.C_M_omega = acc_C_M_dtheta_ * inv_T;
  const AugMat F = augmented_error_dynamics(cfg_, *earth_, off_, lin);
  const AugMat Qc = augmented_process_noise(cfg_, off_);
  AugMat Phi, Qd;
  discretize_augmented(F, Qc, acc_T_, Phi, Qd);
  propagate_range_block(Phi, acc_T_);
  AugMat PPhiT(n_, n_);
  PPhiT.noalias() = P_ * Phi.transpose();
  P_.noalias() = Phi * PPhiT;
  P_ += Qd;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  P_time_ = nav_.t;
  acc_steps_ = 0;
  acc_T_ = 0.0;
  acc_C_dv_.setZero();
  acc_C_dt_.setZero();
  acc_C_diag_dv_.setZero();
  acc_C_diag_dtheta_.setZero();
  acc_C_M_dv_.setZero();
  acc_C_M_dtheta_.setZero();
  check_health(false);
}

ScalarInnovation AugmentedTcEkf::process_scalar(const AugRow& H, double z, double R, int slot,
                                                const double* h_r) {
  ScalarInnovation out;
  if (!health_.ok()) {
    out.normalized = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // Joint row [H, h_r]: h_r has one entry per modelled source, in the columns of `slot` (none
  // for slot < 0); the whole range block is updated either way (it is correlated with the core).
  const int m = n_range();
  AugVec p(n_);
  p.noalias() = P_ * H.transpose();
  RangeVec p_r(m);
  double S = R, Hdx = H.dot(dx_);
  if (m > 0) {
    p_r.noalias() = P_cr_.topLeftCorner(n_, m).transpose() * H.transpose();
    for (int e = 0; e < (slot >= 0 ? n_src_ : 0); ++e) {
      const int c = range_column(slot, e);
      p.noalias() += h_r[e] * P_cr_.col(c).head(n_);
      p_r.noalias() += h_r[e] * P_rr_.col(c).head(m);
      Hdx += h_r[e] * dx_r_(c);
    }
    for (int e = 0; e < (slot >= 0 ? n_src_ : 0); ++e) S += h_r[e] * p_r(range_column(slot, e));
  }
  S += H.dot(p);
  const double nu = z - Hdx;
  out.innovation = nu;
  out.variance = S;
  if (!(S > 0.0) || !std::isfinite(S) || !std::isfinite(nu)) {
    health_.status = std::isfinite(S) && std::isfinite(nu) ? FilterStatus::kNotPositiveDefinite
                                                           : FilterStatus::kNonFinite;
    health_.reason = "innovation variance not positive / not finite";
    out.normalized = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.normalized = nu / std::sqrt(S);
  out.accepted = (nu * nu <= gate_threshold_ * S);
  if (!out.accepted) return out;
  const AugVec k = p / S;
  dx_ += nu * k;
  // Joseph form for the gain k, expanded with p = P H^T and S = H p + R (as the fast core):
  // P + k (S k - p)^T - p k^T, block by block.
  const AugVec w = S * k - p;
  P_.noalias() += k * w.transpose();
  P_.noalias() -= p * k.transpose();
  if (m > 0) {
    const RangeVec k_r = p_r / S;
    const RangeVec w_r = S * k_r - p_r;
    dx_r_.head(m) += nu * k_r;
    P_cr_.topLeftCorner(n_, m).noalias() += k * w_r.transpose();
    P_cr_.topLeftCorner(n_, m).noalias() -= p * k_r.transpose();
    P_rr_.topLeftCorner(m, m).noalias() += k_r * w_r.transpose();
    P_rr_.topLeftCorner(m, m).noalias() -= p_r * k_r.transpose();
  }
  return out;
}

void AugmentedTcEkf::feed_back() {
  nav_.r_eb_e -= dx_.segment<3>(state::kPos);
  nav_.v_eb_e -= dx_.segment<3>(state::kVel);
  nav_.C_b_e = orthonormalize(exp_so3(dx_.segment<3>(state::kAtt)) * nav_.C_b_e);
  biases_.b_a -= dx_.segment<3>(state::kBa);
  biases_.b_g -= dx_.segment<3>(state::kBg);
  clock_.bias -= dx_(state::kClkBias);
  clock_.drift -= dx_(state::kClkDrift);
  if (i_sa_ >= 0) sf_.s_a -= dx_.segment<3>(i_sa_);
  if (i_sg_ >= 0) sf_.s_g -= dx_.segment<3>(i_sg_);
  if (i_ma_ >= 0) feed_back_misalignment(dx_, i_ma_, sf_.m_a);
  if (i_mg_ >= 0) feed_back_misalignment(dx_, i_mg_, sf_.m_g);
  dx_.setZero();
  const int m = n_range();
  if (m > 0) {
    r_hat_.head(m) -= dx_r_.head(m);
    dx_r_.head(m).setZero();
    P_rr_.topLeftCorner(m, m) = 0.5 * (P_rr_.topLeftCorner(m, m) + P_rr_.topLeftCorner(m, m).transpose()).eval();
  }
}

UpdateResult AugmentedTcEkf::update(const GnssEpoch& epoch) {
  UpdateResult res;
  res.n_satellites = static_cast<int>(epoch.sats.size());
  flush_covariance();
  if (epoch.sats.empty() || !health_.ok()) {
    res.health = health_;
    return res;
  }
  const bool use_rate = cfg_.use_pseudorange_rate;
  // Validate the whole epoch first, so a bad observation never leaves the filter half-updated.
  for (const SatelliteObservation& sat : epoch.sats) {
    const MeasurementSigmas s = measurement_sigmas(cfg_, sat);
    if (!(s.pseudorange > 0.0) || !std::isfinite(s.pseudorange) ||
        (use_rate && (!(s.pseudorange_rate > 0.0) || !std::isfinite(s.pseudorange_rate)))) {
      throw std::invalid_argument(cfg_.measurement_sigma == MeasurementSigma::kTracking
                                      ? "SatelliteObservation sigma_pseudorange_tracking(_rate) must be > 0"
                                      : "SatelliteObservation sigma_pseudorange(_rate) must be > 0");
    }
  }
  res.scalars.reserve(epoch.sats.size() * (use_rate ? 2 : 1));
  if (n_src_ > 0) admit_satellites(epoch);
  dx_.setZero();
  const NavState nav_prior = nav_;
  const ClockState clock_prior = clock_;
  constexpr std::size_t kBlock = kPredictionBlock;
  SatellitePrediction pred[kBlock];
  AugRow H = AugRow::Zero(n_);
  for (std::size_t first = 0; first < epoch.sats.size(); first += kBlock) {
    const std::size_t n = std::min(kBlock, epoch.sats.size() - first);
    predict_satellites(epoch.sats.data() + first, static_cast<int>(n), nav_prior, clock_prior, pred);
    for (std::size_t i = 0; i < n; ++i) {
      const SatelliteObservation& sat = epoch.sats[first + i];
      const SatellitePrediction& p = pred[i];
      const MeasurementSigmas s = measurement_sigmas(cfg_, sat);
      // The scale factors do not enter the GNSS measurements (H columns zero); the satellite's
      // range errors enter its pseudorange (not its rate).
      const int slot = n_src_ > 0 ? slot_of(sat.prn) : -1;
      double h_r[kGpsErrorSourceCount] = {};
      const double range_err = slot >= 0 ? range_prediction(slot, sat.elevation, h_r) : 0.0;
      H.head<state::kNx>() = p.H_pseudorange;
      res.add(process_scalar(H, p.pseudorange + range_err - sat.pseudorange,
                                 s.pseudorange * s.pseudorange * cfg_.pseudorange_variance_scale, slot, h_r),
             sat.prn, MeasurementKind::kPseudorange);
      if (use_rate) {
        H.head<state::kNx>() = p.H_pseudorange_rate;
        res.add(
               process_scalar(H, p.pseudorange_rate - sat.pseudorange_rate,
                              s.pseudorange_rate * s.pseudorange_rate *
                                  cfg_.pseudorange_rate_variance_scale, -1, nullptr),
               sat.prn, MeasurementKind::kPseudorangeRate);
      }
    }
  }
  if (health_.ok()) {
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    feed_back();
    check_health(true);
  }
  res.performed = true;
  res.health = health_;
  return res;
}

void AugmentedTcEkf::check_health(bool factorize) {
  if (!health_.ok()) return;
  const double sum = P_.diagonal().sum() + nav_.r_eb_e.sum() + nav_.v_eb_e.sum() +
                     nav_.C_b_e.sum() + biases_.b_a.sum() + biases_.b_g.sum() + clock_.bias +
                     clock_.drift + sf_.s_a.sum() + sf_.s_g.sum() + sf_.m_a.sum() + sf_.m_g.sum();
  if (!std::isfinite(sum) || (factorize && !P_.allFinite())) {
    health_.status = FilterStatus::kNonFinite;
    health_.reason = "non-finite state or covariance";
    return;
  }
  if (factorize && n_range() > 0) {
    // The joint matrix (allocates; at measurement epochs only).
    const Eigen::MatrixXd J = joint_covariance();
    if (!J.allFinite() || !r_hat_.allFinite()) {
      health_.status = FilterStatus::kNonFinite;
      health_.reason = "non-finite state or covariance";
    } else if (Eigen::LLT<Eigen::MatrixXd>(J).info() != Eigen::Success) {
      health_.status = FilterStatus::kNotPositiveDefinite;
      health_.reason = "covariance not positive definite";
    }
    return;
  }
  if (factorize && Eigen::LLT<AugMat>(P_).info() != Eigen::Success) {
    health_.status = FilterStatus::kNotPositiveDefinite;
    health_.reason = "covariance not positive definite";
  }
}

}  // namespace navmc::filter
