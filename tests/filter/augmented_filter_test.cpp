// The generic (augmented) tightly coupled filter: agreement with the dense textbook reference for
// the plain 17-state layout, the scale-factor and the misalignment layouts, agreement with the
// fast 17-state class, the scale-factor and misalignment F columns against a numerical Jacobian
// of the mechanization, and refusals.

#include "navmc/filter/augmented_tc_ekf.hpp"

#include "dense_reference_filter.hpp"
#include "filter_test_util.hpp"
#include "navmc/filter/consistency.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"
#include "navmc/ins/strapdown.hpp"

#include <Eigen/Cholesky>
#include <unsupported/Eigen/MatrixFunctions>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>

namespace navmc::filter {
namespace {

using state::kNx;
using state::StateCov;
using state::StateVec;

const EarthModel& earth() { return EarthModel::wgs84(); }

// True body motion and the IMU that measures it: measured = (I + diag(s) + M) true + b.
const Eigen::Vector3d kOmegaTrue(0.01, -0.02, 0.05);
const Eigen::Vector3d kForceTrue(0.5, 0.2, -9.81);

Eigen::Matrix3d off_diagonal(double xy, double xz, double yx, double yz, double zx, double zy) {
  Eigen::Matrix3d m;
  m << 0.0, xy, xz, yx, 0.0, yz, zx, zy, 0.0;
  return m;
}

const ImuScaleFactors kTrueScaleFactors{Eigen::Vector3d(300e-6, -200e-6, 500e-6),
                                        Eigen::Vector3d(-100e-6, 400e-6, 250e-6),
                                        off_diagonal(2e-4, -1e-4, 3e-4, 1.5e-4, -2.5e-4, 0.5e-4),
                                        off_diagonal(-1e-4, 2e-4, 0.5e-4, -3e-4, 1e-4, 2.5e-4)};

Eigen::Matrix3d sensor_matrix(const Eigen::Vector3d& s, const Eigen::Matrix3d& m) {
  return Eigen::Matrix3d::Identity() + Eigen::Matrix3d(s.asDiagonal()) + m;
}

ImuIncrement imu_step(double t, double dt) {
  const InertialBiases b = test::nominal_biases();
  const ImuScaleFactors& e = kTrueScaleFactors;
  ImuIncrement imu;
  imu.t = t;
  imu.dt = dt;
  imu.dtheta_ib_b = (sensor_matrix(e.s_g, e.m_g) * kOmegaTrue + b.b_g) * dt;
  imu.dv_ib_b = (sensor_matrix(e.s_a, e.m_a) * kForceTrue + b.b_a) * dt;
  return imu;
}

double scaled_cov_diff(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double worst = 0.0;
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j)
      worst = std::max(worst, std::abs(A(i, j) - B(i, j)) / std::sqrt(B(i, i) * B(j, j)));
  return worst;
}

// The layouts under test: plain 17, accel SF (random constant), gyro SF (Gauss-Markov), both;
// both misalignments (accel random constant, gyro Gauss-Markov) without and with both SF.
constexpr int kLayoutVariants = 6;
FilterConfig config_for(int variant) {
  FilterConfig cfg;
  if (variant == 1 || variant == 3 || variant == 5) {
    cfg.accel_scale_factor.estimated = true;
    cfg.accel_scale_factor.initial_sigma = 1e-3;
  }
  if (variant == 2 || variant == 3 || variant == 5) {
    cfg.gyro_scale_factor.estimated = true;
    cfg.gyro_scale_factor.process = {BiasModel::kGaussMarkov, 5e-4, 120.0, 0.0};
    cfg.gyro_scale_factor.initial_sigma = 5e-4;
  }
  if (variant == 4 || variant == 5) {
    cfg.accel_misalignment.estimated = true;
    cfg.accel_misalignment.initial_sigma = 1e-3;
    cfg.gyro_misalignment.estimated = true;
    cfg.gyro_misalignment.process = {BiasModel::kGaussMarkov, 5e-4, 200.0, 0.0};
    cfg.gyro_misalignment.initial_sigma = 5e-4;
  }
  return cfg;
}

// The misalignment block's states as a vector (kMisalignmentElements order).
Eigen::Matrix<double, 6, 1> off_diagonal_states(const Eigen::Matrix3d& m) {
  Eigen::Matrix<double, 6, 1> v;
  for (int k = 0; k < 6; ++k) v(k) = m(kMisalignmentElements[k][0], kMisalignmentElements[k][1]);
  return v;
}

// Typical 1-sigma per state of cfg's layout (the 17 of filter_test_util, 1e-3 per scale factor).
Eigen::VectorXd typical_sigma(const FilterConfig& cfg) {
  const int n = AugmentedOffsets::of(cfg).n;
  Eigen::VectorXd s = Eigen::VectorXd::Constant(n, 1e-3);
  s.head<kNx>() = test::typical_sigma();
  return s;
}

// Seeded SPD P0 with random correlations between all states (scale factors included).
AugMat random_P0(const FilterConfig& cfg, std::uint32_t run) {
  const Eigen::VectorXd s = typical_sigma(cfg);
  const int n = static_cast<int>(s.size());
  const PhiloxStream rnd(test::kSeed, run, NoiseSource::kInitialError, 11);
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = rnd.normal(static_cast<std::uint64_t>(i * n + j));
  const Eigen::MatrixXd C = (B * B.transpose() / n + 0.2 * Eigen::MatrixXd::Identity(n, n)) / 1.2;
  const Eigen::MatrixXd P = s.asDiagonal() * C * s.asDiagonal();
  return AugMat(0.5 * (P + P.transpose()));
}

// Correction of one update, before (-) after, in the layout's coordinates.
Eigen::VectorXd correction(const AugmentedTcEkf& before, const AugmentedTcEkf& after) {
  Eigen::VectorXd dx(before.n_states());
  dx.head<kNx>() = estimation_error(before.nav(), before.biases(), before.clock(), after.nav(),
                                    after.biases(), after.clock());
  const state::Layout& l = before.layout();
  if (const int o = l.offset_of("accel_scale_factor"); o >= 0)
    dx.segment<3>(o) = before.scale_factors().s_a - after.scale_factors().s_a;
  if (const int o = l.offset_of("gyro_scale_factor"); o >= 0)
    dx.segment<3>(o) = before.scale_factors().s_g - after.scale_factors().s_g;
  if (const int o = l.offset_of("accel_misalignment"); o >= 0)
    dx.segment<6>(o) = off_diagonal_states(before.scale_factors().m_a - after.scale_factors().m_a);
  if (const int o = l.offset_of("gyro_misalignment"); o >= 0)
    dx.segment<6>(o) = off_diagonal_states(before.scale_factors().m_g - after.scale_factors().m_g);
  return dx;
}

TEST(AugmentedTcEkf, MatchesDenseReferenceForEveryLayout) {
  for (int variant = 0; variant < kLayoutVariants; ++variant) {
    double worst_P_prop = 0.0, worst_P = 0.0, worst_dx = 0.0, worst_nis = 0.0, worst_sf = 0.0;
    int n_cases = 0;
    for (double gate : {0.0, 0.9999}) {
      for (bool use_rate : {true, false}) {
        for (int n_sats : {1, 4, 7, 10, 12}) {
          const std::uint32_t run = static_cast<std::uint32_t>(1000 * variant + 100 * n_sats + use_rate);
          FilterConfig cfg = config_for(variant);
          cfg.gate_probability = gate;
          cfg.use_pseudorange_rate = use_rate;
          const AugMat P0 = random_P0(cfg, run);
          const Eigen::VectorXd sig0 = P0.diagonal().cwiseSqrt();
          // Estimate = truth + a fixed fraction of sigma; scale factors likewise.
          NavState nav_true = test::nominal_nav();
          const InertialBiases b_true = test::nominal_biases();
          const ClockState c_true{2500.0, 30.0};
          NavState nav_hat;
          InertialBiases b_hat;
          ClockState c_hat;
          test::boxplus(0.7 * sig0.head<kNx>(), nav_true, b_true, c_true, nav_hat, b_hat, c_hat);
          // Scale-factor estimates off the truth where estimated; a block that is off is zero in
          // both filters (the IMU's scale factors are then unmodelled, alike in both).
          ImuScaleFactors sf_hat;
          if (cfg.accel_scale_factor.estimated) sf_hat.s_a = kTrueScaleFactors.s_a + Eigen::Vector3d(4e-4, -3e-4, 2e-4);
          if (cfg.gyro_scale_factor.estimated) sf_hat.s_g = kTrueScaleFactors.s_g + Eigen::Vector3d(-2e-4, 1e-4, 3e-4);
          if (cfg.accel_misalignment.estimated)
            sf_hat.m_a = kTrueScaleFactors.m_a + off_diagonal(3e-4, 1e-4, -2e-4, 4e-4, -1e-4, 2e-4);
          if (cfg.gyro_misalignment.estimated)
            sf_hat.m_g = kTrueScaleFactors.m_g + off_diagonal(-2e-4, 3e-4, 1e-4, -1e-4, 2e-4, -3e-4);
          AugmentedTcEkf ekf(cfg, earth(), nav_hat, b_hat, c_hat, sf_hat, P0);
          reference::DenseReferenceTc ref(cfg, earth(), nav_hat, b_hat, c_hat, P0,
                                          reference::Discretisation::kTaylor, sf_hat.s_a, sf_hat.s_g,
                                          sf_hat.m_a, sf_hat.m_g);
          double t = nav_hat.t;
          for (int k = 0; k < 5; ++k) {
            t += 0.01;
            ekf.propagate(imu_step(t, 0.01));
            ref.propagate(imu_step(t, 0.01));
          }
          ekf.flush_covariance();
          worst_P_prop = std::max(worst_P_prop, scaled_cov_diff(Eigen::MatrixXd(ekf.P()), ref.P()));
          const Eigen::MatrixXd P_prior = ref.P();
          const AugmentedTcEkf before = ekf;
          nav_true.t = t;
          const GnssEpoch ep = test::make_epoch(nav_true, c_true, n_sats, run);
          const UpdateResult res = ekf.update(ep);
          ASSERT_TRUE(res.performed);
          ASSERT_TRUE(res.health.ok()) << res.health.reason;
          std::vector<bool> keep;
          for (const ScalarInnovation& si : res.scalars) keep.push_back(si.accepted);
          const double nis_ref = ref.update(ep, keep);
          const Eigen::VectorXd dx = correction(before, ekf);
          const Eigen::VectorXd& dx_ref = ref.last_correction();
          ASSERT_EQ(dx.size(), dx_ref.size());
          for (int i = 0; i < dx.size(); ++i)
            worst_dx = std::max(worst_dx, std::abs(dx(i) - dx_ref(i)) / std::sqrt(P_prior(i, i)));
          worst_P = std::max(worst_P, scaled_cov_diff(Eigen::MatrixXd(ekf.P()), ref.P()));
          worst_nis = std::max(worst_nis, std::abs(res.nis - nis_ref) / nis_ref);
          worst_sf = std::max({worst_sf, (ekf.scale_factors().s_a - ref.accel_scale_factor()).cwiseAbs().maxCoeff(),
                               (ekf.scale_factors().s_g - ref.gyro_scale_factor()).cwiseAbs().maxCoeff(),
                               (ekf.scale_factors().m_a - ref.accel_misalignment()).cwiseAbs().maxCoeff(),
                               (ekf.scale_factors().m_g - ref.gyro_misalignment()).cwiseAbs().maxCoeff()});
          ++n_cases;
        }
      }
    }
    std::printf("layout %d (%d states), %d cases: scaled P diff after propagation %.3e, after "
                "update %.3e; correction diff %.3e sigma; NIS rel diff %.3e; SF/misalignment diff %.3e\n",
                variant, AugmentedOffsets::of(config_for(variant)).n, n_cases, worst_P_prop,
                worst_P, worst_dx, worst_nis, worst_sf);
    EXPECT_LT(worst_P_prop, 1e-10) << variant;
    EXPECT_LT(worst_P, 1e-9) << variant;
    EXPECT_LT(worst_dx, 1e-9) << variant;
    EXPECT_LT(worst_nis, 1e-9) << variant;
    EXPECT_LT(worst_sf, 1e-12) << variant;  // 1e-9 of a 1e-3 sigma (SF and misalignment alike)
  }
}

TEST(AugmentedTcEkf, PlainLayoutEqualsFastFilter) {
  // 17 states through the generic class against TightlyCoupledEkf over 20 s (200 epochs), IMU
  // steps accumulated 5 at a time: same algebra, other evaluation order -> equal to rounding.
  FilterConfig cfg;
  cfg.covariance_interval_steps = 5;
  const StateCov P0 = test::random_covariance<kNx>(test::typical_sigma(), 5);
  NavState nav_true = test::nominal_nav();
  const ClockState c_true{2500.0, 30.0};
  NavState nav_hat;
  InertialBiases b_hat;
  ClockState c_hat;
  test::boxplus(test::draw_error(P0, 5), nav_true, test::nominal_biases(), c_true, nav_hat, b_hat, c_hat);
  TightlyCoupledEkf fast(cfg, earth(), nav_hat, b_hat, c_hat, P0);
  AugmentedTcEkf gen(cfg, earth(), nav_hat, b_hat, c_hat, {}, AugMat(P0));
  EXPECT_EQ(gen.n_states(), kNx);
  double t = nav_hat.t, worst_P = 0.0, worst_r = 0.0, worst_nis = 0.0;
  for (int epoch = 0; epoch < 200; ++epoch) {
    for (int k = 0; k < 10; ++k) {
      t += 0.01;
      // The fast filter has no scale factors: feed it the true-scale increments.
      ImuIncrement imu = imu_step(t, 0.01);
      imu.dv_ib_b = (kForceTrue + test::nominal_biases().b_a) * 0.01;
      imu.dtheta_ib_b = (kOmegaTrue + test::nominal_biases().b_g) * 0.01;
      fast.propagate(imu);
      gen.propagate(imu);
    }
    nav_true.t = t;
    const GnssEpoch ep = test::make_epoch(nav_true, c_true, 8, 300 + static_cast<std::uint32_t>(epoch));
    const UpdateResult a = fast.update(ep);
    const UpdateResult b = gen.update(ep);
    ASSERT_TRUE(a.health.ok() && b.health.ok());
    worst_P = std::max(worst_P, scaled_cov_diff(Eigen::MatrixXd(gen.P()), Eigen::MatrixXd(fast.P())));
    worst_r = std::max(worst_r, (gen.nav().r_eb_e - fast.nav().r_eb_e).norm());
    worst_nis = std::max(worst_nis, std::abs(a.nis - b.nis) / a.nis);
  }
  std::printf("generic 17 vs fast 17 over 200 epochs: scaled P diff %.3e, position diff %.3e m, "
              "NIS rel diff %.3e\n", worst_P, worst_r, worst_nis);
  EXPECT_LT(worst_P, 1e-9);
  EXPECT_LT(worst_r, 1e-6);
  EXPECT_LT(worst_nis, 1e-9);
}

// Numerical Phi of the augmented mechanization (estimate with dx0 against the truth over T = 1 s,
// scale factors held by the truth IMU) against prod_k exp(F_k dt) of the production F.
struct JacobianResult {
  double worst_rel = 0.0;
  double worst_abs = 0.0;
  int i = 0, j = 0;
};

Eigen::VectorXd propagate_error(const FilterConfig& cfg, const Eigen::VectorXd& dx0, int n_steps,
                                double dt, const Eigen::Vector3d& omega_b, const Eigen::Vector3d& f_b,
                                std::vector<AugMat>* Fs) {
  NavState nav = test::nominal_nav();
  InertialBiases b = test::nominal_biases();
  ClockState c{500.0, 3.0};
  // Nominal scale factors zero: F is the first-order model at s_hat = 0 (Groves 14.2.4); at
  // s_hat != 0 the mechanization's (1 + s_hat)^-1 scales the bias and scale-factor columns by
  // 1 - s_hat (~1e-3 relative), a term that does not shrink with dt and would hide the test's
  // first-order-in-dt criterion.
  ImuScaleFactors s;
  NavState nav_hat;
  InertialBiases b_hat;
  ClockState c_hat;
  test::boxplus(dx0.head<kNx>(), nav, b, c, nav_hat, b_hat, c_hat);
  const AugmentedOffsets off = AugmentedOffsets::of(cfg);
  ImuScaleFactors s_hat = s;
  if (off.accel_sf >= 0) s_hat.s_a += dx0.segment<3>(off.accel_sf);
  if (off.gyro_sf >= 0) s_hat.s_g += dx0.segment<3>(off.gyro_sf);
  for (int k = 0; k < 6; ++k) {
    const int r = kMisalignmentElements[k][0], c_ = kMisalignmentElements[k][1];
    if (off.accel_misalignment >= 0) s_hat.m_a(r, c_) += dx0(off.accel_misalignment + k);
    if (off.gyro_misalignment >= 0) s_hat.m_g(r, c_) += dx0(off.gyro_misalignment + k);
  }
  AugmentedTcEkf ekf(cfg, earth(), nav_hat, b_hat, c_hat, s_hat, AugmentedTcEkf::initial_covariance(cfg));
  const auto decay = [](const BiasProcess& p, double h) {
    return p.model == BiasModel::kGaussMarkov ? std::exp(-h / p.tau) : 1.0;
  };
  for (int k = 0; k < n_steps; ++k) {
    ImuIncrement truth;
    truth.dt = dt;
    truth.t = nav.t + dt;
    truth.dtheta_ib_b = omega_b * dt;
    truth.dv_ib_b = f_b * dt;
    ImuIncrement meas = truth;
    meas.dtheta_ib_b = (Eigen::Vector3d::Ones() + s.s_g).cwiseProduct(truth.dtheta_ib_b) + b.b_g * dt;
    meas.dv_ib_b = (Eigen::Vector3d::Ones() + s.s_a).cwiseProduct(truth.dv_ib_b) + b.b_a * dt;
    if (Fs != nullptr) {
      // The linearisation the filter forms for this step (augmented_tc_ekf.cpp).
      const NavState prev = ekf.nav();
      const InertialBiases bp = ekf.biases();
      const ImuScaleFactors sp = ekf.scale_factors();
      ekf.propagate(meas);
      const Eigen::Matrix3d C_mid = 0.5 * (prev.C_b_e + ekf.nav().C_b_e);
      const Eigen::Vector3d dv = sensor_matrix(sp.s_a, sp.m_a).inverse() * (meas.dv_ib_b - bp.b_a * dt);
      const Eigen::Vector3d dth = sensor_matrix(sp.s_g, sp.m_g).inverse() * (meas.dtheta_ib_b - bp.b_g * dt);
      AugmentedLinearization lin;
      lin.base.r_eb_e = ekf.nav().r_eb_e;
      lin.base.C_b_e = C_mid;
      lin.base.f_ib_e = C_mid * dv / dt;
      lin.base.gravity_gradient = gravity_gradient(earth(), lin.base.r_eb_e);
      lin.C_diag_f = C_mid * (dv / dt).asDiagonal();
      lin.C_diag_omega = C_mid * (dth / dt).asDiagonal();
      for (int k = 0; k < 6; ++k) {
        const int r = kMisalignmentElements[k][0], c_ = kMisalignmentElements[k][1];
        lin.C_M_f.col(k) = C_mid.col(r) * dv(c_) / dt;
        lin.C_M_omega.col(k) = C_mid.col(r) * dth(c_) / dt;
      }
      Fs->push_back(augmented_error_dynamics(cfg, earth(), off, lin));
    } else {
      ekf.propagate(meas);
    }
    nav = strapdown_update(earth(), nav, truth);
    b.b_a *= decay(cfg.accel_bias, dt);
    b.b_g *= decay(cfg.gyro_bias, dt);
    s.s_a *= decay(cfg.accel_scale_factor.process, dt);
    s.s_g *= decay(cfg.gyro_scale_factor.process, dt);
    c.bias += c.drift * dt;
  }
  Eigen::VectorXd e(off.n);
  e.head<kNx>() = estimation_error(ekf.nav(), ekf.biases(), ekf.clock(), nav, b, c);
  if (off.accel_sf >= 0) e.segment<3>(off.accel_sf) = ekf.scale_factors().s_a - s.s_a;
  if (off.gyro_sf >= 0) e.segment<3>(off.gyro_sf) = ekf.scale_factors().s_g - s.s_g;
  // The truth IMU has no misalignment (nominal M = 0, like the scale factors): the error is m_hat.
  if (off.accel_misalignment >= 0) e.segment<6>(off.accel_misalignment) = off_diagonal_states(ekf.scale_factors().m_a);
  if (off.gyro_misalignment >= 0) e.segment<6>(off.gyro_misalignment) = off_diagonal_states(ekf.scale_factors().m_g);
  return e;
}

JacobianResult jacobian_mismatch(const FilterConfig& cfg, double dt, int n_steps,
                                 const Eigen::Vector3d& omega_b, const Eigen::Vector3d& f_b) {
  const Eigen::VectorXd s = typical_sigma(cfg);
  const int n = static_cast<int>(s.size());
  Eigen::VectorXd h = s;
  h.segment<3>(state::kPos).setConstant(50.0);
  std::vector<AugMat> Fs;
  const Eigen::VectorXd e0 = propagate_error(cfg, Eigen::VectorXd::Zero(n), n_steps, dt, omega_b, f_b, &Fs);
  EXPECT_LT(e0.cwiseAbs().maxCoeff(), 1e-6) << "nominal estimate must follow the truth";
  Eigen::MatrixXd Phi_num(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    d(j) = h(j);
    Phi_num.col(j) = (propagate_error(cfg, d, n_steps, dt, omega_b, f_b, nullptr) -
                      propagate_error(cfg, -d, n_steps, dt, omega_b, f_b, nullptr)) / (2.0 * h(j));
  }
  Eigen::MatrixXd Phi_exp = Eigen::MatrixXd::Identity(n, n);
  for (const AugMat& F : Fs) Phi_exp = Eigen::MatrixXd((Eigen::MatrixXd(F) * dt).exp()) * Phi_exp;
  JacobianResult r;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double scale = s(j) / s(i);
      const double diff = std::abs(Phi_num(i, j) - Phi_exp(i, j)) * scale;
      const double mag = std::abs(Phi_num(i, j) - (i == j ? 1.0 : 0.0)) * scale;
      r.worst_abs = std::max(r.worst_abs, diff);
      if (mag > 1e-7 && diff / mag > r.worst_rel) {
        r.worst_rel = diff / mag;
        r.i = i;
        r.j = j;
      }
    }
  }
  return r;
}

