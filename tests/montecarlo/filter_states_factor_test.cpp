// The `filter_states` campaign factor: the same filter as `[filter] states` in a scenario, level
// names checked when the campaign is read, one place for the states.
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <gtest/gtest.h>

#include <string>

namespace navmc::mc {
namespace {

const std::string kCampaignDir = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

// A campaign on the scale-factor grade with the built-in GPS error sources (iono etc. on).
std::string campaign(const std::string& grid, const std::string& filter_extra = "") {
  return "name = \"t\"\nruns = 2\n[scenario]\n[scenario.imu]\ngrade_file = "
         "\"../grades/matched-mems-scale-factor.toml\"\n[scenario.filter]\ncoupling = \"tight\"\n" +
         filter_extra + "[grid]\n" + grid + "\n";
}

std::string error_of(const std::string& text) {
  try {
    parse_campaign_string(text, "bad.toml", kCampaignDir);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FilterStatesFactor, EqualsTheScenarioStatesKey) {
  const Campaign grid = parse_campaign_string(
      campaign("filter_states = [\"none\", \"range_errors+scale_factors\", \"gyro_scale_factor\"]"),
      "grid.toml", kCampaignDir);
  ASSERT_EQ(grid.cells.size(), 3u);
  const Campaign plain = parse_campaign_string(campaign(""), "plain.toml", kCampaignDir);
  const Campaign both = parse_campaign_string(
      campaign("", "states = [\"range_errors\", \"scale_factors\"]\n"), "both.toml", kCampaignDir);
  const Campaign gyro = parse_campaign_string(
      campaign("", "states = [\"gyro_scale_factor\"]\n"), "gyro.toml", kCampaignDir);
  EXPECT_EQ(grid.cells[0].name, "filter_states=none");
  EXPECT_TRUE(grid.cells[0].scenario.filter == plain.cells[0].scenario.filter);
  EXPECT_FALSE(grid.cells[0].scenario.filter.has_augmented_states());
  EXPECT_EQ(grid.cells[1].name, "filter_states=range_errors+scale_factors");
  EXPECT_TRUE(grid.cells[1].scenario.filter == both.cells[0].scenario.filter);
  EXPECT_TRUE(grid.cells[1].scenario.filter.range_errors.estimated);
  EXPECT_EQ(grid.cells[1].scenario.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
  EXPECT_DOUBLE_EQ(grid.cells[1].scenario.filter.accel_scale_factor.initial_sigma, 3000e-6);
  EXPECT_TRUE(grid.cells[2].scenario.filter == gyro.cells[0].scenario.filter);
  EXPECT_FALSE(grid.cells[2].scenario.filter.accel_scale_factor.estimated);
  EXPECT_TRUE(grid.cells[2].scenario.filter.gyro_scale_factor.estimated);
}

TEST(FilterStatesFactor, MisalignmentsEqualTheScenarioStatesKey) {
  std::string grid_text = campaign("filter_states = [\"scale_factors+misalignments\", \"gyro_misalignment\"]");
  std::string both_text = campaign("", "states = [\"scale_factors\", \"misalignments\"]\n");
  for (std::string* t : {&grid_text, &both_text})
    t->replace(t->find("matched-mems-scale-factor.toml"), 30, "matched-mems-misalignment.toml");
  const Campaign grid = parse_campaign_string(grid_text, "grid.toml", kCampaignDir);
  const Campaign both = parse_campaign_string(both_text, "both.toml", kCampaignDir);
  ASSERT_EQ(grid.cells.size(), 2u);
  EXPECT_TRUE(grid.cells[0].scenario.filter == both.cells[0].scenario.filter);
  EXPECT_DOUBLE_EQ(grid.cells[0].scenario.filter.accel_misalignment.initial_sigma, 3e-3);
  EXPECT_FALSE(grid.cells[1].scenario.filter.accel_misalignment.estimated);
  EXPECT_TRUE(grid.cells[1].scenario.filter.gyro_misalignment.estimated);
  // The scale-factor grade has no misalignment: the cell is named.
  const std::string msg = error_of(campaign("filter_states = [\"misalignments\"]"));
  EXPECT_NE(msg.find("no accel misalignment"), std::string::npos) << msg;
}

TEST(FilterStatesFactor, BadLevelsNameTheKey) {
  std::string msg = error_of(campaign("filter_states = [\"none\", \"range_error\"]"));
  EXPECT_NE(msg.find("filter_states"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown state block \"range_error\""), std::string::npos) << msg;
  msg = error_of(campaign("filter_states = \"scale_factors+scale_factors\""));
  EXPECT_NE(msg.find("named twice"), std::string::npos) << msg;
  msg = error_of(campaign("filter_states = \"scale_factors+\""));
  EXPECT_NE(msg.find("unknown state block \"\""), std::string::npos) << msg;
  // Two places for the states: refused, naming the factor.
  msg = error_of(campaign("filter_states = [\"none\", \"range_errors\"]", "states = [\"scale_factors\"]\n"));
  EXPECT_NE(msg.find("filter_states"), std::string::npos) << msg;
  EXPECT_NE(msg.find("one place"), std::string::npos) << msg;
}

TEST(FilterStatesFactor, ABlockWithNothingToModelNamesTheCell) {
  // matched-mems has no scale-factor error; white GPS errors leave no range-error source.
  std::string msg = error_of(
      "name = \"t\"\nruns = 2\n[scenario.imu]\ngrade_file = \"../grades/matched-mems.toml\"\n"
      "[grid]\nfilter_states = [\"none\", \"scale_factors\"]\n");
  EXPECT_NE(msg.find("cell 'filter_states=scale_factors'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no accel scale-factor error"), std::string::npos) << msg;
  msg = error_of(
      "name = \"t\"\nruns = 2\n[scenario.gnss]\niono = false\ntropo = false\nsat_clock = false\n"
      "multipath = false\n[grid]\nfilter_states = \"range_errors\"\n");
  EXPECT_NE(msg.find("no correlated error source"), std::string::npos) << msg;
  // Only the tightly coupled augmented filter has the blocks: refused when read, not per run.
  msg = error_of(campaign("coupling = [\"tight\", \"loose\"]\nfilter_states = \"scale_factors\""));
  EXPECT_NE(msg.find("cell 'coupling=loose'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("need coupling = \"tight\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace navmc::mc
