// LinCov of the loosely coupled filter (tests/data/lincov-loose.toml: the built-in flight with
// its correlated GPS errors and a 3-satellite partial outage in which the filter gets no fix,
// 15-state filter fed by least-squares position/velocity fixes)
// against a seeded ensemble of N = 40 runs (ctest label `consistency`): the fix error is the
// epoch's LSQ gain applied to the slant GPS error states and the tracking noise, so the
// time-correlated range errors correlate the fix errors across epochs as in the runs. Every NED
// component's ensemble RMS lies within its chi-square band around LinCov (alpha 1 %,
// Bonferroni over epochs x 9), while the filter's own sigma (it treats the fixes as white) is
// rejected by the same test. A second case adds init = "lsq" and fixed attitude errors.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/units.hpp"

#include <cmath>
#include <string>

namespace navmc::lincov {
namespace {

constexpr double kAlpha = 0.01;
constexpr int kRuns = 40;

Scenario loose_scenario() {
  return parse_scenario_file(std::string(NAVMC_SOURCE_DIR) + "/tests/data/lincov-loose.toml");
}

TEST(LinCovLoose, EnsembleFollowsLinCovNotTheFilter) {
  const PreparedScenario prep = prepare_scenario(loose_scenario());
  ASSERT_EQ(prep.scenario.coupling, Coupling::kLoose);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  EXPECT_EQ(lc.n_states, 15);
  // The partial outage keeps 3 satellites: no fix, so the filter's sigma grows as in free inertial.
  const auto rms_h = [&](double t) {
    for (const LinCovRecord& r : lc.records)
      if (std::abs(r.t - t) < 1e-6) {
        const NedMoments m = ned_moments(r, nom.epochs[r.epoch].truth);
        return std::sqrt(m.filter(0, 0) + m.filter(1, 1));
      }
    return -1.0;
  };
  std::printf("loose: filter horizontal sigma %.3f m at 200 s, %.3f m at 230 s (3-satellite outage)\n",
              rms_h(200.0), rms_h(230.0));
  EXPECT_GT(rms_h(230.0), 3.0 * rms_h(200.0));
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("loose, ensemble vs LinCov", b);
  testing::print("loose, ensemble vs filter sigma", f);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

TEST(LinCovLoose, LsqInitAndFixedAttitudeErrorMeanAndSpread) {
  Scenario s = loose_scenario();
  s.init = InitMode::kLeastSquares;
  s.initial_error.attitude_rpy = Eigen::Vector3d(0.2, -0.2, 0.5) * units::kDeg;
  const PreparedScenario prep = prepare_scenario(s);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleMoments mc = testing::ensemble_moments(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  const testing::MomentCheck b = testing::moment_check(mc, testing::predicted_moments(lc, nom), kAlpha);
  testing::print("loose, init = lsq, fixed attitude, ensemble vs LinCov", b);
  EXPECT_EQ(b.mean_outside, 0);
  EXPECT_EQ(b.sd_outside, 0);
  EXPECT_EQ(b.exact_outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
