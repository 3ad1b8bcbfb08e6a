// One LinCov pass (lincov.hpp): the augmented second-moment recursion beside the filter's P_f.
#include "navmc/lincov/lincov.hpp"

#include "initial_condition.hpp"
#include "pass.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/filter/augmented_model.hpp"
#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/filter/loosely_coupled_ekf.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/filter/range_error_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/filter/tc_measurement_model.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"
#include "navmc/gnss/lsq_solution.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace navmc::lincov {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::optional<std::string> lincov_unsupported(const Scenario& s) {
  // Every coupling, init mode and fixed initial error of the 15/17-state filters and the
  // augmented filter's scale-factor, misalignment and range-error blocks are modelled.
  if (s.record.every_n_imu_steps > 0)
    return "record.every_n_imu_steps: LinCov records at GPS epochs only (use record.every_n_gps_epochs)";
  return std::nullopt;
}

namespace detail {

void Pass::initialise() {
  const int n0 = nf_ + nu_;
  C_ = MatrixXd::Zero(n0, n0);
  // The augmented filter's P0 is the base P0 plus its blocks' initial sigmas.
  const MatrixXd P0 = nf_ > nbase_ ? MatrixXd(filter::AugmentedTcEkf::initial_covariance(s_.filter))
                                   : MatrixXd(s_.filter.initial_covariance());
  Pf_ = P0.topLeftCorner(nf_, nf_);
  const detail::FixedInitialError fix =
      detail::fixed_initial_error(s_.initial_error, nom_.epochs.front().truth, earth_);
  // Only base states can be fixed (the optional blocks start from their P0 draw).
  const auto fixed = [&](int i) { return i < state::kNx && fix.fixed[static_cast<std::size_t>(i)]; };
  // Initial estimate = truth + error drawn from P0 for position, velocity, attitude and clock;
  // a fixed component replaces its draw (the run draws all of P0, then overwrites).
  const auto block = [&](SourceGroup g, int off, int size) {
    if (!on(g)) return;
    for (int i = off; i < off + size; ++i)
      for (int j = off; j < off + size; ++j)
        if (!fixed(i) && !fixed(j)) C_(i, j) += P0(i, j);
  };
  block(SourceGroup::kInitialPosition, state::kPos, 3);
  block(SourceGroup::kInitialVelocity, state::kVel, 3);
  block(SourceGroup::kInitialAttitude, state::kAtt, 3);
  if (tight_) block(SourceGroup::kInitialClock, state::kClkBias, 2);
  // Bias (and estimated scale-factor) estimates start at 0: eps_b(0) = -b_true(0), unless fixed:
  // then eps_b(0) = fix and the truth bias enters eps_b only through its later dynamics (the u
  // states). Random parts per group, then the deterministic means as one outer product (they
  // have cross moments).
  m_ = VectorXd::Zero(n0);
  if (on(SourceGroup::kInitialFixed))
    for (int i = 0; i < nbase_; ++i)
      if (fixed(i)) m_(i) = fix.value(i);
  int slot = nf_;
  for (const UComponent& u : truth_.imu) {
    const bool in_eps = u.estimated && !fixed(u.eps_row);
    const bool in_u = this->in_u(u);
    const double var = on_u(u) ? u.c.variance : 0.0;
    const double mean = on(SourceGroup::kDeterministicImu) ? u.c.mean : 0.0;
    if (in_eps) {
      C_(u.eps_row, u.eps_row) += var;
      m_(u.eps_row) -= mean;
    }
    if (in_u) {
      C_(slot, slot) += var;
      if (in_eps) {
        C_(u.eps_row, slot) -= var;
        C_(slot, u.eps_row) -= var;
      }
      m_(slot) = mean;
      ++slot;
    }
  }
  C_ += m_ * m_.transpose();
  if (s_.init == InitMode::kLeastSquares) lsq_initialise();
}

// The run replaces position, velocity and clock by the least-squares fix at t = 0 (after any
// fixed initial error): their error is A e, A = (G^T W G)^-1 G^T W at the truth, e the t = 0
// pseudorange errors (slant GPS error states + tracking noise; the receiver clock cancels in
// the clock column) and rate errors (tracking noise). z -> T z with T = I except those rows.
void Pass::lsq_initialise() {
  const NominalEpoch& ep0 = nom_.epochs.front();
  std::vector<SatelliteObservation> obs;
  for (const NominalSatellite& sat : ep0.sats) obs.push_back(sat.obs);
  Eigen::Matrix<double, 4, Eigen::Dynamic> Ap, Av;
  if (!lsq_gain(obs, ep0.truth.r_eb_e, false, Ap))
    throw ConfigError("scenario '" + s_.name + "': filter.init = \"lsq\": no least-squares fix at t = 0 (" +
                      std::to_string(obs.size()) + " satellites or singular geometry; the Monte Carlo runs fail too)");
  // The run keeps the drawn velocity and drift when the velocity solution fails.
  const bool vel_ok = lsq_gain(obs, ep0.truth.r_eb_e, true, Av);
  add_range_states(ep0);
  add_noise_states(ep0);
  const int base = n() - n_noise_;
  const int m = static_cast<int>(obs.size());
  const bool clock = tight_;
  MatrixXd T = MatrixXd::Identity(n(), n());
  T.middleRows(state::kPos, 3).setZero();
  if (clock) T.row(state::kClkBias).setZero();
  if (vel_ok) {
    T.middleRows(state::kVel, 3).setZero();
    if (clock) T.row(state::kClkDrift).setZero();
  }
  for (int j = 0; j < m; ++j) {
    const NominalSatellite& sat = ep0.sats[static_cast<std::size_t>(j)];
    const auto add = [&](int col, double scale) {
      T.block<3, 1>(state::kPos, col) += scale * Ap.col(j).head<3>();
      if (clock) T(state::kClkBias, col) += scale * Ap(3, j);
    };
    for (std::size_t k = 0; k < r_.size(); ++k)
      if (!r_[k].channel && r_[k].prn == sat.obs.prn)
        add(nf_ + nu_ + static_cast<int>(k), sat.slant[static_cast<std::size_t>(r_[k].source)]);
    add(base + 2 * j, 1.0);
    if (vel_ok) {
      T.block<3, 1>(state::kVel, base + 2 * j + 1) = Av.col(j).head<3>();
      if (clock) T(state::kClkDrift, base + 2 * j + 1) = Av(3, j);
    }
  }
  C_ = T * C_ * T.transpose();
  C_ = 0.5 * (C_ + C_.transpose()).eval();
  m_ = T * m_;
}

// The epoch's white tracking noise as states (pseudorange, rate per satellite, after the range
// states), for measurements that mix it (a least-squares fix) or reuse it (lsq init + t = 0 update).
void Pass::add_noise_states(const NominalEpoch& ep) {
  const int base = n();
  const int m = static_cast<int>(ep.sats.size());
  n_noise_ = 2 * m;
  C_.conservativeResize(base + n_noise_, base + n_noise_);
  C_.rightCols(n_noise_).setZero();
  C_.bottomRows(n_noise_).setZero();
  m_.conservativeResize(base + n_noise_);
  m_.tail(n_noise_).setZero();
  const bool track = on(SourceGroup::kTracking);
  for (int j = 0; j < m; ++j) {
    C_(base + 2 * j, base + 2 * j) = track ? ep.sats[static_cast<std::size_t>(j)].tracking_var_rho : 0.0;
    C_(base + 2 * j + 1, base + 2 * j + 1) = track ? ep.sats[static_cast<std::size_t>(j)].tracking_var_rate : 0.0;
  }
}

void Pass::drop_noise_states() {
  if (n_noise_ == 0) return;
  const int k = n() - n_noise_;
  C_.conservativeResize(k, k);
  m_.conservativeResize(k);
  n_noise_ = 0;
}

// Continuous process noise of [eps; noisy u]: `sub` lists the z indices of that sub-system.
void Pass::continuous_noise(const NominalInterval& iv, MatrixXd& Qc, std::vector<int>& sub) const {
  sub.clear();
  for (int i = 0; i < nf_; ++i) sub.push_back(i);
  std::vector<int> u_pos(static_cast<std::size_t>(nu_), -1);
  for (int j = 0; j < nu_; ++j) {
    const UComponent& u = u_[static_cast<std::size_t>(j)];
    if (u.c.driving_psd > 0.0 && on_u(u)) {
      u_pos[static_cast<std::size_t>(j)] = static_cast<int>(sub.size());
      sub.push_back(nf_ + j);
    }
  }
  const int ns = static_cast<int>(sub.size());
  Qc = MatrixXd::Zero(ns, ns);
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Matrix3d CC = iv.sum_CC_dt[i] / iv.T;
    if (on(SourceGroup::kAccelWhite) && axis_on(i)) Qc.block<3, 3>(state::kVel, state::kVel) += truth_.accel_white_psd(static_cast<int>(i)) * CC;
    if (on(SourceGroup::kGyroWhite) && axis_on(i)) Qc.block<3, 3>(state::kAtt, state::kAtt) += truth_.gyro_white_psd(static_cast<int>(i)) * CC;
  }
  if (tight_ && on(SourceGroup::kReceiverClock)) {
    Qc(state::kClkBias, state::kClkBias) = truth_.clock_sf;
    Qc(state::kClkDrift, state::kClkDrift) = truth_.clock_sg;
  }
  // Bias driving noise w_c enters b_c with +1 and eps_b with -1 (an estimated component only: a
  // matrix term's noise drives its u state, which reaches eps through F_fu).
  for (const UComponent& u : truth_.imu) {
    if (!u.estimated || !(u.c.driving_psd > 0.0) || !on_u(u)) continue;
    Qc(u.eps_row, u.eps_row) += u.c.driving_psd;
  }
  for (int j = 0; j < nu_; ++j) {
    const int p = u_pos[static_cast<std::size_t>(j)];
    if (p < 0) continue;
    const UComponent& u = u_[static_cast<std::size_t>(j)];
    Qc(p, p) += u.c.driving_psd;
    Qc(u.eps_row, p) -= u.c.driving_psd;
    Qc(p, u.eps_row) -= u.c.driving_psd;
  }
}

