#include "navmc/gnss/lsq_solution.hpp"

#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/units.hpp"

#include "gnss/gnss_test_util.hpp"

#include <Eigen/LU>
#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace navmc {
namespace {

TEST(LsqSolution, NoiseFreeSolutionIsExact) {
  GnssConfig cfg = test::quiet_config();
  cfg.clock.initial_bias = 12345.0;
  cfg.clock.initial_drift = -3.5;
  GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
  NavState rx = test::static_receiver(-33.9, 18.4, 50.0);
  rx.v_eb_e = Eigen::Vector3d(30.0, -20.0, 5.0);
  const GnssEpoch ep = sim.simulate_epoch(rx);
  ASSERT_GE(ep.sats.size(), 4u);
  const PositionSolution p = solve_position(ep.sats);
  ASSERT_EQ(p.status, LsqStatus::kOk) << to_string(p.status);
  EXPECT_LT((p.r_eb_e - rx.r_eb_e).norm(), 1e-3);
  EXPECT_NEAR(p.clock_bias, 12345.0, 1e-3);
  EXPECT_TRUE(p.dop.valid);
  EXPECT_GT(p.dop.pdop, 1.0);
  const VelocitySolution v = solve_velocity(ep.sats, p.r_eb_e);
  ASSERT_EQ(v.status, LsqStatus::kOk);
  EXPECT_LT((v.v_eb_e - rx.v_eb_e).norm(), 1e-6);
  EXPECT_NEAR(v.clock_drift, -3.5, 1e-6);
}

TEST(LsqSolution, TooFewAndSingularReportedWithoutThrowing) {
  GnssConfig cfg = test::quiet_config();
  GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
  GnssEpoch ep = sim.simulate_epoch(test::static_receiver(10.0, 20.0, 0.0));
  ASSERT_GE(ep.sats.size(), 4u);
  std::vector<SatelliteObservation> three(ep.sats.begin(), ep.sats.begin() + 3);
  PositionSolution p;
  EXPECT_NO_THROW(p = solve_position(three));
  EXPECT_EQ(p.status, LsqStatus::kTooFewSatellites);
  EXPECT_EQ(solve_velocity(three, Eigen::Vector3d(6e6, 0, 0)).status, LsqStatus::kTooFewSatellites);
  EXPECT_EQ(solve_position({}).status, LsqStatus::kTooFewSatellites);
  const std::vector<SatelliteObservation> same(5, ep.sats.front());
  EXPECT_EQ(solve_position(same).status, LsqStatus::kSingularGeometry);
}

// Same geometry (epoch 0) in every run, independent white noise per run: the LS errors must have
// covariance sigma^2 (G^T G)^-1. Per component N e_i^2-sum / P_ii ~ chi2(N) (mean known to be 0);
// the total NEES ~ chi2(4N). Two-sided bounds at 1e-4 from the chi-square quantiles.
struct CovarianceCheck {
  double ratio[4] = {0, 0, 0, 0};
  double nees = 0.0;
};

void expect_chi2(const CovarianceCheck& c, int N) {
  const boost::math::chi_squared chiN(N), chi4N(4 * N);
  const double lo = boost::math::quantile(chiN, 5e-5) / N, hi = boost::math::quantile(chiN, 1 - 5e-5) / N;
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(c.ratio[i] / N, lo) << "component " << i;
    EXPECT_LT(c.ratio[i] / N, hi) << "component " << i;
  }
  EXPECT_GT(c.nees, boost::math::quantile(chi4N, 5e-5));
  EXPECT_LT(c.nees, boost::math::quantile(chi4N, 1 - 5e-5));
  std::printf("variance ratios %.3f %.3f %.3f %.3f (bounds %.3f..%.3f), NEES/dof %.3f\n", c.ratio[0] / N,
              c.ratio[1] / N, c.ratio[2] / N, c.ratio[3] / N, lo, hi, c.nees / (4 * N));
}

TEST(LsqSolution, PositionErrorCovarianceMatchesPrediction) {
  GnssConfig cfg = test::quiet_config();
  cfg.tracking.noise_enabled = true;
  cfg.tracking.code_sigma = 3.0;
  cfg.clock.initial_bias = 500.0;
  const Constellation c = make_gps24(cfg.start_time);
  const NavState rx = test::static_receiver(52.0, 4.0, 10.0);
  const int N = 3000;
  CovarianceCheck chk;
  LsqOptions unit;
  unit.weighted = false;
  for (int run = 0; run < N; ++run) {
    GnssSimulator sim(cfg, c, 2024, static_cast<std::uint32_t>(run));
    const GnssEpoch ep = sim.simulate_epoch(rx);
    const PositionSolution p = solve_position(ep.sats, Eigen::Vector3d::Zero(), 0.0, unit);
    ASSERT_EQ(p.status, LsqStatus::kOk);
    const Eigen::Matrix4d P = 9.0 * normal_matrix(ep.sats, rx.r_eb_e, false).inverse();
    Eigen::Vector4d e;
    e << p.r_eb_e - rx.r_eb_e, p.clock_bias - 500.0;
    for (int i = 0; i < 4; ++i) chk.ratio[i] += e(i) * e(i) / P(i, i);
    chk.nees += e.dot(P.inverse() * e);
    if (run == 0) {  // weighted covariance reported by the solver equals sigma^2 (G^T G)^-1
      const PositionSolution pw = solve_position(ep.sats);
      EXPECT_LT((pw.covariance - P).norm(), 1e-6 * P.norm());
    }
  }
  expect_chi2(chk, N);
}

TEST(LsqSolution, VelocityErrorCovarianceMatchesPrediction) {
  GnssConfig cfg = test::quiet_config();
  cfg.tracking.noise_enabled = true;
  cfg.tracking.rate_sigma = 0.1;
  cfg.clock.initial_drift = 1.5;
  const Constellation c = make_gps24(cfg.start_time);
  NavState rx = test::static_receiver(-20.0, 130.0, 300.0);
  rx.v_eb_e = Eigen::Vector3d(50.0, 10.0, -3.0);
  const int N = 3000;
  CovarianceCheck chk;
  for (int run = 0; run < N; ++run) {
    GnssSimulator sim(cfg, c, 99, static_cast<std::uint32_t>(run));
    const GnssEpoch ep = sim.simulate_epoch(rx);
    const VelocitySolution v = solve_velocity(ep.sats, rx.r_eb_e);
    ASSERT_EQ(v.status, LsqStatus::kOk);
    const Eigen::Matrix4d& P = v.covariance;  // weighted: 0.1^2 (G^T G)^-1
    Eigen::Vector4d e;
    e << v.v_eb_e - rx.v_eb_e, v.clock_drift - 1.5;
    for (int i = 0; i < 4; ++i) chk.ratio[i] += e(i) * e(i) / P(i, i);
    chk.nees += e.dot(P.inverse() * e);
  }
  expect_chi2(chk, N);
}

}  // namespace
}  // namespace navmc
