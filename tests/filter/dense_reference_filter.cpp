#include "dense_reference_filter.hpp"

#include "navmc/filter/tc_measurement_model.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/gnss/geometry.hpp"
#include "navmc/ins/strapdown.hpp"
#include "navmc/units.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace navmc::filter::reference {

namespace {

constexpr int kN = 17;

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a(2), a(1), a(2), 0.0, -a(0), -a(1), a(0), 0.0;
  return S;
}

}  // namespace

Eigen::MatrixXd dense_error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                     const Eigen::Vector3d& r, const Eigen::Matrix3d& C,
                                     const Eigen::Vector3d& f_e, bool numeric_gravity_gradient) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(kN, kN);
  const Eigen::Matrix3d W = cross_matrix(Eigen::Vector3d(0.0, 0.0, earth.omega_ie()));
  Eigen::Matrix3d Gamma;
  if (numeric_gravity_gradient) {
    const double h = 1.0;  // m; gravity curvature ~ 1e-12 1/(s^2 m) -> truncation << 1e-12 1/s^2
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(j) = h;
      Gamma.col(j) = (earth.gravity_ecef(r + d) - earth.gravity_ecef(r - d)) / (2.0 * h);
    }
  } else {
    const double rn = r.norm();
    Gamma = earth.params().GM / std::pow(rn, 5) *
            (3.0 * r * r.transpose() - rn * rn * Eigen::Matrix3d::Identity());
    Gamma -= W * W;  // centrifugal: g_c = -W W r
  }
  F.block(0, 3, 3, 3) = Eigen::Matrix3d::Identity();
  F.block(3, 0, 3, 3) = Gamma;
  F.block(3, 3, 3, 3) = -2.0 * W;
  F.block(3, 6, 3, 3) = cross_matrix(f_e);
  F.block(3, 9, 3, 3) = -C;
  F.block(6, 6, 3, 3) = -W;
  F.block(6, 12, 3, 3) = C;
  const double beta_a = cfg.accel_bias.model == BiasModel::kGaussMarkov ? 1.0 / cfg.accel_bias.tau : 0.0;
  const double beta_g = cfg.gyro_bias.model == BiasModel::kGaussMarkov ? 1.0 / cfg.gyro_bias.tau : 0.0;
  for (int i = 0; i < 3; ++i) {
    F(9 + i, 9 + i) = -beta_a;
    F(12 + i, 12 + i) = -beta_g;
  }
  F(15, 16) = 1.0;
  return F;
}

Eigen::MatrixXd dense_process_noise(const FilterConfig& cfg) {
  Eigen::VectorXd q(kN);
  auto bias_psd = [](const BiasProcess& b) {
    return b.driving_psd();
  };
  q << 0, 0, 0, cfg.accel_vrw_psd, cfg.accel_vrw_psd, cfg.accel_vrw_psd, cfg.gyro_arw_psd,
      cfg.gyro_arw_psd, cfg.gyro_arw_psd, bias_psd(cfg.accel_bias), bias_psd(cfg.accel_bias),
      bias_psd(cfg.accel_bias), bias_psd(cfg.gyro_bias), bias_psd(cfg.gyro_bias),
      bias_psd(cfg.gyro_bias), cfg.clock_sf, cfg.clock_sg;
  return cfg.process_noise_scale * Eigen::MatrixXd(q.asDiagonal());
}

int dense_state_count(const FilterConfig& cfg) {
  return kN + (cfg.accel_scale_factor.estimated ? 3 : 0) + (cfg.gyro_scale_factor.estimated ? 3 : 0) +
         (cfg.accel_misalignment.estimated ? 6 : 0) + (cfg.gyro_misalignment.estimated ? 6 : 0);
}