// P_f over the interval, as the filter propagates it; returns the filter's F of the core states.
MatrixXd Pass::propagate_filter(const NominalInterval& iv) {
  const double T = iv.T;
  // Filter covariance: the filter's own propagation (block-structured for the 15/17 states; the
  // augmented filter's F, Qc and discretisation for its optional blocks).
  MatrixXd F;
  if (nf_ > nbase_ || n_fsrc_ > 0) {
    filter::AugmentedLinearization lin;
    lin.base = iv.lp;
    // Column i of C_b_e diag(f_ib_b) is element (i, i) of sum_C_dv (nominal.hpp) over T.
    for (int i = 0; i < 3; ++i) {
      lin.C_diag_f.col(i) = iv.sum_C_dv.col(4 * i) / T;
      lin.C_diag_omega.col(i) = iv.sum_C_dtheta.col(4 * i) / T;
    }
    // Misalignment column k, element (x, y): C e_x f_y is column 3 x + y of the same sums.
    for (int k = 0; k < 6; ++k) {
      const int c = 3 * filter::kMisalignmentElements[k][0] + filter::kMisalignmentElements[k][1];
      lin.C_M_f.col(k) = iv.sum_C_dv.col(c) / T;
      lin.C_M_omega.col(k) = iv.sum_C_dtheta.col(c) / T;
    }
    const filter::AugMat Fa = filter::augmented_error_dynamics(s_.filter, earth_, truth_.offsets, lin);
    filter::AugMat Phi, Qd;
    filter::discretize_augmented(Fa, filter::augmented_process_noise(s_.filter, truth_.offsets), T, Phi, Qd);
    const MatrixXd Pcc = Phi * Pf_.topLeftCorner(nf_, nf_) * Phi.transpose() + Qd;
    Pf_.topLeftCorner(nf_, nf_) = 0.5 * (Pcc + Pcc.transpose());
    // The filter's channels (augmented_tc_ekf.hpp): P_cr' = Phi P_cr diag(phi), P_rr' = (phi phi^T) o P_rr + Q_r.
    const int m = static_cast<int>(ch_z_.size());
    if (m > 0) {
      VectorXd phi(m), q(m);
      for (int j = 0; j < m; ++j) {
        const RangeSlot& r = r_[static_cast<std::size_t>(ch_z_[static_cast<std::size_t>(j)] - nf_ - nu_)];
        const filter::RangeErrorSourceModel& fs = fsrc_[static_cast<std::size_t>(r.source)];
        phi(j) = fs.phi(T);
        q(j) = fs.q(phi(j));
      }
      const MatrixXd Pcr = Phi * Pf_.topRightCorner(nf_, m) * phi.asDiagonal();
      Pf_.topRightCorner(nf_, m) = Pcr;
      Pf_.bottomLeftCorner(m, nf_) = Pcr.transpose();
      Pf_.bottomRightCorner(m, m) = phi.asDiagonal() * Pf_.bottomRightCorner(m, m) * phi.asDiagonal();
      Pf_.bottomRightCorner(m, m).diagonal() += q;
    }
    F = Fa;
  } else if (tight_) {
    state::StateCov P = Pf_;
    filter::propagate_covariance<state::kNx>(s_.filter, earth_, iv.lp, T, P);
    Pf_ = P;
    F = filter::error_dynamics(s_.filter, earth_, iv.lp);
  } else {
    Eigen::Matrix<double, state::kNxInertial, state::kNxInertial> P = Pf_;
    filter::propagate_covariance<state::kNxInertial>(s_.filter, earth_, iv.lp, T, P);
    Pf_ = P;
    F = filter::error_dynamics(s_.filter, earth_, iv.lp).topLeftCorner(nf_, nf_);
  }
  return F;
}

