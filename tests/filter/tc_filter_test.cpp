// Tightly coupled / loosely coupled / INS-only filters: agreement with the dense textbook
// reference, sequential == batch NIS, Joseph-form health, few-satellite behaviour and gating.

#include "navmc/filter/tightly_coupled_ekf.hpp"

#include "dense_reference_filter.hpp"
#include "filter_test_util.hpp"
#include "navmc/filter/consistency.hpp"
#include "navmc/filter/loosely_coupled_ekf.hpp"
#include "navmc/filter/tc_measurement_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>

namespace navmc::filter {
namespace {

using state::kNx;
using state::StateCov;
using state::StateVec;

const EarthModel& earth() { return EarthModel::wgs84(); }

// Constant-rate, constant-specific-force increments (measured = true + nominal biases).
ImuIncrement imu_step(double t, double dt) {
  const InertialBiases b = test::nominal_biases();
  ImuIncrement imu;
  imu.t = t;
  imu.dt = dt;
  imu.dtheta_ib_b = (Eigen::Vector3d(0.01, -0.02, 0.05) + b.b_g) * dt;
  imu.dv_ib_b = (Eigen::Vector3d(0.5, 0.2, -9.81) + b.b_a) * dt;
  return imu;
}

// max_ij |A_ij - B_ij| / sqrt(B_ii B_jj): difference in units of the standard deviations.
double scaled_cov_diff(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double worst = 0.0;
  for (int i = 0; i < A.rows(); ++i) {
    for (int j = 0; j < A.cols(); ++j) {
      worst = std::max(worst, std::abs(A(i, j) - B(i, j)) / std::sqrt(B(i, i) * B(j, j)));
    }
  }
  return worst;
}

struct Scenario {
  NavState nav_true = test::nominal_nav();
  InertialBiases b_true = test::nominal_biases();
  ClockState c_true{2500.0, 30.0};
  StateCov P0;
  NavState nav_hat;
  InertialBiases b_hat;
  ClockState c_hat;

