// `[filter] states = [...]`: the optional scale-factor blocks land in FilterConfig with matched or
// keyed models, bad keys name themselves, and the run engine runs the augmented filter.
#include <gtest/gtest.h>

#include <string>

#include "navmc/config/toml_table.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

namespace navmc {
namespace {

const std::string kSource = NAVMC_SOURCE_DIR;
const std::string kGrades = kSource + "/montecarlo/grades";

Scenario parse(const std::string& text) { return parse_scenario_string(text, "scen.toml", kGrades); }

std::string parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(s, part) EXPECT_TRUE(contains((s), (part))) << "message: \"" << (s) << "\"\nlacks: \"" << (part) << "\""

// A 40 s stationary-free short flight on white GPS with the scale-factor grade.
std::string scenario(const std::string& filter_extra, const std::string& grade = "matched-mems-scale-factor.toml") {
  return "name = \"aug\"\nseed = 7\n[imu]\nrate_hz = 100\ngrade_file = \"" + grade +
         "\"\n[trajectory]\nstart_lat_deg = 48\nstart_lon_deg = 11\nstart_height_m = 800\nspeed_mps = 80\n"
         "heading_deg = 10\n[[trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 3\nduration_s = 40\n"
         "[gnss]\ngps_rate_hz = 2\niono = false\ntropo = false\nsat_clock = false\nmultipath = false\n"
         "tracking_noise_model = \"constant\"\ncode_sigma_m = 1.0\nrate_sigma_mps = 0.05\n"
         "[filter]\ncoupling = \"tight\"\n" + filter_extra;
}

TEST(AugmentedStates, ScaleFactorsAreMatchedToTheTruthGrade) {
  const Scenario s = parse(scenario("states = [\"scale_factors\"]\n"));
  EXPECT_TRUE(s.filter.accel_scale_factor.estimated);
  EXPECT_TRUE(s.filter.gyro_scale_factor.estimated);
  EXPECT_DOUBLE_EQ(s.filter.accel_scale_factor.initial_sigma, 3000e-6);
  EXPECT_DOUBLE_EQ(s.filter.gyro_scale_factor.initial_sigma, 3000e-6);
  EXPECT_EQ(s.filter.accel_scale_factor.process.model, filter::BiasModel::kRandomConstant);
  // Without the key nothing changes.
  const Scenario plain = parse(scenario(""));
  EXPECT_FALSE(plain.filter.has_augmented_states());
}

TEST(AugmentedStates, KeysSetTheModel) {
  const Scenario s = parse(scenario(
      "states = [\"gyro_scale_factor\"]\ngyro_scale_factor_sigma_ppm = 500\n"
      "gyro_scale_factor_model = \"gauss-markov\"\ngyro_scale_factor_tau_s = 600\n"));
  EXPECT_FALSE(s.filter.accel_scale_factor.estimated);
  ASSERT_TRUE(s.filter.gyro_scale_factor.estimated);
  EXPECT_DOUBLE_EQ(s.filter.gyro_scale_factor.initial_sigma, 500e-6);
  EXPECT_EQ(s.filter.gyro_scale_factor.process.model, filter::BiasModel::kGaussMarkov);
  EXPECT_DOUBLE_EQ(s.filter.gyro_scale_factor.process.sigma, 500e-6);
  EXPECT_DOUBLE_EQ(s.filter.gyro_scale_factor.process.tau, 600.0);
}

TEST(AugmentedStates, BadKeysNameThemselves) {
  EXPECT_CONTAINS(parse_error(scenario("states = [\"scale_factor\"]\n")), "states");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"scale_factor\"]\n")), "unknown state block \"scale_factor\"");
  EXPECT_CONTAINS(parse_error(scenario("accel_scale_factor_sigma_ppm = 100\n")), "accel_scale_factor_sigma_ppm");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"scale_factors\"]\ngyro_scale_factor_model = \"gauss-markov\"\n")),
                  "gyro_scale_factor_tau_s");
  // A filter IMU without scale factors gives no matched P0: the key must be given.
  EXPECT_CONTAINS(parse_error(scenario("states = [\"accel_scale_factor\"]\n", "matched-mems.toml")),
                  "accel_scale_factor_sigma_ppm");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"scale_factors\"]\ncoupling = \"loose\"\n")), "tight");
}