void Pass::propagate(const NominalInterval& iv) {
  const double T = iv.T;
  if (!(T > 0.0)) return;
  const MatrixXd F = propagate_filter(iv);
  propagate_channels(T);
  const MatrixXd FT = F * T;
  const MatrixXd Phi_f = MatrixXd::Identity(nf_, nf_) + FT + 0.5 * FT * FT;
  // F_fu and the u dynamics.
  MatrixXd F_fu = MatrixXd::Zero(nf_, nu_);
  VectorXd beta(nu_), d(n() - nf_);
  for (int j = 0; j < nu_; ++j) {
    const UComponent& u = u_[static_cast<std::size_t>(j)];
    beta(j) = u.c.beta;
    d(j) = std::exp(-u.c.beta * T);
    if (u.estimated) {
      F_fu(u.eps_row, j) = u.coupling;
      continue;
    }
    switch (u.c.kind) {
      case ImuComponentKind::kGSensitivity:
        F_fu.block<3, 1>(state::kAtt, j) = -iv.sum_C_dv.col(3 * u.c.row + u.c.col) / T;
        break;
      default: {
        const auto& S = u.c.triad == ImuTriad::kAccel ? iv.sum_C_dv : iv.sum_C_dtheta;
        F_fu.block<3, 1>(u.eps_row, j) = u.coupling * S.col(3 * u.c.row + u.c.col) / T;
      }
    }
  }
  for (std::size_t k = 0; k < r_.size(); ++k)
    d(nu_ + static_cast<int>(k)) = r_[k].channel ? fsrc_[static_cast<std::size_t>(r_[k].source)].phi(T)
                                                 : gps_phi_[static_cast<std::size_t>(r_[k].source)];
  const MatrixXd Phi_fu = F_fu * T + 0.5 * T * T * (F * F_fu - F_fu * beta.asDiagonal());

  // Phi C Phi^T on the block structure: eps rows mix, u and r rows scale.
  const int nz = n();
  MatrixXd Re = Phi_f * C_.topRows(nf_);
  if (nu_ > 0) Re.noalias() += Phi_fu * C_.middleRows(nf_, nu_);
  MatrixXd Cee = Re.leftCols(nf_) * Phi_f.transpose();
  if (nu_ > 0) Cee.noalias() += Re.middleCols(nf_, nu_) * Phi_fu.transpose();
  for (int j = nf_; j < nz; ++j) Re.col(j) *= d(j - nf_);
  C_.bottomRightCorner(nz - nf_, nz - nf_) = d.asDiagonal() * C_.bottomRightCorner(nz - nf_, nz - nf_) * d.asDiagonal();
  C_.topRows(nf_) = Re;
  C_.topLeftCorner(nf_, nf_) = 0.5 * (Cee + Cee.transpose());
  C_.bottomLeftCorner(nz - nf_, nf_) = Re.rightCols(nz - nf_).transpose();
  VectorXd me = Phi_f * m_.head(nf_);
  if (nu_ > 0) me.noalias() += Phi_fu * m_.segment(nf_, nu_);
  m_.tail(nz - nf_) = d.asDiagonal() * m_.tail(nz - nf_);
  m_.head(nf_) = me;

  // Q_d on [eps; noisy u] (third-order Taylor of the Van Loan integral, process_model.hpp).
  MatrixXd Qc;
  std::vector<int> sub;
  continuous_noise(iv, Qc, sub);
  const int ns = static_cast<int>(sub.size());
  MatrixXd Fs = MatrixXd::Zero(ns, ns);
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) {
      const int za = sub[static_cast<std::size_t>(a)], zb = sub[static_cast<std::size_t>(b)];
      if (za < nf_ && zb < nf_) Fs(a, b) = F(za, zb);
      else if (za < nf_) Fs(a, b) = F_fu(za, zb - nf_);
      else if (za == zb) Fs(a, b) = -beta(za - nf_);
    }
  const MatrixXd A = Fs * Qc + Qc * Fs.transpose();
  MatrixXd Qd = Qc * T + A * (T * T / 2.0) + (Fs * A + A * Fs.transpose()) * (T * T * T / 6.0);
  Qd = 0.5 * (Qd + Qd.transpose()).eval();
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) C_(sub[static_cast<std::size_t>(a)], sub[static_cast<std::size_t>(b)]) += Qd(a, b);
  for (std::size_t k = 0; k < r_.size(); ++k) {
    const int zk = nf_ + nu_ + static_cast<int>(k);
    if (r_[k].channel) continue;
    const double q = 1.0 - gps_phi_[static_cast<std::size_t>(r_[k].source)] * gps_phi_[static_cast<std::size_t>(r_[k].source)];
    C_(zk, zk) += q;
    // A channel e = r_hat - c x takes -c times the truth's driving noise.
    for (std::size_t j = 0; j < r_.size(); ++j) {
      if (!r_[j].channel || r_[j].c == 0.0 || r_[j].prn != r_[k].prn ||
          fsrc_[static_cast<std::size_t>(r_[j].source)].table_index != static_cast<std::size_t>(r_[k].source))
        continue;
      const int zj = nf_ + nu_ + static_cast<int>(j);
      C_(zj, zj) += r_[j].c * r_[j].c * q;
      C_(zj, zk) -= r_[j].c * q;
      C_(zk, zj) -= r_[j].c * q;
    }
  }
}


