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

}  // namespace
}  // namespace navmc::mc