TEST(AugmentedTcEkf, ScaleFactorColumnsMatchNumericalJacobian) {
  // Both scale-factor blocks on (accel random constant, gyro Gauss-Markov), turning and
  // accelerating so every scale-factor column is excited. A wrong sign or a missing diag(f) /
  // diag(omega) gives a relative error >= 1 that does not shrink with dt; what remains is the
  // mechanization's first-order time lag (process_model_test: <= 1.6 % at 10 ms, 0.8 % at 1 ms).
  const FilterConfig cfg = config_for(3);
  const Eigen::Vector3d omega(0.02, -0.03, 0.1), f(1.5, -0.8, -10.5);
  const JacobianResult coarse = jacobian_mismatch(cfg, 0.01, 100, omega, f);
  const JacobianResult fine = jacobian_mismatch(cfg, 0.001, 1000, omega, f);
  std::printf("augmented F vs numerical Phi: 10 ms max scaled %.3e, relative %.3e at (%d,%d); "
              "1 ms %.3e, %.3e at (%d,%d)\n", coarse.worst_abs, coarse.worst_rel, coarse.i, coarse.j,
              fine.worst_abs, fine.worst_rel, fine.i, fine.j);
  EXPECT_LT(coarse.worst_rel, 3e-2);
  EXPECT_LT(fine.worst_rel, 1.5e-2);
  EXPECT_LT(fine.worst_abs, 0.2 * coarse.worst_abs);
}