void Pass::scalar_update(const VectorXd& h, double R_f, double R_true) {
  // Filter: gain from its own P_f. With the filter's own gain, the Joseph form it uses equals
  // P - K (Ph)^T - (Ph) K^T + (S) K K^T = P - Ph Ph^T / S (algebraically; rank one here).
  const int nch = static_cast<int>(ch_z_.size());
  VectorXd hf(nf_ + nch);
  hf.head(nf_) = h.head(nf_);
  for (int j = 0; j < nch; ++j) hf(nf_ + j) = h(ch_z_[static_cast<std::size_t>(j)]);
  const VectorXd Ph = Pf_ * hf;
  const double S = hf.dot(Ph) + R_f;
  const VectorXd K = Ph / S;
  Pf_.noalias() -= Ph * K.transpose();
  Pf_ = 0.5 * (Pf_ + Pf_.transpose()).eval();
  if (nch > 0) {
    // The filter's gain also reaches its channels: the same rank-one form with K scattered to z.
    VectorXd Kz = VectorXd::Zero(n());
    Kz.head(nf_) = K.head(nf_);
    for (int j = 0; j < nch; ++j) Kz(ch_z_[static_cast<std::size_t>(j)]) = K(nf_ + j);
    const VectorXd g = C_ * h;
    const double s = h.dot(g);
    C_.noalias() -= Kz * g.transpose();
    C_.noalias() -= g * Kz.transpose();
    C_.noalias() += (s + R_true) * Kz * Kz.transpose();
    m_ -= Kz * h.dot(m_);
    return;
  }
  // Truth: C+ = A C A^T + K R_true K^T with A = I - [K; 0] h (rank one, eps rows/columns only).
  const VectorXd g = C_ * h;
  const double s = h.dot(g);
  C_.topRows(nf_).noalias() -= K * g.transpose();
  C_.leftCols(nf_).noalias() -= g * K.transpose();
  C_.topLeftCorner(nf_, nf_).noalias() += (s + R_true) * K * K.transpose();
  // The measurement noise has zero mean: the mean goes through A alone.
  m_.head(nf_) -= K * h.dot(m_);
}