Eigen::MatrixXd dense_augmented_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                         const Eigen::Vector3d& r, const Eigen::Matrix3d& C,
                                         const Eigen::Vector3d& f_b, const Eigen::Vector3d& omega_b,
                                         bool numeric_gravity_gradient) {
  const int n = dense_state_count(cfg);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n);
  F.topLeftCorner(kN, kN) = dense_error_dynamics(cfg, earth, r, C, C * f_b, numeric_gravity_gradient);
  int next = kN;
  auto beta = [](const BiasProcess& p) { return p.model == BiasModel::kGaussMarkov ? 1.0 / p.tau : 0.0; };
  if (cfg.accel_scale_factor.estimated) {
    // f_hat - f = -diag(f) ds_a - dba, resolved in e like the bias column.
    F.block(3, next, 3, 3) = -C * f_b.asDiagonal();
    F.block(next, next, 3, 3) = -beta(cfg.accel_scale_factor.process) * Eigen::Matrix3d::Identity();
    next += 3;
  }
  if (cfg.gyro_scale_factor.estimated) {
    F.block(6, next, 3, 3) = C * omega_b.asDiagonal();
    F.block(next, next, 3, 3) = -beta(cfg.gyro_scale_factor.process) * Eigen::Matrix3d::Identity();
    next += 3;
  }
  // Misalignment m_rc: f_hat - f = -E_rc f, E_rc = e_r e_c^T, i.e. the column -C E_rc f = -C e_r f_c.
  const int kRows[6] = {0, 0, 1, 1, 2, 2}, kCols[6] = {1, 2, 0, 2, 0, 1};
  // (C E u)_i = sum_jl C_ij E_jl u_l, written out (no Eigen product of a 3-vector temporary).
  const auto C_E_u = [&](int k, const Eigen::Vector3d& u, int i) {
    double sum = 0.0;
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) sum += C(i, j) * (j == kRows[k] && l == kCols[k] ? 1.0 : 0.0) * u(l);
    return sum;
  };
  if (cfg.accel_misalignment.estimated) {
    for (int k = 0; k < 6; ++k)
      for (int i = 0; i < 3; ++i) F(3 + i, next + k) = -C_E_u(k, f_b, i);
    F.block(next, next, 6, 6) = -beta(cfg.accel_misalignment.process) * Eigen::MatrixXd::Identity(6, 6);
    next += 6;
  }
  if (cfg.gyro_misalignment.estimated) {
    for (int k = 0; k < 6; ++k)
      for (int i = 0; i < 3; ++i) F(6 + i, next + k) = C_E_u(k, omega_b, i);
    F.block(next, next, 6, 6) = -beta(cfg.gyro_misalignment.process) * Eigen::MatrixXd::Identity(6, 6);
  }
  return F;
}

Eigen::MatrixXd dense_augmented_process_noise(const FilterConfig& cfg) {
  const int n = dense_state_count(cfg);
  Eigen::MatrixXd Qc = Eigen::MatrixXd::Zero(n, n);
  Qc.topLeftCorner(kN, kN) = dense_process_noise(cfg);
  int next = kN;
  for (const ScaleFactorStates* sf : {&cfg.accel_scale_factor, &cfg.gyro_scale_factor, &cfg.accel_misalignment,
                                      &cfg.gyro_misalignment}) {
    if (!sf->estimated) continue;
    const int size = sf == &cfg.accel_scale_factor || sf == &cfg.gyro_scale_factor ? 3 : 6;
    Qc.block(next, next, size, size) =
        cfg.process_noise_scale * sf->process.driving_psd() * Eigen::MatrixXd::Identity(size, size);
    next += size;
  }
  return Qc;
}

void van_loan(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Qc, double T, Eigen::MatrixXd& Phi,
              Eigen::MatrixXd& Qd) {
  const Eigen::Index n = F.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -F * T;
  M.topRightCorner(n, n) = Qc * T;
  M.bottomRightCorner(n, n) = F.transpose() * T;
  const Eigen::MatrixXd E = M.exp();
  Phi = E.bottomRightCorner(n, n).transpose();
  Qd = Phi * E.topRightCorner(n, n);
  Qd = 0.5 * (Qd + Qd.transpose()).eval();
}

