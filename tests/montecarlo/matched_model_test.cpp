// The matched-model rule follows the filter's effective models: keys and grade names that restate
// the truth's models keep a cell matched; an absolute sigma, a different model or a fixed initial
// error do not.
#include "navmc/montecarlo/matched_model.hpp"

#include <gtest/gtest.h>

#include <string>

#include "navmc/run/scenario.hpp"

namespace navmc::mc {
namespace {

const std::string kDataDir = std::string(NAVMC_SOURCE_DIR) + "/tests/data";

// matched-mems truth (only modelled IMU terms), white GPS errors: the matched base case.
Scenario scenario(const std::string& filter_keys) {
  const std::string text = R"([imu]
grade_file = "matched-mems.toml"
[gnss]
iono = false
tropo = false
sat_clock = false
multipath = false
clock_initial_bias_sigma_m = 10
clock_initial_drift_sigma_mps = 0.1
[filter]
coupling = "tight"
)" + filter_keys;
  return parse_scenario_string(text, "mm.toml", kDataDir);
}

TEST(MatchedModel, KeysThatRestateTheTruthKeepTheCellMatched) {
  const MatchedModel base = matched_model(scenario(""));
  ASSERT_TRUE(base.matched) << base.reason;
  // The same grade given as the filter's grade file, and the derived values restated as keys.
  for (const char* keys : {"imu_grade = \"matched-mems.toml\"\n",
                           "accel_bias_model = \"gauss-markov\"\naccel_bias_gm_sigma_ug = 200\naccel_bias_gm_tau_s = 300\n",
                           "accel_bias_initial_sigma_ug = 200\n", "clock = \"tcxo\"\n"}) {
    const MatchedModel m = matched_model(scenario(keys));
    EXPECT_TRUE(m.matched) << keys << m.reason;
  }
}

TEST(MatchedModel, EffectiveDifferencesAreNamed) {
  struct Case {
    const char* keys;
    const char* reason;
  };
  const Case cases[] = {
      // industrial-mems has matched-mems's white noise: only its bias terms differ.
      {"imu_grade = \"industrial-mems\"\n", "bias P0 differs"},
      {"imu_grade = \"tactical\"\n", "white-noise PSD differs"},
      {"gyro_bias_model = \"random-constant\"\n", "bias process differs"},
      {"gyro_bias_initial_sigma_dph = 1\n", "bias P0 differs"},
      {"clock = \"ocxo\"\n", "clock PSDs differ"},
      {"clock_bias_initial_sigma_m = 3\n", "clock P0 differs"},
      {"pseudorange_sigma_m = 2.5\n", "pseudorange sigma fixed at 2.5 m"},
      {"[filter.initial_error]\nclock_bias_m = 5\n", "[filter.initial_error] fixes initial errors"},
  };
  for (const Case& c : cases) {
    const MatchedModel m = matched_model(scenario(c.keys));
    EXPECT_FALSE(m.matched) << c.keys;
    EXPECT_NE(m.reason.find(c.reason), std::string::npos) << c.keys << m.reason;
  }
}

// Augmented states make the corresponding truth terms modelled: realistic GPS errors with
// range-error states (R = tracking noise), truth scale factors with matched scale-factor states.
TEST(MatchedModel, AugmentedStatesModelTheirTruthTerms) {
  const std::string gnss_on = R"([imu]
grade_file = "{GRADE}"
[gnss]
clock_initial_bias_sigma_m = 10
clock_initial_drift_sigma_mps = 0.1
{GNSS}[filter]
coupling = "tight"
)";
  auto with = [&](const std::string& grade, const std::string& keys, const std::string& gnss = "") {
    std::string t = gnss_on;
    t.replace(t.find("{GRADE}"), 7, grade);
    t.replace(t.find("{GNSS}"), 6, gnss);
    return matched_model(parse_scenario_string(t + keys, "mm.toml", std::string(NAVMC_SOURCE_DIR) + "/montecarlo/grades"));
  };
  const MatchedModel white = with("matched-mems.toml", "");
  EXPECT_FALSE(white.matched);
  EXPECT_NE(white.reason.find("treated as white"), std::string::npos) << white.reason;
  const MatchedModel range = with("matched-mems.toml", "states = [\"range_errors\"]\n");
  EXPECT_TRUE(range.matched) << range.reason;
  // R from a UERE-reporting receiver counts the modelled errors twice.
  const MatchedModel uere = with("matched-mems.toml", "states = [\"range_errors\"]\nmeasurement_sigma = \"receiver\"\n",
                                 "reported_sigma = \"uere\"\n");
  EXPECT_FALSE(uere.matched);
  EXPECT_NE(uere.reason.find("R is not the tracking noise"), std::string::npos) << uere.reason;
  const MatchedModel sf17 = with("matched-mems-scale-factor.toml", "states = [\"range_errors\"]\n");
  EXPECT_FALSE(sf17.matched);
  EXPECT_NE(sf17.reason.find("accel scale factor"), std::string::npos) << sf17.reason;
  const MatchedModel sf = with("matched-mems-scale-factor.toml", "states = [\"range_errors\", \"scale_factors\"]\n");
  EXPECT_TRUE(sf.matched) << sf.reason;
  const MatchedModel sf_small =
      with("matched-mems-scale-factor.toml", "states = [\"range_errors\", \"scale_factors\"]\naccel_scale_factor_sigma_ppm = 30\n");
  EXPECT_FALSE(sf_small.matched);
  // Truth misalignments: modelled only by matched misalignment states (random constant, P0 the
  // truth's per-run sigma).
  const std::string mis = "matched-mems-misalignment.toml";
  const MatchedModel m_sf = with(mis, "states = [\"range_errors\", \"scale_factors\"]\n");
  EXPECT_FALSE(m_sf.matched);
  EXPECT_NE(m_sf.reason.find("accel misalignment"), std::string::npos) << m_sf.reason;
  EXPECT_NE(m_sf.reason.find("gyro misalignment"), std::string::npos) << m_sf.reason;
  const MatchedModel m_all = with(mis, "states = [\"range_errors\", \"scale_factors\", \"misalignments\"]\n");
  EXPECT_TRUE(m_all.matched) << m_all.reason;
  const MatchedModel m_small =
      with(mis, "states = [\"range_errors\", \"scale_factors\", \"misalignments\"]\ngyro_misalignment_sigma_mrad = 1\n");
  EXPECT_FALSE(m_small.matched);
  EXPECT_NE(m_small.reason.find("gyro misalignment"), std::string::npos) << m_small.reason;
  EXPECT_EQ(m_small.reason.find("accel misalignment"), std::string::npos) << m_small.reason;
}

}  // namespace
}  // namespace navmc::mc