void Pass::update(const NominalEpoch& ep) {
  if (ep.sats.empty()) return;
  if (s_.coupling == Coupling::kTight) tight_update(ep);
  if (s_.coupling == Coupling::kLoose) loose_update(ep);
}

// The loosely coupled filter's update: z = [r_hat - r_fix; v_hat - v_fix] with the fix's errors
// A e (lsq_gain() at the truth: slant GPS error states and tracking noise, the clock cancels),
// whitened by the fix covariance's Cholesky factor as the filter does (whitened_fix_rows()), six
// scalars with R = 1. The fix mixes the epoch's noise into all six, so the noise enters as states
// (their truth covariance, R_true = 0). Fewer than 4 satellites or no solution: no update, as
// in the run.
void Pass::loose_update(const NominalEpoch& ep) {
  if (static_cast<int>(ep.sats.size()) < filter::kMinSatellitesLc) return;
  std::vector<SatelliteObservation> obs;
  for (const NominalSatellite& sat : ep.sats) obs.push_back(sat.obs);
  Eigen::Matrix<double, 4, Eigen::Dynamic> Ap, Av;
  if (!lsq_gain(obs, ep.truth.r_eb_e, false, Ap) || !lsq_gain(obs, ep.truth.r_eb_e, true, Av)) return;
  // The fix covariance the run hands the filter: (G^T W G)^-1 = A W^-1 A^T (reported sigmas).
  const int m = static_cast<int>(obs.size());
  Eigen::VectorXd var_rho(m), var_rate(m);
  for (int j = 0; j < m; ++j) {
    var_rho(j) = obs[static_cast<std::size_t>(j)].sigma_pseudorange * obs[static_cast<std::size_t>(j)].sigma_pseudorange;
    var_rate(j) = obs[static_cast<std::size_t>(j)].sigma_pseudorange_rate * obs[static_cast<std::size_t>(j)].sigma_pseudorange_rate;
  }
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
  R.topLeftCorner<3, 3>() = Ap.topRows<3>() * var_rho.asDiagonal() * Ap.topRows<3>().transpose();
  R.bottomRightCorner<3, 3>() = Av.topRows<3>() * var_rate.asDiagonal() * Av.topRows<3>().transpose();
  Eigen::Matrix<double, 6, 6> L;
  Eigen::Matrix<double, 6, state::kNxInertial> Hw;
  if (!filter::whitened_fix_rows(R, L, Hw)) return;
  add_range_states(ep);
  if (n_noise_ == 0) add_noise_states(ep);  // lsq init at t = 0: the fix's own noise states
  const int noise = n() - n_noise_;
  // Truth side of z before whitening: -(fix error) over the range and noise states.
  MatrixXd M = MatrixXd::Zero(6, n());
  for (int j = 0; j < m; ++j) {
    const NominalSatellite& sat = ep.sats[static_cast<std::size_t>(j)];
    for (std::size_t k = 0; k < r_.size(); ++k)
      if (r_[k].prn == sat.obs.prn)
        M.block<3, 1>(0, nf_ + nu_ + static_cast<int>(k)) -= sat.slant[static_cast<std::size_t>(r_[k].source)] * Ap.col(j).head<3>();
    M.block<3, 1>(0, noise + 2 * j) = -Ap.col(j).head<3>();
    M.block<3, 1>(3, noise + 2 * j + 1) = -Av.col(j).head<3>();
  }
  const MatrixXd Mw = L.triangularView<Eigen::Lower>().solve(M);
  VectorXd h(n());
  for (int i = 0; i < 6; ++i) {
    h = Mw.row(i).transpose();
    h.head(nf_) = Hw.row(i).transpose();
    scalar_update(h, 1.0, 0.0);
  }
  C_ = 0.5 * (C_ + C_.transpose()).eval();
  max_aug_ = std::max(max_aug_, n() - nf_);
  drop_noise_states();
  drop_range_states(ep.index);
}

