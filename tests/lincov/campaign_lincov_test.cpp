// `[output] lincov = true` (ctest label `consistency`): the campaign driver stores each cell's
// LinCov prediction, and the analysis compares the ensemble with it. ci-consistency's two cells
// with 40 runs each: the matched cell's ensemble agrees with LinCov and with the filter; the
// r_scale = 0.5 cell's ensemble agrees with LinCov and rejects the filter's own sigma; the
// loosely coupled cell has its LinCov prediction too and agrees with it. A cell whose LinCov
// group has only the `unsupported` reason is "no verdict". Where LinCov predicts a mean, the
// band is the non-central one.
#include <gtest/gtest.h>

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/analysis/lincov_comparison.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/lincov/sampling_band.hpp"

#include <unistd.h>

#include <filesystem>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc {
namespace {

namespace fs = std::filesystem;

std::string campaign_text() {
  std::ifstream f(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-consistency.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  s.replace(s.find("runs = 100"), 10, "runs = 40");
  s.replace(s.find("r_scale = [1.0, 0.5]"), 20, "r_scale = [1.0, 0.5]\ncoupling = [\"tight\", \"loose\"]");
  return s + "lincov = true\ninnovations = false\n[[exclude]]\ncoupling = \"loose\"\nr_scale = 0.5\n";
}

TEST(CampaignLinCov, CellsCarryLinCovAndTheAnalysisComparesWithIt) {
  const mc::Campaign c = mc::parse_campaign_string(campaign_text(), "ci-lincov.toml",
                                                   std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns");
  ASSERT_TRUE(c.output.lincov);
  const fs::path dir = fs::temp_directory_path() / ("navmc_lincov_campaign_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  mc::RunOptions o;
  o.output_path = (dir / "c.h5").string();
  o.force = true;
  o.threads = 2;
  ASSERT_TRUE(mc::run_campaign(c, o).complete);
  const analysis::CampaignFile file(o.output_path);
  const analysis::LinCovComparison m = analysis::compare_with_lincov(file, file.cell("coupling=tight, r_scale=1"), 0.01);
  const analysis::LinCovComparison r = analysis::compare_with_lincov(file, file.cell("coupling=tight, r_scale=0.5"), 0.01);
  const analysis::LinCovComparison l = analysis::compare_with_lincov(file, file.cell("coupling=loose, r_scale=1"), 0.01);
  ASSERT_TRUE(m.present);
  ASSERT_TRUE(r.present);
  EXPECT_EQ(m.runs, 40);
  EXPECT_EQ(m.tests, 151 * 9);
  std::printf("matched: %d / %d outside vs LinCov, %d vs filter; r_scale=0.5: %d vs LinCov, %d vs filter\n", m.outside,
              m.tests, m.filter_outside, r.outside, r.filter_outside);
  EXPECT_EQ(m.outside, 0);
  EXPECT_EQ(m.filter_outside, 0);
  EXPECT_EQ(r.outside, 0);
  EXPECT_GT(r.filter_outside, 0);
  ASSERT_TRUE(l.present) << l.unsupported;
  std::printf("loose: %d / %d outside vs LinCov\n", l.outside, l.tests);
  EXPECT_EQ(l.outside, 0);
  EXPECT_TRUE(m.group && r.group && l.group);
  EXPECT_STREQ(analysis::lincov_outcome(m), "agrees");
  EXPECT_STREQ(analysis::lincov_outcome(l), "agrees");
  // summary.json's "lincov" outcome: an unsupported cell is no verdict, never agreement.
  analysis::LinCovComparison u;
  u.group = true;
  u.unsupported = "a reason";
  EXPECT_STREQ(analysis::lincov_outcome(u), "no verdict");
  EXPECT_NE(analysis::lincov_markdown(r).find("Ensemble against LinCov"), std::string::npos);
  fs::remove_all(dir);
}

// A cell LinCov cannot analyse (records at IMU steps) gets the refusal naming the key as its
// LinCov group's `unsupported` reason (no verdict), and its runs still run; a cell whose filter
// has range-error states (modelled since issue 17) gets its prediction and a verdict.
TEST(CampaignLinCov, UnsupportedCellIsNoVerdictAndTheCampaignGoesOn) {
  const auto text = [](const std::string& extra, const std::string& output) {
    return "name = \"lincov-aug\"\nseed = 3\nruns = 2\n[scenario]\nname = \"aug\"\n"
           "[scenario.imu]\ngrade_file = \"../grades/matched-mems-scale-factor.toml\"\n"
           "[scenario.trajectory]\nsource = \"segments\"\nstart_lat_deg = 52.0\nstart_lon_deg = -1.0\n"
           "start_height_m = 1000.0\nspeed_mps = 80.0\nheading_deg = 30.0\n"
           "[[scenario.trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 3.0\nduration_s = 10.0\n"
           "[scenario.filter]\ncoupling = \"tight\"\nstates = [\"range_errors\"]\n" +
           extra + "[output]\n" + output + "lincov = true\ninnovations = false\n";
  };
  const fs::path dir = fs::temp_directory_path() / ("navmc_lincov_aug_campaign_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto run = [&](const std::string& campaign_text) {
    const mc::Campaign c = mc::parse_campaign_string(campaign_text, "lincov-aug.toml",
                                                     std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns");
    mc::RunOptions o;
    o.output_path = (dir / "c.h5").string();
    o.force = true;
    o.threads = 2;
    EXPECT_TRUE(mc::run_campaign(c, o).complete);
    const analysis::CampaignFile file(o.output_path);
    EXPECT_EQ(file.cells().size(), 1u);
    return analysis::compare_with_lincov(file, file.cells().front(), 0.01);
  };
  const analysis::LinCovComparison u = run(text("[scenario.record]\nevery_n_imu_steps = 50\n", ""));
  EXPECT_TRUE(u.group);
  EXPECT_FALSE(u.present);
  EXPECT_NE(u.unsupported.find("record.every_n_imu_steps"), std::string::npos) << u.unsupported;
  EXPECT_STREQ(analysis::lincov_outcome(u), "no verdict");
  const analysis::LinCovComparison a = run(text("", "record_interval_s = 1.0\n"));
  EXPECT_TRUE(a.group);
  EXPECT_TRUE(a.present) << a.unsupported;
  EXPECT_TRUE(a.unsupported.empty());
  EXPECT_EQ(a.runs, 2);
  fs::remove_all(dir);
}

// Where LinCov predicts a mean (fixed errors), the ensemble RMS scatters far less than the
// central chi-square band of the second moment allows: the analysis must use the non-central
// band. A short campaign's LinCov group is rewritten to a constructed prediction: every value has
// LinCov RMS = ensemble RMS / 0.9 with mean 0.999 RMS. The central band (20 runs, Bonferroni
// over 99 values at alpha 0.01: about [0.5, 1.6]) contains the ratio 0.9, the non-central one
// (sd = 0.045 RMS: about [0.95, 1.05]) does not; with LinCov RMS = ensemble RMS both agree.
TEST(CampaignLinCov, NonZeroLinCovMeanUsesTheNonCentralBand) {
  const std::string text =
      "name = \"lincov-mean\"\nseed = 5\nruns = 20\n[scenario]\nname = \"mean\"\n"
      "[scenario.trajectory]\nsource = \"segments\"\nstart_lat_deg = 52.0\nstart_lon_deg = -1.0\n"
      "start_height_m = 1000.0\nspeed_mps = 80.0\nheading_deg = 30.0\n"
      "[[scenario.trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 3.0\nduration_s = 10.0\n"
      "[scenario.filter]\ncoupling = \"tight\"\n"
      "[output]\nrecord_interval_s = 1.0\nlincov = true\ninnovations = false\n";
  const mc::Campaign c = mc::parse_campaign_string(text, "lincov-mean.toml",
                                                   std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns");
  const fs::path dir = fs::temp_directory_path() / ("navmc_lincov_mean_campaign_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  mc::RunOptions o;
  o.output_path = (dir / "c.h5").string();
  o.force = true;
  o.threads = 2;
  ASSERT_TRUE(mc::run_campaign(c, o).complete);
  std::vector<double> ens;
  std::string group;
  {
    const analysis::CampaignFile file(o.output_path);
    ASSERT_EQ(file.cells().size(), 1u);
    group = file.cells().front().group + "/lincov";
    ens = file.stats(file.cells().front()).ned_rms;
  }
  const auto rewrite = [&](double ratio, double mean_fraction) {
    const mc::h5::Id f = mc::h5::open_file(o.output_path, true);
    const mc::h5::Id g = mc::h5::open_group(f, group);
    const std::vector<double> t = mc::h5::read_all_double(mc::h5::open_dataset(g, "time"));
    ASSERT_EQ(ens.size(), 9 * t.size());
    std::vector<double> rms(ens.size()), mean(ens.size()), var(ens.size());
    for (std::size_t i = 0; i < ens.size(); ++i) {
      rms[i] = ens[i] / ratio;
      mean[i] = mean_fraction * rms[i];
      var[i] = rms[i] * rms[i] - mean[i] * mean[i];
    }
    const std::vector<hsize_t> start{0, 0}, count{t.size(), 9};
    mc::h5::write(mc::h5::open_dataset(g, "ned_rms"), start, count, rms.data());
    mc::h5::write(mc::h5::open_dataset(g, "ned_mean"), start, count, mean.data());
    mc::h5::write(mc::h5::open_dataset(g, "ned_variance"), start, count, var.data());
  };
  rewrite(0.9, 0.999);
  {
    const analysis::CampaignFile file(o.output_path);
    const analysis::LinCovComparison a = analysis::compare_with_lincov(file, file.cells().front(), 0.01);
    ASSERT_TRUE(a.present);
    EXPECT_EQ(a.runs, 20);
    EXPECT_EQ(a.tests, 11 * 9);
    // The ratio is inside the central band, so only the non-central band can reject it.
    EXPECT_LT(a.band_lo, 0.9);
    EXPECT_EQ(a.non_central_tests, a.tests);
    EXPECT_EQ(a.outside, a.tests);
    EXPECT_STREQ(analysis::lincov_outcome(a), "disagrees");
    EXPECT_NE(analysis::lincov_markdown(a).find("non-central"), std::string::npos);
  }
  rewrite(1.0, 0.999);
  {
    const analysis::CampaignFile file(o.output_path);
    const analysis::LinCovComparison a = analysis::compare_with_lincov(file, file.cells().front(), 0.01);
    ASSERT_TRUE(a.present);
    EXPECT_EQ(a.non_central_tests, a.tests);
    EXPECT_EQ(a.outside, 0);
    EXPECT_STREQ(analysis::lincov_outcome(a), "agrees");
  }
  // A zero mean keeps the central band (the matched cells above).
  rewrite(0.9, 0.0);
  {
    const analysis::CampaignFile file(o.output_path);
    const analysis::LinCovComparison a = analysis::compare_with_lincov(file, file.cells().front(), 0.01);
    EXPECT_EQ(a.non_central_tests, 0);
    EXPECT_EQ(a.outside, 0);
  }
  fs::remove_all(dir);
}

// The per-value band: central for a zero mean (the ratio band times the RMS), non-central and
// narrower for a mean that dominates the RMS, deterministic [|m|, |m|] for a zero variance.
TEST(CampaignLinCov, ValueBandIsCentralOnlyForAZeroMean) {
  const lincov::RmsBand r = lincov::rms_ratio_band(20, 1e-4);
  const analysis::LinCovValueBand c = analysis::lincov_value_band(2.0, 0.0, 4.0, 20, 1e-4);
  EXPECT_FALSE(c.non_central);
  EXPECT_DOUBLE_EQ(c.lo, 2.0 * r.lo);
  EXPECT_DOUBLE_EQ(c.hi, 2.0 * r.hi);
  const analysis::LinCovValueBand n = analysis::lincov_value_band(2.0, -1.998, 4.0 - 1.998 * 1.998, 20, 1e-4);
  EXPECT_TRUE(n.non_central);
  EXPECT_GT(n.lo, 2.0 * r.lo);
  EXPECT_LT(n.hi, 2.0 * r.hi);
  EXPECT_LT(n.lo, 2.0);
  EXPECT_GT(n.hi, 2.0);
  const analysis::LinCovValueBand d = analysis::lincov_value_band(2.0, 2.0, 0.0, 20, 1e-4);
  EXPECT_TRUE(d.non_central);
  EXPECT_DOUBLE_EQ(d.lo, 2.0);
  EXPECT_DOUBLE_EQ(d.hi, 2.0);
}

}  // namespace
}  // namespace navmc