TEST(AugmentedTcEkf, MisalignmentColumnsMatchNumericalJacobian) {
  // Every optional core block on (35 states): the misalignment columns -C e_x f_y and
  // +C e_x omega_y beside the scale-factor ones. Motion on all three axes, so each of the twelve
  // columns is excited; a transposed element (xy for yx) or a wrong sign gives a relative error
  // >= 1 that does not shrink with dt.
  const FilterConfig cfg = config_for(5);
  ASSERT_EQ(AugmentedOffsets::of(cfg).n, kMaxAugmentedStates);
  const Eigen::Vector3d omega(0.02, -0.03, 0.1), f(1.5, -0.8, -10.5);
  const JacobianResult coarse = jacobian_mismatch(cfg, 0.01, 100, omega, f);
  const JacobianResult fine = jacobian_mismatch(cfg, 0.001, 1000, omega, f);
  std::printf("augmented F (misalignments) vs numerical Phi: 10 ms max scaled %.3e, relative %.3e at (%d,%d); "
              "1 ms %.3e, %.3e at (%d,%d)\n", coarse.worst_abs, coarse.worst_rel, coarse.i, coarse.j,
              fine.worst_abs, fine.worst_rel, fine.i, fine.j);
  EXPECT_LT(coarse.worst_rel, 3e-2);
  EXPECT_LT(fine.worst_rel, 1.5e-2);
  EXPECT_LT(fine.worst_abs, 0.2 * coarse.worst_abs);
}