// The tightly coupled filter's update: per satellite the pseudorange, then the rate.
void Pass::tight_update(const NominalEpoch& ep) {
  add_range_states(ep);
  const bool rate = s_.filter.use_pseudorange_rate;
  const bool track = on(SourceGroup::kTracking);
  const filter::ClockState no_clock{};
  VectorXd h = VectorXd::Zero(n());
  // With the t = 0 tracking noise as states (lsq init) it enters through h, not R.
  const int noise = n_noise_ > 0 ? n() - n_noise_ : -1;
  for (std::size_t j = 0; j < ep.sats.size(); ++j) {
    const NominalSatellite& sat = ep.sats[j];
    const int nj = noise + 2 * static_cast<int>(j);
    const filter::SatellitePrediction p = filter::predict_satellite(sat.obs, ep.truth, no_clock);
    h.setZero();
    h.head(state::kNx) = p.H_pseudorange.transpose();  // optional blocks: H columns 0
    // z = h(x_hat) + sum h_r r_hat - rho contains -(sign F sigma x) of every correlated source,
    // and h_r (e + c x) of each of the filter's channels of the satellite.
    const double sin_el = std::sin(sat.obs.elevation), cos2_el = 1.0 - sin_el * sin_el;
    for (std::size_t k = 0; k < r_.size(); ++k) {
      const RangeSlot& r = r_[k];
      if (r.prn != sat.obs.prn) continue;
      const int zk = nf_ + nu_ + static_cast<int>(k);
      if (!r.channel) {
        h(zk) -= sat.slant[static_cast<std::size_t>(r.source)];
        continue;
      }
      const filter::RangeErrorSourceModel& fs = fsrc_[static_cast<std::size_t>(r.source)];
      const double hr = fs.h(sin_el, cos2_el);
      h(zk) += hr;
      const int x = truth_slot(r.prn, fs.table_index);
      if (x >= 0) h(nf_ + nu_ + x) += hr * r.c;
    }
    const filter::MeasurementSigmas sf = filter::measurement_sigmas(s_.filter, sat.obs);
    const double Rf = sf.pseudorange * sf.pseudorange * s_.filter.pseudorange_variance_scale;
    if (noise >= 0) h(nj) = -1.0;
    scalar_update(h, Rf, noise < 0 && track ? sat.tracking_var_rho : 0.0);
    if (rate) {
      h.setZero();
      h.head(state::kNx) = p.H_pseudorange_rate.transpose();
      const double Rr = sf.pseudorange_rate * sf.pseudorange_rate * s_.filter.pseudorange_rate_variance_scale;
      if (noise >= 0) h(nj + 1) = -1.0;
      scalar_update(h, Rr, noise < 0 && track ? sat.tracking_var_rate : 0.0);
    }
  }
  C_ = 0.5 * (C_ + C_.transpose()).eval();
  max_aug_ = std::max(max_aug_, n() - nf_);
  drop_noise_states();
  drop_range_states(ep.index);
}