DenseMeasurements dense_tc_measurements(const FilterConfig& cfg, const GnssEpoch& epoch,
                                        const NavState& nav, const ClockState& clock) {
  const int per_sat = cfg.use_pseudorange_rate ? 2 : 1;
  const int m = per_sat * static_cast<int>(epoch.sats.size());
  DenseMeasurements out;
  out.z.resize(m);
  out.H = Eigen::MatrixXd::Zero(m, kN);
  out.R.resize(m);
  const double w = kOmegaIeGps;
  const Eigen::Matrix3d W = cross_matrix(Eigen::Vector3d(0.0, 0.0, w));
  int row = 0;
  for (const SatelliteObservation& s : epoch.sats) {
    const LineOfSight los = line_of_sight(s.r_ej_e, s.v_ej_e, nav.r_eb_e, nav.v_eb_e);
    // The predicted values (not H) are taken from the production predict_satellite(): an
    // innovation is the difference of two ~2e7 m numbers, so two independent evaluations of
    // the same range differ by its rounding (~4e-9 m), which alone is ~1e-9 of a 1 m innovation
    // and would hide the algebra this comparison is about. The prediction is pinned against
    // line_of_sight() to rounding in tc_measurement_model_test.
    const SatellitePrediction pred = predict_satellite(s, nav, clock);
    out.z(row) = pred.pseudorange - s.pseudorange;
    out.H.block(row, 0, 1, 3) = -los.u_bj_e.transpose();
    out.H(row, 15) = 1.0;
    out.R(row) = s.sigma_pseudorange * s.sigma_pseudorange * cfg.pseudorange_variance_scale;
    ++row;
    if (cfg.use_pseudorange_rate) {
      // Satellite inertial velocity rotated into e(t_rx), receiver inertial velocity.
      const double a = w * los.range / units::kSpeedOfLight;
      Eigen::Matrix3d Cs;
      Cs << std::cos(a), std::sin(a), 0.0, -std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
      const Eigen::Vector3d rel = Cs * (s.v_ej_e + W * s.r_ej_e) - (nav.v_eb_e + W * nav.r_eb_e);
      const Eigen::Matrix3d P_perp =
          Eigen::Matrix3d::Identity() - los.u_bj_e * los.u_bj_e.transpose();
      out.z(row) = pred.pseudorange_rate - s.pseudorange_rate;
      out.H.block(row, 0, 1, 3) =
          -(rel.transpose() * P_perp) / los.range - los.u_bj_e.transpose() * W;
      out.H.block(row, 3, 1, 3) = -los.u_bj_e.transpose();
      out.H(row, 16) = 1.0;
      out.R(row) = s.sigma_pseudorange_rate * s.sigma_pseudorange_rate *
                   cfg.pseudorange_rate_variance_scale;
      ++row;
    }
  }
  return out;
}

DenseReferenceTc::DenseReferenceTc(const FilterConfig& cfg, const EarthModel& earth,
                                   const NavState& nav0, const InertialBiases& biases0,
                                   const ClockState& clock0, const Eigen::MatrixXd& P0,
                                   Discretisation disc, const Eigen::Vector3d& s_a0,
                                   const Eigen::Vector3d& s_g0, const Eigen::Matrix3d& m_a0,
                                   const Eigen::Matrix3d& m_g0)
    : cfg_(cfg), earth_(&earth), nav_(nav0), biases_(biases0), clock_(clock0), s_a_(s_a0),
      s_g_(s_g0), m_a_(m_a0), m_g_(m_g0), n_(dense_state_count(cfg)), P_(P0), dx_(Eigen::VectorXd::Zero(n_)),
      disc_(disc) {}