TEST(AugmentedTcEkf, MisalignmentLayout) {
  const FilterConfig cfg = config_for(5);
  const state::Layout l = AugmentedTcEkf::layout_of(cfg);
  EXPECT_EQ(l.size(), 35);
  EXPECT_EQ(l.offset_of("accel_misalignment"), 23);
  EXPECT_EQ(l.offset_of("gyro_misalignment"), 29);
  EXPECT_EQ(l.state_names()[23], "accel_misalignment_xy");
  EXPECT_EQ(l.state_names()[25], "accel_misalignment_yx");
  EXPECT_EQ(l.state_names()[34], "gyro_misalignment_zy");
  EXPECT_EQ(l.state_units()[30], "rad");
  EXPECT_EQ(l.block_dof().back(), 6);
  const AugMat P0 = AugmentedTcEkf::initial_covariance(cfg);
  EXPECT_DOUBLE_EQ(P0(23, 23), 1e-6);
  EXPECT_DOUBLE_EQ(P0(34, 34), 25e-8);
  // A misalignment estimate with a diagonal, a missing P0 sigma (named with its unit).
  ImuScaleFactors diag;
  diag.m_a(1, 1) = 1e-4;
  EXPECT_THROW(AugmentedTcEkf(cfg, earth(), test::nominal_nav(), {}, {}, diag, P0), std::invalid_argument);
  FilterConfig bad = cfg;
  bad.accel_misalignment.initial_sigma = 0.0;
  ASSERT_TRUE(bad.validate().has_value());
  EXPECT_NE(bad.validate()->find("accel_misalignment.initial_sigma must be finite and > 0 (rad)"), std::string::npos);
  EXPECT_THROW(TightlyCoupledEkf(config_for(4), earth(), test::nominal_nav(), {}, {}, cfg.initial_covariance()),
               std::invalid_argument);
}