LinCovResult Pass::run() {
  LinCovResult res;
  res.n_states = nf_;
  for (std::size_t i = 0; i < nom_.epochs.size(); ++i) {
    const NominalEpoch& ep = nom_.epochs[i];
    propagate(ep.interval);
    update(ep);
    drop_noise_states();  // INS-only: the t = 0 noise is in the fix only
    if (ep.record) {
      LinCovRecord r;
      r.t = ep.t;
      r.epoch = i;
      // The filter's core states (base, scale-factor and misalignment blocks), as the run engine
      // records the augmented filter (run/recorded_states.hpp); the per-satellite range-error
      // channels are nuisance states there and here.
      r.error_moment = C_.topLeftCorner(nf_, nf_);
      r.error_mean = m_.head(nf_);
      r.filter_covariance = Pf_.topLeftCorner(nf_, nf_);
      res.records.push_back(std::move(r));
    }
  }
  res.max_augmented_states = std::max(max_aug_, nu_);
  return res;
}

}  // namespace detail

LinCovResult run_lincov(const Scenario& s, const NominalPass& nominal, const SourceMask& sources,
                        const EarthModel& earth, int imu_axis) {
  if (auto m = lincov_unsupported(s)) throw std::invalid_argument("lincov: " + *m);
  if (imu_axis < -1 || imu_axis > 2) throw std::invalid_argument("lincov: imu_axis must be -1, 0, 1 or 2");
  return detail::Pass(s, nominal, sources, earth, imu_axis).run();
}

}  // namespace navmc::lincov
