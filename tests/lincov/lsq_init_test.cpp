// LinCov with filter.init = "lsq": the initial position, velocity and clock errors are the t = 0
// least-squares fix's errors, A e with A = (G^T W G)^-1 G^T W (lsq_gain()) and e the t = 0
// pseudorange errors (slant GPS error states, tracking noise) and rate errors, so they are
// correlated with the truth GPS error states and with the noise of the t = 0 update.
//  1. lsq_gain() is the linearisation of solve_position / solve_velocity (small perturbations);
//     INS-only: the t = 0 moment is the fix covariance (G^T W G)^-1.
//  2. Built-in scenario (correlated iono, tropo, satellite clock, multipath; 17-state filter)
//     with init = "lsq": N = 40 runs, every NED component's ensemble RMS within its chi-square
//     band around LinCov (alpha 1 %, Bonferroni over epochs x 9), record every 10 s.
//  3. Matched ci-consistency cell with init = "lsq" (white errors: the fix shares the t = 0
//     noise with the first update): N = 100 runs, ensemble mean (t) and sd (chi-square) in their
//     bands around LinCov's, record every 1 s (alpha 1 % per family, Bonferroni); the same test
//     rejects LinCov of init = "truth" (P0 draws) for this ensemble.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/gnss/geometry.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/lsq_solution.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <Eigen/LU>

#include <string>

namespace navmc::lincov {
namespace {

constexpr double kAlpha = 0.01;

Scenario ci_cell() {
  const mc::Campaign c =
      mc::parse_campaign_file(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-consistency.toml");
  return c.cells[0].scenario;
}

TEST(LinCovLsqInit, GainIsTheLinearisedSolution) {
  const PreparedScenario prep = prepare_scenario(ci_cell());
  const NominalPass nom = build_nominal(prep);
  const NavState& x = nom.epochs.front().truth;
  std::vector<SatelliteObservation> obs;
  for (const NominalSatellite& s : nom.epochs.front().sats) {
    SatelliteObservation o = s.obs;
    const LineOfSight los = line_of_sight(o.r_ej_e, o.v_ej_e, x.r_eb_e, x.v_eb_e);
    o.pseudorange = los.range + 100.0;  // noise-free, 100 m receiver clock
    o.pseudorange_rate = los.range_rate + 0.5;
    obs.push_back(o);
  }
  ASSERT_GE(obs.size(), 5u);
  Eigen::Matrix<double, 4, Eigen::Dynamic> Ap, Av;
  ASSERT_TRUE(lsq_gain(obs, x.r_eb_e, false, Ap));
  ASSERT_TRUE(lsq_gain(obs, x.r_eb_e, true, Av));
  Eigen::VectorXd d(static_cast<Eigen::Index>(obs.size())), dr(d.size());
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    d(j) = 0.01 * static_cast<double>((j * 7) % 5 - 2);  // cm-level, mixed signs
    dr(j) = 0.001 * static_cast<double>((j * 3) % 4 - 1);
    obs[static_cast<std::size_t>(j)].pseudorange += d(j);
    obs[static_cast<std::size_t>(j)].pseudorange_rate += dr(j);
  }
  const PositionSolution p = solve_position(obs, Eigen::Vector3d::Zero(), 0.0, {});
  ASSERT_EQ(p.status, LsqStatus::kOk);
  // At the true position: the run solves at the fix's position, a second-order difference.
  const VelocitySolution v = solve_velocity(obs, x.r_eb_e);
  ASSERT_EQ(v.status, LsqStatus::kOk);
  const Eigen::Vector4d dp = Ap * d, dv = Av * dr;
  EXPECT_GT(dp.head<3>().norm(), 1e-3);
  EXPECT_LT((p.r_eb_e - x.r_eb_e - dp.head<3>()).norm(), 1e-6);
  EXPECT_NEAR(p.clock_bias - 100.0, dp(3), 1e-6);
  EXPECT_LT((v.v_eb_e - x.v_eb_e - dv.head<3>()).norm(), 1e-6);
  EXPECT_NEAR(v.clock_drift - 0.5, dv(3), 1e-6);
  obs.resize(3);
  EXPECT_FALSE(lsq_gain(obs, x.r_eb_e, false, Ap));
}

// INS-only with init = "lsq" and white tracking noise reported as the sigma: the t = 0 error
// moment of position/velocity is the least-squares solutions' own covariance (G^T W G)^-1.
TEST(LinCovLsqInit, InsOnlyInitialMomentIsTheFixCovariance) {
  Scenario s = ci_cell();
  s.coupling = Coupling::kInsOnly;
  s.init = InitMode::kLeastSquares;
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  ASSERT_EQ(lc.n_states, 15);
  ASSERT_DOUBLE_EQ(lc.records.front().t, 0.0);
  std::vector<SatelliteObservation> obs;
  for (const NominalSatellite& sat : nom.epochs.front().sats) obs.push_back(sat.obs);
  const Eigen::Vector3d r = nom.epochs.front().truth.r_eb_e;
  const Eigen::Matrix3d Pp = normal_matrix(obs, r, true).inverse().topLeftCorner<3, 3>();
  const Eigen::Matrix3d Pv = solve_velocity(obs, r).covariance.topLeftCorner<3, 3>();
  const Eigen::MatrixXd& C = lc.records.front().error_moment;
  const Eigen::Matrix3d Cp = C.block<3, 3>(state::kPos, state::kPos);
  const Eigen::Matrix3d Cv = C.block<3, 3>(state::kVel, state::kVel);
  const Eigen::Matrix3d Cpv = C.block<3, 3>(state::kPos, state::kVel);
  EXPECT_LT((Cp - Pp).norm(), 1e-9 * Pp.norm());
  EXPECT_LT((Cv - Pv).norm(), 1e-9 * Pv.norm());
  EXPECT_LT(Cpv.norm(), 1e-12 * Pp.norm());  // independent noises
}

TEST(LinCovLsqInit, BuiltInScenarioEnsembleRmsWithinItsBand) {
  Scenario s = default_scenario();
  s.init = InitMode::kLeastSquares;
  s.record.every_n_gps_epochs = 100;
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  ASSERT_FALSE(lincov_unsupported(prep.scenario).has_value());
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  constexpr int kRuns = 40;
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  testing::print("built-in, init = lsq, ensemble vs LinCov", b);
  EXPECT_EQ(b.outside, 0);
}

TEST(LinCovLsqInit, MatchedCellMeanAndSpreadWithinTheirBands) {
  Scenario s = ci_cell();
  s.init = InitMode::kLeastSquares;
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  constexpr int kRuns = 100;
  const testing::EnsembleMoments mc = testing::ensemble_moments(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::MomentCheck b = testing::moment_check(mc, testing::predicted_moments(lc, nom), kAlpha);
  testing::print("matched cell, init = lsq, ensemble vs LinCov", b);
  EXPECT_EQ(b.mean_outside, 0);
  EXPECT_EQ(b.sd_outside, 0);
  EXPECT_EQ(b.exact, 0);
  // Negative control: the same ensemble against LinCov of init = "truth" (errors drawn from P0).
  Scenario drawn = s;
  drawn.init = InitMode::kTruthPlusP0;
  const LinCovResult lc_drawn = run_lincov(drawn, nom);
  const testing::MomentCheck d = testing::moment_check(mc, testing::predicted_moments(lc_drawn, nom), kAlpha);
  testing::print("matched cell, init = lsq, ensemble vs LinCov of init = truth", d);
  EXPECT_GT(d.sd_outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
