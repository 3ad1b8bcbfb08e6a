// LinCov on the matched cell of montecarlo/campaigns/ci-consistency.toml (ctest label
// `consistency`): truth and filter share every stochastic model, so LinCov's true-error second
// moment equals the filter's own covariance (one quantity, computed twice), and a seeded
// ensemble of N = 100 runs has every NED RMS within its chi-square band around LinCov
// (family-wise alpha 1 %, Bonferroni over the 151 record epochs x 9 components).
// The r_scale = 0.5 cell (filter believes half the pseudorange/rate variance) is the negative
// control: there LinCov and the filter disagree, and the ensemble follows LinCov.
#include <gtest/gtest.h>

#include "lincov_test_util.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <string>

namespace navmc::lincov {
namespace {

constexpr int kRuns = 100;
constexpr double kAlpha = 0.01;

const mc::Campaign& campaign() {
  static const mc::Campaign c =
      mc::parse_campaign_file(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-consistency.toml");
  return c;
}

TEST(LinCovMatched, TrueErrorMomentEqualsFilterCovarianceAtEveryEpoch) {
  const PreparedScenario prep = prepare_scenario(campaign().cells[0].scenario);
  ASSERT_EQ(campaign().cells[0].name, "r_scale=1");
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  ASSERT_GT(lc.records.size(), 100u);
  double worst = 0.0;
  for (const LinCovRecord& r : lc.records)
    for (int i = 0; i < lc.n_states; ++i) {
      const double rms = std::sqrt(r.error_moment(i, i));
      const double sigma = std::sqrt(r.filter_covariance(i, i));
      worst = std::max(worst, std::abs(rms - sigma) / sigma);
    }
  std::printf("matched: worst |LinCov RMS - filter sigma| / sigma = %.3e over %zu epochs\n", worst,
              lc.records.size());
  EXPECT_LT(worst, 1e-6);
}

TEST(LinCovMatched, EnsembleRmsWithinItsBandAroundLinCov) {
  const PreparedScenario prep = prepare_scenario(campaign().cells[0].scenario);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size()) << "no verdict: a run failed or records differ";
  for (std::size_t k = 0; k < mc.t.size(); ++k) ASSERT_DOUBLE_EQ(mc.t[k], lc.records[k].t);
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  testing::print("matched, ensemble vs LinCov", b);
  EXPECT_EQ(b.outside, 0);
}

TEST(LinCovMatched, OverconfidentCellFollowsLinCovNotTheFilter) {
  const mc::Cell& cell = campaign().cells[1];
  ASSERT_EQ(cell.name, "r_scale=0.5");
  const PreparedScenario prep = prepare_scenario(cell.scenario);
  const NominalPass nom = build_nominal(prep);
  const LinCovResult lc = run_lincov(prep.scenario, nom);
  const testing::EnsembleRms mc = testing::ensemble_rms(prep, kRuns);
  ASSERT_EQ(mc.t.size(), lc.records.size());
  const testing::BandCheck b = testing::band_check(mc, testing::predicted_rms(lc, nom, false), kAlpha);
  const testing::BandCheck f = testing::band_check(mc, testing::predicted_rms(lc, nom, true), kAlpha);
  testing::print("r_scale=0.5, ensemble vs LinCov", b);
  testing::print("r_scale=0.5, ensemble vs filter sigma", f);
  EXPECT_EQ(b.outside, 0);
  EXPECT_GT(f.outside, 0);
}

}  // namespace
}  // namespace navmc::lincov