  explicit Scenario(std::uint32_t run) {
    P0 = test::random_covariance<kNx>(test::typical_sigma(), run);
    test::boxplus(test::draw_error(P0, run), nav_true, b_true, c_true, nav_hat, b_hat, c_hat);
  }
};

TEST(TightlyCoupledEkf, MatchesDenseReference) {
  double worst_P_prop = 0.0, worst_P = 0.0, worst_dx = 0.0, worst_dx_rel = 0.0, worst_nis = 0.0;
  int n_cases = 0;
  for (double gate : {0.0, 0.9999}) {
    for (bool use_rate : {true, false}) {
      for (int n_sats = 1; n_sats <= 12; ++n_sats) {
        const std::uint32_t run = static_cast<std::uint32_t>(100 * n_sats + (use_rate ? 1 : 0));
        const Scenario s(run);
        FilterConfig cfg;
        cfg.gate_probability = gate;
        cfg.use_pseudorange_rate = use_rate;
        TightlyCoupledEkf ekf(cfg, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
        reference::DenseReferenceTc ref(cfg, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
        double t = s.nav_hat.t;
        for (int k = 0; k < 5; ++k) {
          t += 0.01;
          ekf.propagate(imu_step(t, 0.01));
          ref.propagate(imu_step(t, 0.01));
        }
        worst_P_prop = std::max(worst_P_prop, scaled_cov_diff(ekf.P(), ref.P()));
        const Eigen::MatrixXd P_prior = ref.P();
        const NavState nav_before = ekf.nav();
        const InertialBiases b_before = ekf.biases();
        const ClockState c_before = ekf.clock();
        const GnssEpoch ep = test::make_epoch(s.nav_true, s.c_true, n_sats, run);
        const UpdateResult res = ekf.update(ep);
        ASSERT_TRUE(res.performed);
        ASSERT_TRUE(res.health.ok()) << res.health.reason;
        if (gate == 0.0) {
          EXPECT_EQ(res.n_rejected, 0);
        }
        std::vector<bool> keep;
        for (const ScalarInnovation& si : res.scalars) keep.push_back(si.accepted);
        const double nis_ref = ref.update(ep, keep);

        // Production correction dx = x_before (-) x_after (feedback subtracts dx).
        const StateVec dx = estimation_error(nav_before, b_before, c_before, ekf.nav(),
                                             ekf.biases(), ekf.clock());
        const Eigen::VectorXd& dx_ref = ref.last_correction();
        for (int i = 0; i < kNx; ++i) {
          worst_dx = std::max(worst_dx, std::abs(dx(i) - dx_ref(i)) / std::sqrt(P_prior(i, i)));
        }
        const Eigen::VectorXd sig = P_prior.diagonal().cwiseSqrt();
        worst_dx_rel = std::max(worst_dx_rel, (dx - dx_ref).cwiseQuotient(sig).norm() /
                                                  dx_ref.cwiseQuotient(sig).norm());
        worst_P = std::max(worst_P, scaled_cov_diff(ekf.P(), ref.P()));
        worst_nis = std::max(worst_nis, std::abs(res.nis - nis_ref) / nis_ref);
        EXPECT_EQ(res.n_accepted + res.n_rejected, n_sats * (use_rate ? 2 : 1));
        ++n_cases;
      }
    }
  }
  std::printf("%d cases: max scaled P diff after propagation %.3e, after update %.3e; "
              "correction diff %.3e sigma, relative %.3e; NIS relative diff %.3e\n",
              n_cases, worst_P_prop, worst_P, worst_dx, worst_dx_rel, worst_nis);
  EXPECT_LT(worst_P_prop, 1e-10);
  EXPECT_LT(worst_P, 1e-9);
  EXPECT_LT(worst_dx, 1e-9);
  EXPECT_LT(worst_dx_rel, 1e-9);
  EXPECT_LT(worst_nis, 1e-9);
}

TEST(ErrorStateCore, SequentialNisEqualsBatchForLinearModel) {
  // Random linear H (m = 8 rows), diagonal R: sum of sequential normalized^2 == z^T S^-1 z and
  // the sequential P equals the batch P.
  const Scenario s(7);
  ErrorStateCore<kNx> core(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  const PhiloxStream rnd(test::kSeed, 7, NoiseSource::kGnssCode, 99);
  constexpr int m = 8;
  Eigen::Matrix<double, m, kNx> H;
  Eigen::Matrix<double, m, 1> z, r;
  const StateVec sig = test::typical_sigma();
  std::uint64_t k = 0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < kNx; ++j) H(i, j) = rnd.normal(k++) / sig(j);
    z(i) = 2.0 * rnd.normal(k++);
    r(i) = 0.5 + std::abs(rnd.normal(k++));
  }
  ASSERT_TRUE(core.begin_update());
  double nis_seq = 0.0;
  for (int i = 0; i < m; ++i) {
    const ScalarInnovation si = core.process_scalar(H.row(i), z(i), r(i));
    ASSERT_TRUE(si.accepted);
    nis_seq += si.normalized * si.normalized;
  }
  core.finish_update();  // P() is updated when the epoch ends
  const StateCov P_seq = core.P();
  const Eigen::Matrix<double, m, m> S = H * s.P0 * H.transpose() + Eigen::Matrix<double, m, m>(r.asDiagonal());
  const double nis_batch = z.dot(S.llt().solve(z));
  const Eigen::Matrix<double, kNx, m> K = s.P0 * H.transpose() * S.inverse();
  const StateCov P_batch = (StateCov::Identity() - K * H) * s.P0;
  std::printf("NIS sequential %.12f batch %.12f; scaled P diff %.3e\n", nis_seq, nis_batch,
              scaled_cov_diff(P_seq, P_batch));
  EXPECT_NEAR(nis_seq, nis_batch, 1e-10 * nis_batch);
  EXPECT_LT(scaled_cov_diff(P_seq, P_batch), 1e-9);
}

TEST(ErrorStateCore, ObservedColumnUpdateEqualsFullUpdate) {
  // Rows with non-zeros in position, velocity and clock only (the TC pattern), processed once on
  // the whole P and once on the observed columns with the deferred P(U, U) terms. 40 rows, more
  // than the deferral capacity, so the early flush is exercised too. Both must agree to rounding
  // and the masked result must be exactly symmetric.
  const Scenario s(13);
  using Core = ErrorStateCore<kNx>;
  Core full(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  Core masked = full;
  const std::uint32_t mask = Core::state_mask(state::kPos, 3) | Core::state_mask(state::kVel, 3) |
                             Core::state_mask(state::kClkBias, 2);
  const PhiloxStream rnd(test::kSeed, 13, NoiseSource::kGnssCode, 7);
  const StateVec sig = test::typical_sigma();
  ASSERT_TRUE(full.begin_update());
  ASSERT_TRUE(masked.begin_update(mask));
  std::uint64_t k = 0;
  double worst_nu = 0.0;
  for (int row = 0; row < 40; ++row) {
    StateRow h = StateRow::Zero();
    for (int j = 0; j < kNx; ++j) {
      if ((mask >> j) & 1u) h(j) = rnd.normal(k++) / sig(j);
    }
    const double z = 2.0 * rnd.normal(k++), r = 0.5 + std::abs(rnd.normal(k++));
    const ScalarInnovation a = full.process_scalar(h, z, r);
    const ScalarInnovation b = masked.process_scalar(h, z, r);
    ASSERT_EQ(a.accepted, b.accepted);
    worst_nu = std::max(worst_nu, std::abs(a.normalized - b.normalized));
  }
  full.finish_update();
  masked.finish_update();
  ASSERT_TRUE(masked.health().ok());
  const double dP = scaled_cov_diff(masked.P(), full.P());
  const double dr = (masked.nav().r_eb_e - full.nav().r_eb_e).norm();
  std::printf("masked vs full: scaled P diff %.3e, position diff %.3e m, normalized diff %.3e\n",
              dP, dr, worst_nu);
  EXPECT_LT(dP, 1e-12);
  EXPECT_LT(dr, 1e-9);
  EXPECT_LT(worst_nu, 1e-12);
  EXPECT_EQ((masked.P() - masked.P().transpose()).cwiseAbs().maxCoeff(), 0.0);
  // Against the untouched prior, the update must have changed the unobserved block (the
  // deferred terms were applied) — otherwise the comparison above could pass vacuously on P(U,U).
  const Core prior(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  EXPECT_GT(scaled_cov_diff(masked.P().block<9, 9>(state::kAtt, state::kAtt),
                            prior.P().block<9, 9>(state::kAtt, state::kAtt)),
            1e-6);

  // A row outside the mask is a programming error, reported before it touches the state.
  Core strict(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  ASSERT_TRUE(strict.begin_update(mask));
  StateRow att = StateRow::Zero();
  att(state::kAtt) = 1.0;
  EXPECT_THROW(strict.process_scalar(att, 0.1, 1.0), std::invalid_argument);
}

TEST(TightlyCoupledEkf, JosephKeepsCovarianceSymmetricPositiveDefinite) {
  // 300 epochs (30 s at 10 Hz, 100 Hz IMU), 8 satellites, very precise measurements (R tiny
  // relative to P0) to stress the update numerics.
  const Scenario s(11);
  FilterConfig cfg;
  TightlyCoupledEkf ekf(cfg, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  NavState truth = s.nav_true;
  double t = truth.t, min_eig = std::numeric_limits<double>::infinity();
  for (int epoch = 0; epoch < 300; ++epoch) {
    for (int k = 0; k < 10; ++k) {
      t += 0.01;
      ekf.propagate(imu_step(t, 0.01));
    }
    truth.t = t;
    GnssEpoch ep = test::make_epoch(truth, s.c_true, 8, static_cast<std::uint32_t>(epoch));
    for (SatelliteObservation& sat : ep.sats) {
      sat.sigma_pseudorange = 1e-3;
      sat.sigma_pseudorange_rate = 1e-5;
    }
    const UpdateResult res = ekf.update(ep);
    ASSERT_TRUE(res.health.ok()) << res.health.reason << " at epoch " << epoch;
    const StateCov& P = ekf.P();
    ASSERT_EQ((P - P.transpose()).cwiseAbs().maxCoeff(), 0.0);
    // Eigenvalues of the correlation matrix (scale-free).
    const StateVec d = P.diagonal().cwiseSqrt().cwiseInverse();
    const StateCov Corr = d.asDiagonal() * P * d.asDiagonal();
    min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<StateCov>(Corr).eigenvalues()(0));
    ASSERT_GT(P.diagonal().minCoeff(), 0.0);
  }
  std::printf("smallest eigenvalue of the correlation matrix over 300 epochs: %.3e\n", min_eig);
  EXPECT_GT(min_eig, 0.0);
}

TEST(TightlyCoupledEkf, FewSatellitesStillUpdate) {
  for (int n = 1; n <= 3; ++n) {
    const Scenario s(20 + static_cast<std::uint32_t>(n));
    FilterConfig cfg;
    TightlyCoupledEkf ekf(cfg, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
    const GnssEpoch ep = test::make_epoch(s.nav_true, s.c_true, n, 5);
    const StateCov P_before = ekf.P();
    const UpdateResult res = ekf.update(ep);
    ASSERT_TRUE(res.performed);
    EXPECT_EQ(res.n_accepted, 2 * n);
    // Observable directions: each pseudorange row h has h P h^T reduced; P never grows.
    for (const SatelliteObservation& sat : ep.sats) {
      const StateRow h = predict_satellite(sat, s.nav_hat, s.c_hat).H_pseudorange;
      const double before = h * P_before * h.transpose();
      const double after = h * ekf.P() * h.transpose();
      EXPECT_LT(after, 0.5 * before) << n << " satellites";
    }
    const Eigen::SelfAdjointEigenSolver<StateCov> es(P_before - ekf.P());
    EXPECT_GT(es.eigenvalues()(0), -1e-9 * P_before.norm()) << "P must not grow in an update";
    EXPECT_NE((ekf.nav().r_eb_e - s.nav_hat.r_eb_e).norm(), 0.0);
  }
}

// R from the observation's reported sigma, its tracking-only sigma, or an absolute configured
// sigma: each choice gives exactly the update of an observation reporting that sigma.
TEST(TightlyCoupledEkf, MeasurementSigmaSources) {
  const Scenario s(31);
  GnssEpoch reference = test::make_epoch(s.nav_true, s.c_true, 7, 6);  // reports 3 m, 0.1 m/s
  GnssEpoch uere = reference;
  for (SatelliteObservation& o : uere.sats) {
    o.sigma_pseudorange_tracking = o.sigma_pseudorange;
    o.sigma_pseudorange = 9.0;  // a UERE-like reported sigma
  }
  auto updated_P = [&](const FilterConfig& cfg, const GnssEpoch& ep) {
    TightlyCoupledEkf ekf(cfg, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
    EXPECT_TRUE(ekf.update(ep).performed);
    return StateCov(ekf.P());
  };
  const StateCov P_ref = updated_P(FilterConfig{}, reference);
  FilterConfig tracking;
  tracking.measurement_sigma = MeasurementSigma::kTracking;
  EXPECT_EQ(updated_P(tracking, uere), P_ref);
  FilterConfig absolute;
  absolute.pseudorange_sigma = 3.0;
  absolute.pseudorange_rate_sigma = 0.1;
  GnssEpoch other_rate = uere;
  for (SatelliteObservation& o : other_rate.sats) o.sigma_pseudorange_rate = 5.0;
  EXPECT_EQ(updated_P(absolute, other_rate), P_ref);
  // The receiver's sigma (the default) is a different R: the comparisons above can fail.
  EXPECT_GT((updated_P(FilterConfig{}, uere) - P_ref).norm(), 1e-6 * P_ref.norm());
  // A tracking-sigma filter refuses observations without one (zero: not reported).
  EXPECT_THROW(updated_P(tracking, reference), std::invalid_argument);
}

TEST(TightlyCoupledEkf, NoSatellitesOnlyPredicts) {
  const Scenario s(30);
  TightlyCoupledEkf ekf(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  ekf.propagate(imu_step(s.nav_hat.t + 0.01, 0.01));
  const StateCov P_before = ekf.P();
  const NavState nav_before = ekf.nav();
  GnssEpoch empty;
  empty.t = nav_before.t;
  const UpdateResult res = ekf.update(empty);
  EXPECT_FALSE(res.performed);
  EXPECT_EQ(res.n_accepted, 0);
  EXPECT_EQ(res.nis, 0.0);
  EXPECT_EQ(ekf.P(), P_before);
  EXPECT_EQ(ekf.nav().r_eb_e, nav_before.r_eb_e);
}

TEST(TightlyCoupledEkf, GateRejectsOutlierAndCountsIt) {
  const Scenario s(40);
  FilterConfig cfg;
  cfg.gate_probability = 0.999;
  TightlyCoupledEkf ekf(cfg, earth(), s.nav_true, s.b_true, s.c_true, s.P0 * 1e-2);
  EXPECT_NEAR(ekf.gate_threshold(), 10.827566170662733, 1e-9);  // chi2(1) 0.999 quantile
  GnssEpoch ep = test::make_epoch(s.nav_true, s.c_true, 8, 3, false);
  ep.sats[3].pseudorange += 100.0;
  const UpdateResult res = ekf.update(ep);
  ASSERT_TRUE(res.performed);
  EXPECT_EQ(res.n_rejected, 1);
  EXPECT_EQ(res.n_accepted, 15);
  double nis = 0.0;
  for (const ScalarInnovation& si : res.scalars) {
    const bool outlier = si.prn == ep.sats[3].prn && si.kind == MeasurementKind::kPseudorange;
    EXPECT_EQ(si.accepted, !outlier) << "prn " << si.prn;
    if (outlier) {
      EXPECT_LT(si.innovation, -90.0);  // predicted - measured
      EXPECT_GT(si.normalized * si.normalized, ekf.gate_threshold());
    } else {
      nis += si.normalized * si.normalized;
    }
  }
  EXPECT_DOUBLE_EQ(res.nis, nis);
  // With the gate off the outlier is used (and dominates the NIS).
  cfg.gate_probability = 0.0;
  TightlyCoupledEkf open(cfg, earth(), s.nav_true, s.b_true, s.c_true, s.P0 * 1e-2);
  const UpdateResult r2 = open.update(ep);
  EXPECT_EQ(r2.n_rejected, 0);
  EXPECT_GT(r2.nis, 100.0);
}

TEST(TightlyCoupledEkf, DivergenceIsReportedNotThrown) {
  const Scenario s(50);
  TightlyCoupledEkf ekf(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  ImuIncrement bad = imu_step(s.nav_hat.t + 0.01, 0.01);
  bad.dv_ib_b.x() = std::numeric_limits<double>::quiet_NaN();
  ekf.propagate(bad);
  EXPECT_EQ(ekf.health().status, FilterStatus::kNonFinite);
  EXPECT_FALSE(ekf.health().reason.empty());
  const UpdateResult res = ekf.update(test::make_epoch(s.nav_true, s.c_true, 6));
  EXPECT_FALSE(res.performed);
  EXPECT_EQ(res.health.status, FilterStatus::kNonFinite);

  ErrorStateCore<kNx> core(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  ASSERT_TRUE(core.begin_update());
  StateRow h = StateRow::Zero();
  h(0) = 1.0;
  core.process_scalar(h, 1.0, -1e9);  // negative "variance": S < 0
  EXPECT_EQ(core.health().status, FilterStatus::kNotPositiveDefinite);
}

TEST(TightlyCoupledEkf, CovarianceIntervalAccumulation) {
  // N = 10 accumulated steps vs every step, over 1 s of turning flight then one update.
  const Scenario s(60);
  FilterConfig every, accumulated;
  accumulated.covariance_interval_steps = 10;
  TightlyCoupledEkf a(every, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  TightlyCoupledEkf b(accumulated, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  double t = s.nav_hat.t;
  for (int k = 0; k < 105; ++k) {
    t += 0.01;
    a.propagate(imu_step(t, 0.01));
    b.propagate(imu_step(t, 0.01));
  }
  EXPECT_LT(b.covariance_time(), b.nav().t);  // 5 steps pending
  b.flush_covariance();
  EXPECT_EQ(b.covariance_time(), b.nav().t);
  const double d_prop = scaled_cov_diff(b.P(), a.P());
  for (int k = 0; k < 5; ++k) {
    t += 0.01;
    a.propagate(imu_step(t, 0.01));
    b.propagate(imu_step(t, 0.01));
  }
  NavState truth = s.nav_true;
  truth.t = t;
  const GnssEpoch ep = test::make_epoch(truth, s.c_true, 8, 1);
  a.update(ep);
  b.update(ep);
  EXPECT_EQ(b.covariance_time(), b.nav().t);  // update flushes
  const double d_upd = scaled_cov_diff(b.P(), a.P());
  std::printf("interval 10 vs 1: max scaled P difference after 1.05 s %.3e, after update %.3e\n",
              d_prop, d_upd);
  EXPECT_LT(d_prop, 1e-3);
  EXPECT_LT(d_upd, 1e-3);
}

TEST(LooselyCoupledEkf, UpdatesOnlyWithFourSatellitesAndMatchesBatch) {
  const Scenario s(70);
  using Cov15 = InertialStateCov;
  const Cov15 P0 = s.P0.topLeftCorner<15, 15>();
  LooselyCoupledEkf lc(FilterConfig{}, earth(), s.nav_hat, s.b_hat, P0);
  PositionVelocityFix fix;
  fix.valid = true;
  fix.n_satellites = 3;
  fix.r_eb_e = s.nav_true.r_eb_e + Eigen::Vector3d(1.0, -2.0, 0.5);
  fix.v_eb_e = s.nav_true.v_eb_e + Eigen::Vector3d(0.01, 0.02, -0.03);
  Eigen::Matrix<double, 6, 6> R = test::random_covariance<6>(
      (Eigen::Matrix<double, 6, 1>() << 3, 3, 5, 0.05, 0.05, 0.08).finished(), 70);
  fix.cov = R;
  EXPECT_FALSE(lc.update(fix).performed);
  EXPECT_EQ(lc.P(), P0);
  fix.n_satellites = 4;
  fix.valid = false;
  EXPECT_FALSE(lc.update(fix).performed);
  EXPECT_EQ(lc.P(), P0);
  fix.valid = true;
  const NavState before = lc.nav();
  const UpdateResult res = lc.update(fix);
  ASSERT_TRUE(res.performed);
  EXPECT_EQ(res.n_accepted, 6);
  // Batch with the full correlated R.
  Eigen::Matrix<double, 6, 15> H = Eigen::Matrix<double, 6, 15>::Zero();
  H.block<3, 3>(0, 0).setIdentity();
  H.block<3, 3>(3, 3).setIdentity();
  Eigen::Matrix<double, 6, 1> z;
  z << before.r_eb_e - fix.r_eb_e, before.v_eb_e - fix.v_eb_e;
  const Eigen::Matrix<double, 6, 6> S = H * P0 * H.transpose() + R;
  const Eigen::Matrix<double, 15, 6> K = P0 * H.transpose() * S.inverse();
  const Cov15 IKH = Cov15::Identity() - K * H;
  const Cov15 P_batch = IKH * P0 * IKH.transpose() + K * R * K.transpose();
  const Eigen::Matrix<double, 15, 1> dx = K * z;
  const double nis_batch = z.dot(S.llt().solve(z));
  EXPECT_LT(scaled_cov_diff(lc.P(), P_batch), 1e-9);
  EXPECT_NEAR(res.nis, nis_batch, 1e-9 * nis_batch);
  EXPECT_LT((before.r_eb_e - lc.nav().r_eb_e - dx.head<3>()).norm(), 1e-9 * dx.head<3>().norm());
  EXPECT_EQ(lc.health().status, FilterStatus::kOk);
}

TEST(InsOnlyNavigator, MatchesTightlyCoupledWithoutUpdates) {
  const Scenario s(80);
  TightlyCoupledEkf tc(FilterConfig{}, earth(), s.nav_hat, s.b_hat, s.c_hat, s.P0);
  InsOnlyNavigator ins(FilterConfig{}, earth(), s.nav_hat, s.b_hat,
                       s.P0.topLeftCorner<15, 15>());
  double t = s.nav_hat.t;
  for (int k = 0; k < 200; ++k) {
    t += 0.01;
    tc.propagate(imu_step(t, 0.01));
    ins.propagate(imu_step(t, 0.01));
  }
  EXPECT_EQ(ins.nav().r_eb_e, tc.nav().r_eb_e);
  EXPECT_EQ(ins.nav().C_b_e, tc.nav().C_b_e);
  EXPECT_LT(scaled_cov_diff(ins.P(), tc.P().topLeftCorner<15, 15>()), 1e-12);
  // Position uncertainty grows without updates (diagonal P0: no correlations to exploit).
  const FilterConfig cfg;
  InsOnlyNavigator free(cfg, earth(), s.nav_hat, s.b_hat,
                        cfg.initial_covariance().topLeftCorner<15, 15>());
  t = s.nav_hat.t;
  for (int k = 0; k < 200; ++k) {
    t += 0.01;
    free.propagate(imu_step(t, 0.01));
  }
  EXPECT_GT((free.P().block<3, 3>(0, 0).trace()),
            (cfg.initial_covariance().block<3, 3>(0, 0).trace()));
}

}  // namespace
}  // namespace navmc::filter