TEST(AugmentedTcEkf, LayoutAndRefusals) {
  const FilterConfig cfg = config_for(3);
  const state::Layout l = AugmentedTcEkf::layout_of(cfg);
  EXPECT_EQ(l.size(), 23);
  EXPECT_EQ(l.offset_of("accel_scale_factor"), 17);
  EXPECT_EQ(l.offset_of("gyro_scale_factor"), 20);
  EXPECT_EQ(l.state_names()[20], "gyro_scale_factor_x");
  const AugMat P0 = AugmentedTcEkf::initial_covariance(cfg);
  EXPECT_DOUBLE_EQ(P0(17, 17), 1e-6);
  EXPECT_DOUBLE_EQ(P0(22, 22), 25e-8);
  // A P0 of the wrong size, a fast filter asked for optional states, a missing P0 sigma.
  EXPECT_THROW(AugmentedTcEkf(cfg, earth(), test::nominal_nav(), {}, {}, {}, AugMat::Identity(17, 17)),
               std::invalid_argument);
  EXPECT_THROW(TightlyCoupledEkf(cfg, earth(), test::nominal_nav(), {}, {}, cfg.initial_covariance()),
               std::invalid_argument);
  FilterConfig bad = cfg;
  bad.gyro_scale_factor.initial_sigma = 0.0;
  ASSERT_TRUE(bad.validate().has_value());
  EXPECT_NE(bad.validate()->find("gyro_scale_factor.initial_sigma"), std::string::npos);
}

}  // namespace
}  // namespace navmc::filter