TEST(AugmentedStates, MisalignmentsAreMatchedToTheTruthGradeOrKeyed) {
  const Scenario s = parse(scenario("states = [\"scale_factors\", \"misalignments\"]\n", "matched-mems-misalignment.toml"));
  ASSERT_TRUE(s.filter.accel_misalignment.estimated && s.filter.gyro_misalignment.estimated);
  EXPECT_DOUBLE_EQ(s.filter.accel_misalignment.initial_sigma, 3e-3);
  EXPECT_DOUBLE_EQ(s.filter.gyro_misalignment.initial_sigma, 3e-3);
  EXPECT_EQ(s.filter.accel_misalignment.process.model, filter::BiasModel::kRandomConstant);
  const Scenario k = parse(scenario(
      "states = [\"gyro_misalignment\"]\ngyro_misalignment_sigma_arcsec = 100\n"
      "gyro_misalignment_model = \"gauss-markov\"\ngyro_misalignment_tau_s = 900\n", "matched-mems-misalignment.toml"));
  EXPECT_FALSE(k.filter.accel_misalignment.estimated);
  ASSERT_TRUE(k.filter.gyro_misalignment.estimated);
  EXPECT_NEAR(k.filter.gyro_misalignment.initial_sigma, 100.0 / 3600.0 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_EQ(k.filter.gyro_misalignment.process.model, filter::BiasModel::kGaussMarkov);
  EXPECT_DOUBLE_EQ(k.filter.gyro_misalignment.process.tau, 900.0);
  const Scenario mrad =
      parse(scenario("states = [\"accel_misalignment\"]\naccel_misalignment_sigma_mrad = 0.5\n", "matched-mems-misalignment.toml"));
  EXPECT_DOUBLE_EQ(mrad.filter.accel_misalignment.initial_sigma, 0.5e-3);
}

TEST(AugmentedStates, BadMisalignmentKeysNameThemselves) {
  const std::string g = "matched-mems-misalignment.toml";
  EXPECT_CONTAINS(parse_error(scenario("accel_misalignment_sigma_mrad = 1\n", g)), "accel_misalignment_sigma_mrad");
  EXPECT_CONTAINS(parse_error(scenario("accel_misalignment_sigma_mrad = 1\n", g)), "needs \"accel_misalignment\"");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"misalignments\"]\ngyro_misalignment_model = \"gauss-markov\"\n", g)),
                  "gyro_misalignment_tau_s");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"misalignments\"]\ngyro_misalignment_sigma_mrad = 1\n"
                                       "gyro_misalignment_sigma_arcsec = 200\n", g)),
                  "not both");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"misalignments\"]\naccel_misalignment_sigma_mrad = -1\n", g)),
                  "accel_misalignment_sigma_mrad");
  // A filter IMU without misalignment: the P0 key is required.
  EXPECT_CONTAINS(parse_error(scenario("states = [\"gyro_misalignment\"]\n")), "gyro_misalignment_sigma_mrad");
  EXPECT_CONTAINS(parse_error(scenario("states = [\"misalignment\"]\n", g)), "known: ");
}

TEST(AugmentedStates, RunEngineRunsTheAugmentedFilter) {
  const PreparedScenario p = prepare_scenario(parse(scenario("states = [\"scale_factors\"]\n")));
  const RunResult r = run_single(p, 0);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.reason;
  EXPECT_EQ(r.n_states, 23);  // recorded: every state of the layout (17 + 2 x 3 scale factors)
  EXPECT_EQ(r.records.back().block_nees.size(), 8);
  ASSERT_FALSE(r.records.empty());
  EXPECT_GT(r.updates, 70);
  EXPECT_TRUE(std::isfinite(r.records.back().nees));
}

// The README's demonstration pair: builtin-augmented.toml is the built-in scenario but for the
// filter's optional states (and the tracking-noise R they bring).
TEST(AugmentedStates, AugmentedBuiltinDiffersOnlyInTheFilterStates) {
  const Scenario a = parse_scenario_file(kSource + "/montecarlo/scenarios/builtin-augmented.toml");
  Scenario b = default_scenario();
  EXPECT_TRUE(a.filter.range_errors.estimated && a.filter.accel_scale_factor.estimated &&
              a.filter.gyro_scale_factor.estimated);
  EXPECT_EQ(a.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
  b.name = a.name;
  b.description = a.description;
  b.filter.range_errors = a.filter.range_errors;
  b.filter.accel_scale_factor = a.filter.accel_scale_factor;
  b.filter.gyro_scale_factor = a.filter.gyro_scale_factor;
  b.filter.measurement_sigma = a.filter.measurement_sigma;
  b.source = a.source;
  EXPECT_TRUE(a == b);
}

}  // namespace
}  // namespace navmc
