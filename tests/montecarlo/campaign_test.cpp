// Campaign files: parsing, grid expansion, factor application, bad input messages.
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace navmc::mc {
namespace {

const std::string kCampaignDir = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

// Expect a ConfigError whose message contains every fragment (key or path names).
void expect_config_error(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    parse_campaign_string(text, "bad.toml", kCampaignDir);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg << " lacks " << f;
  }
}

TEST(Campaign, EveryShippedCampaignParsesAndExpands) {
  int n_files = 0;
  bool has_ci = false;
  for (const auto& entry : std::filesystem::directory_iterator(kCampaignDir)) {
    if (entry.path().extension() != ".toml") continue;
    ++n_files;
    SCOPED_TRACE(entry.path().string());
    const Campaign c = parse_campaign_file(entry.path().string());
    EXPECT_FALSE(c.cells.empty());
    EXPECT_GE(c.runs, 1u);
    for (std::size_t i = 0; i < c.cells.size(); ++i) {
      EXPECT_EQ(c.cells[i].index, static_cast<int>(i));
      EXPECT_FALSE(c.cells[i].scenario.validate().has_value());
      EXPECT_EQ(c.cells[i].scenario.seed, c.seed);  // common random numbers
    }
    preflight_campaign(c);  // outage windows inside the trajectories
    if (entry.path().filename().string().find("ci") != std::string::npos) {
      has_ci = true;
      EXPECT_EQ(c.store, StoreMode::kFull);
      for (const Cell& cell : c.cells) EXPECT_TRUE(cell.scenario.record.full_covariance);
    }
  }
  EXPECT_GE(n_files, 3);
  EXPECT_TRUE(has_ci);
}

TEST(Campaign, PaperCampaignHasThePapersThreeScenarios) {
  const Campaign c = parse_campaign_file(kCampaignDir + "/paper-scenarios.toml");
  ASSERT_EQ(c.cells.size(), 3u);
  EXPECT_EQ(c.cells[0].scenario.imu_grade, "paper-mems");
  EXPECT_TRUE(c.cells[0].scenario.gnss.outages.empty());
  ASSERT_EQ(c.cells[1].scenario.gnss.outages.size(), 1u);
  EXPECT_EQ(c.cells[1].scenario.gnss.outages[0].duration, 4.0);
  ASSERT_EQ(c.cells[2].scenario.gnss.outages.size(), 1u);
  EXPECT_GT(c.cells[2].scenario.gnss.outages[0].duration, 4.0);
  EXPECT_EQ(c.cells[2].scenario.coupling, Coupling::kTight);
  EXPECT_FALSE(c.scenario_text.empty());
}

TEST(Campaign, GridIsRowMajorWithExclusionsAndNamesOnlyVaryingFactors) {
  const Campaign c = parse_campaign_string(R"(
name = "t"
runs = 3
[grid]
imu_grade = ["tactical", "navigation"]
coupling = ["tight", "loose", "ins-only"]
outage_s = [0, 10]
outage_start_s = 100
r_scale = 2
[[exclude]]
coupling = "ins-only"
outage_s = 10
)", "t.toml", "");
  // 2 x 3 x 2 = 12, minus ins-only x 10 s for both grades = 10.
  ASSERT_EQ(c.cells.size(), 10u);
  EXPECT_EQ(c.varying_factors().size(), 3u);
  // Application order: imu_grade, outage_s (+ start), coupling, r_scale; the last varies fastest.
  EXPECT_EQ(c.cells[0].name, "imu_grade=tactical, outage_s=0, coupling=tight");
  EXPECT_EQ(c.cells[1].name, "imu_grade=tactical, outage_s=0, coupling=loose");
  EXPECT_EQ(c.cells[3].name, "imu_grade=tactical, outage_s=10, coupling=tight");
  EXPECT_EQ(c.cells[5].name, "imu_grade=navigation, outage_s=0, coupling=tight");
  for (const Cell& cell : c.cells) {
    EXPECT_EQ(cell.scenario.filter.pseudorange_variance_scale, 2.0);  // single-level factor applies
    EXPECT_EQ(cell.name.find("r_scale"), std::string::npos);           // but does not name cells
    EXPECT_FALSE(cell.scenario.coupling == Coupling::kInsOnly && !cell.scenario.gnss.outages.empty());
  }
  EXPECT_EQ(c.cells[3].scenario.gnss.outages.at(0).start, 100.0);
  EXPECT_EQ(c.cells[3].scenario.gnss.outages.at(0).duration, 10.0);
  EXPECT_TRUE(c.cells[0].scenario.gnss.outages.empty());
}

TEST(Campaign, NoGridGivesOneBaseCell) {
  const Campaign c = parse_campaign_string("name = \"x\"\nruns = 2\nseed = 5\n", "x.toml", "");
  ASSERT_EQ(c.cells.size(), 1u);
  EXPECT_EQ(c.cells[0].name, "base");
  EXPECT_EQ(c.cells[0].scenario.seed, 5u);
  // default_scenario()'s 30 s outage is kept when no outage factor is given.
  EXPECT_EQ(c.cells[0].scenario.gnss.outages.size(), default_scenario().gnss.outages.size());
}

TEST(Factors, ImuGradeSetsTruthAndRederivesTheMatchedFilter) {
  Scenario s = default_scenario();
  s.filter.process_noise_scale = 3.0;
  apply_imu_grade(s, "industrial-mems", "");
  const ImuErrorModel m = imu_grade("industrial-mems");
  EXPECT_EQ(s.imu_grade, "industrial-mems");
  EXPECT_EQ(s.imu.gyro.white_noise_density, m.gyro.white_noise_density);
  const filter::FilterConfig expect = derive_filter_config(m, s.gnss, s.filter);
  EXPECT_EQ(s.filter.gyro_arw_psd, expect.gyro_arw_psd);
  EXPECT_EQ(s.filter.accel_vrw_psd, expect.accel_vrw_psd);
  EXPECT_EQ(s.filter.process_noise_scale, 3.0);  // tuning factors survive
  EXPECT_THROW(apply_imu_grade(s, "no-such-grade", ""), ConfigError);
}

TEST(Factors, OutageKinds) {
  Scenario s = default_scenario();
  OutageSpec spec;
  spec.start = 100.0;
  spec.length = 20.0;
  spec.kind = "partial-3";
  apply_outage(s, spec);
  ASSERT_EQ(s.gnss.outages.size(), 1u);
  EXPECT_EQ(s.gnss.outages[0].kind, OutageKind::kPartial);
  EXPECT_EQ(s.gnss.outages[0].keep, 3);
  EXPECT_TRUE(s.gnss.jamming.profile.empty());

  spec.kind = "jamming";
  spec.jamming_peak_db = 45.0;
  spec.jamming_ramp = 5.0;
  apply_outage(s, spec);
  EXPECT_TRUE(s.gnss.outages.empty());
  ASSERT_EQ(s.gnss.jamming.profile.size(), 4u);
  EXPECT_EQ(s.gnss.jamming.profile[0].t, 95.0);
  EXPECT_EQ(s.gnss.jamming.profile[0].js_db, 0.0);
  EXPECT_EQ(s.gnss.jamming.profile[1].t, 100.0);
  EXPECT_EQ(s.gnss.jamming.profile[1].js_db, 45.0);
  EXPECT_EQ(s.gnss.jamming.profile[2].t, 120.0);
  EXPECT_EQ(s.gnss.jamming.profile[3].t, 125.0);
  EXPECT_FALSE(s.gnss.validate().has_value());

  spec.length = 0.0;  // no outage at all, whatever the kind
  apply_outage(s, spec);
  EXPECT_TRUE(s.gnss.outages.empty());
  EXPECT_TRUE(s.gnss.jamming.profile.empty());

  spec.kind = "partial-x";
  spec.length = 1.0;
  EXPECT_THROW(apply_outage(s, spec), ConfigError);
}

TEST(Factors, ScalesRateCouplingTrajectory) {
  Scenario s = default_scenario();
  apply_r_scale(s, 0.5);
  apply_q_scale(s, 4.0);
  apply_gps_rate(s, 5.0);
  apply_coupling(s, "loose");
  EXPECT_EQ(s.filter.pseudorange_variance_scale, 0.5);
  EXPECT_EQ(s.filter.pseudorange_rate_variance_scale, 0.5);
  EXPECT_EQ(s.filter.process_noise_scale, 4.0);
  EXPECT_EQ(s.gnss.rate_hz, 5.0);
  EXPECT_EQ(s.coupling, Coupling::kLoose);
  apply_trajectory(s, std::string(NAVMC_SOURCE_DIR) + "/data/profiles/groves_profile_1.csv", "");
  EXPECT_EQ(s.trajectory.source, TrajectorySource::kProfile);
  apply_trajectory(s, "default", "");
  EXPECT_EQ(s.trajectory.source, TrajectorySource::kSegments);
  EXPECT_THROW(apply_trajectory(s, "missing.csv", "/nonexistent"), ConfigError);
}

TEST(Campaign, RecordIntervalFollowsTheGpsRate) {
  const Campaign c = parse_campaign_string(R"(
name = "r"
runs = 1
[grid]
gps_rate_hz = [10, 2]
[output]
record_interval_s = 2.0
)", "r.toml", "");
  ASSERT_EQ(c.cells.size(), 2u);
  EXPECT_EQ(c.cells[0].scenario.record.every_n_gps_epochs, 20);
  EXPECT_EQ(c.cells[1].scenario.record.every_n_gps_epochs, 4);
  expect_config_error("name = \"r\"\nruns = 1\n[grid]\ngps_rate_hz = 10\n[output]\nrecord_interval_s = 0.15\n",
                      {"record_interval_s"});
}

TEST(CampaignErrors, MessagesNameTheKeyOrPath) {
  expect_config_error("name = \"x\"\nruns = 1\nbogus = 3\n", {"bogus", "bad.toml"});
  expect_config_error("name = \"x\"\nruns = 0\n", {"runs"});
  expect_config_error("name = \"x\"\n", {"runs"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\noutage_s = []\noutage_start_s = 1\n",
                      {"grid.outage_s", "empty"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\nwind = [1, 2]\n", {"grid.wind", "unknown factor"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\ntrajectory = [\"nope.csv\"]\n",
                      {"grid.trajectory", "nope.csv"});
  expect_config_error("name = \"x\"\nruns = 1\nscenario_file = \"missing-scenario.toml\"\n",
                      {"scenario_file", "missing-scenario.toml"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\nimu_grade = [\"tactical\", \"gold\"]\n",
                      {"grid.imu_grade", "gold"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\ncoupling = [\"tight\", \"tight\"]\n",
                      {"grid.coupling", "twice"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\noutage_kind = \"full\"\n",
                      {"grid.outage_kind", "outage_s"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\ncoupling = [\"tight\"]\n[[exclude]]\ncoupling = \"loose\"\n",
                      {"exclude", "loose"});
  expect_config_error("name = \"x\"\nruns = 1\n[grid]\ncoupling = [\"tight\"]\n[[exclude]]\ncoupling = \"tight\"\n",
                      {"every cell"});
  expect_config_error("name = \"x\"\nruns = 1\nstore = \"some\"\n", {"store"});
  expect_config_error("name = \"x\"\nruns = 1\n[output]\ncompression_level = 12\n", {"compression_level"});
  expect_config_error("name = \"x\"\nruns = 1\n[scenario]\n[scenario.imu]\ngrade = \"tactical\"\ncolour = 1\n",
                      {"colour"});
  // An outage that does not fit in the trajectory is caught before anything runs.
  const Campaign c = parse_campaign_string(
      "name = \"x\"\nruns = 1\n[grid]\noutage_s = 30\noutage_start_s = 1000\n", "late.toml", "");
  try {
    preflight_campaign(c);
    ADD_FAILURE() << "late outage accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("late.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("start_s"), std::string::npos) << e.what();
  }
}

TEST(CampaignErrors, MissingCampaignFileNamesThePath) {
  try {
    parse_campaign_file("/nonexistent/campaign.toml");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/campaign.toml"), std::string::npos);
  }
}

}  // namespace
}  // namespace navmc::mc