void DenseReferenceTc::propagate(const ImuIncrement& measured) {
  const double T = measured.dt;
  ImuIncrement c = measured;
  c.dv_ib_b -= biases_.b_a * T;
  c.dtheta_ib_b -= biases_.b_g * T;
  if (cfg_.accel_misalignment.estimated) {
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() + Eigen::Matrix3d(s_a_.asDiagonal()) + m_a_;
    c.dv_ib_b = A.partialPivLu().solve(c.dv_ib_b);
  } else {
    for (int i = 0; i < 3; ++i) c.dv_ib_b(i) /= 1.0 + s_a_(i);
  }
  if (cfg_.gyro_misalignment.estimated) {
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() + Eigen::Matrix3d(s_g_.asDiagonal()) + m_g_;
    c.dtheta_ib_b = A.partialPivLu().solve(c.dtheta_ib_b);
  } else {
    for (int i = 0; i < 3; ++i) c.dtheta_ib_b(i) /= 1.0 + s_g_(i);
  }
  const NavState prev = nav_;
  nav_ = strapdown_update(*earth_, nav_, c);
  if (cfg_.accel_bias.model == BiasModel::kGaussMarkov) {
    biases_.b_a *= std::exp(-T / cfg_.accel_bias.tau);
  }
  if (cfg_.gyro_bias.model == BiasModel::kGaussMarkov) {
    biases_.b_g *= std::exp(-T / cfg_.gyro_bias.tau);
  }
  clock_.bias += clock_.drift * T;
  if (cfg_.accel_scale_factor.process.model == BiasModel::kGaussMarkov) {
    s_a_ *= std::exp(-T / cfg_.accel_scale_factor.process.tau);
  }
  if (cfg_.gyro_scale_factor.process.model == BiasModel::kGaussMarkov) {
    s_g_ *= std::exp(-T / cfg_.gyro_scale_factor.process.tau);
  }
  if (cfg_.accel_misalignment.process.model == BiasModel::kGaussMarkov) {
    m_a_ *= std::exp(-T / cfg_.accel_misalignment.process.tau);
  }
  if (cfg_.gyro_misalignment.process.model == BiasModel::kGaussMarkov) {
    m_g_ *= std::exp(-T / cfg_.gyro_misalignment.process.tau);
  }

  const Eigen::Matrix3d C_mid = 0.5 * (prev.C_b_e + nav_.C_b_e);
  const Eigen::MatrixXd F = n_ == kN ? dense_error_dynamics(cfg_, *earth_, nav_.r_eb_e, C_mid,
                                                            C_mid * c.dv_ib_b / T, true)
                                     : dense_augmented_dynamics(cfg_, *earth_, nav_.r_eb_e, C_mid,
                                                                c.dv_ib_b / T, c.dtheta_ib_b / T, true);
  const Eigen::MatrixXd Qc = n_ == kN ? dense_process_noise(cfg_) : dense_augmented_process_noise(cfg_);
  Eigen::MatrixXd Phi, Qd;
  if (disc_ == Discretisation::kVanLoan) {
    van_loan(F, Qc, T, Phi, Qd);
  } else {
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n_, n_);
    Phi = I + F * T + 0.5 * (F * T) * (F * T);
    const Eigen::MatrixXd A = F * Qc + Qc * F.transpose();
    Qd = Qc * T + A * (T * T / 2.0) + (F * A + A * F.transpose()) * (T * T * T / 6.0);
  }
  P_ = Phi * P_ * Phi.transpose() + Qd;
}

double DenseReferenceTc::update(const GnssEpoch& epoch, const std::vector<bool>& keep) {
  dx_.setZero();
  if (epoch.sats.empty()) return 0.0;
  const DenseMeasurements all = dense_tc_measurements(cfg_, epoch, nav_, clock_);
  std::vector<int> rows;
  for (int i = 0; i < all.z.size(); ++i) {
    if (keep.empty() || keep[static_cast<std::size_t>(i)]) rows.push_back(i);
  }
  const int m = static_cast<int>(rows.size());
  if (m == 0) return 0.0;
  Eigen::VectorXd z(m);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n_);  // scale-factor columns stay zero
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < m; ++i) {
    z(i) = all.z(rows[static_cast<std::size_t>(i)]);
    H.block(i, 0, 1, kN) = all.H.row(rows[static_cast<std::size_t>(i)]);
    R(i, i) = all.R(rows[static_cast<std::size_t>(i)]);
  }
  const Eigen::MatrixXd S = H * P_ * H.transpose() + R;
  const Eigen::MatrixXd K = P_ * H.transpose() * S.inverse();  // textbook form, explicit inverse
  dx_ = K * z;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n_, n_) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  const double nis = z.dot(S.llt().solve(z));

  nav_.r_eb_e -= dx_.segment<3>(0);
  nav_.v_eb_e -= dx_.segment<3>(3);
  nav_.C_b_e = orthonormalize(exp_so3(dx_.segment<3>(6)) * nav_.C_b_e);
  biases_.b_a -= dx_.segment<3>(9);
  biases_.b_g -= dx_.segment<3>(12);
  clock_.bias -= dx_(15);
  clock_.drift -= dx_(16);
  int next = kN;
  if (cfg_.accel_scale_factor.estimated) {
    s_a_ -= dx_.segment<3>(next);
    next += 3;
  }
  if (cfg_.gyro_scale_factor.estimated) {
    s_g_ -= dx_.segment<3>(next);
    next += 3;
  }
  const int kRows[6] = {0, 0, 1, 1, 2, 2}, kCols[6] = {1, 2, 0, 2, 0, 1};
  if (cfg_.accel_misalignment.estimated) {
    for (int k = 0; k < 6; ++k) m_a_(kRows[k], kCols[k]) -= dx_(next + k);
    next += 6;
  }
  if (cfg_.gyro_misalignment.estimated)
    for (int k = 0; k < 6; ++k) m_g_(kRows[k], kCols[k]) -= dx_(next + k);
  return nis;
}

}  // namespace navmc::filter::reference
