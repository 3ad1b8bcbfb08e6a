// The `[filter]` table as the filter's own stochastic model: every key lands in FilterConfig in
// SI, models that no key sets stay matched to the truth, bad combinations name their key, the
// built-in scenario is the shipped builtin.toml, and a near-zero bias P0 gives a warning.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/receiver_clock.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

const std::string kSource = NAVMC_SOURCE_DIR;
const std::string kDataDir = kSource + "/tests/data";

Scenario parse(const std::string& text) { return parse_scenario_string(text, "scen.toml", kDataDir); }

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

using filter::BiasModel;

// ---------------------------------------------------------------------------------------------
// One source of defaults

TEST(BuiltinScenario, ShippedFileEqualsDefaultScenario) {
  const Scenario file = parse_scenario_file(kSource + "/montecarlo/scenarios/builtin.toml");
  const Scenario builtin = default_scenario();
  EXPECT_TRUE(file == builtin);
  EXPECT_EQ(std::string(builtin_scenario_text()).find("[filter]") != std::string::npos, true);
  EXPECT_TRUE(builtin.warnings.empty());
}

// The equality the test above relies on sees every part of a scenario.
TEST(BuiltinScenario, EqualityDetectsAChangeInEveryPart) {
  const Scenario a = default_scenario();
  auto differs = [&](auto change) {
    Scenario b = a;
    change(b);
    return !(a == b);
  };
  EXPECT_TRUE(differs([](Scenario& s) { s.trajectory.segments.segments[3].climb_rate += 1e-12; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.imu.gyro.scale_factor(2) += 1e-12; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.gnss.outages[0].duration += 1.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.gnss.clock.oscillator.h0 *= 2.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.gnss.errors[1].tau += 1.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.filter.accel_bias.rw_psd *= 2.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.filter.initial_sigma.clock_drift *= 2.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.filter.measurement_sigma = filter::MeasurementSigma::kTracking; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.initial_error.clock_bias = 1.0; }));
  EXPECT_TRUE(differs([](Scenario& s) { s.record.full_covariance = true; }));
  EXPECT_FALSE(differs([](Scenario& s) { s.warnings.push_back("x"); }));
}

// README: "an empty file gives the library defaults: the built-in flight's trajectory, the
// tactical grade, GnssConfig's defaults (no outage, tracking sigmas) and a filter matched to the
// truth" — which is not the built-in scenario (that one is builtin.toml).
TEST(BuiltinScenario, EmptyFileGivesTheDocumentedLibraryDefaults) {
  const Scenario e = parse("");
  SegmentTrajectoryConfig flight = default_flight();
  flight.imu_rate = 100.0;
  EXPECT_TRUE(e.trajectory.segments == flight);
  EXPECT_TRUE(e.imu == imu_grade("tactical"));
  EXPECT_TRUE(e.gnss == GnssConfig{});
  EXPECT_TRUE(e.filter == derive_filter_config(e.imu, e.gnss, filter::FilterConfig{}));
  EXPECT_FALSE(e.initial_error.any());
  EXPECT_FALSE(e == default_scenario());
}

// ---------------------------------------------------------------------------------------------
// Keys of the filter's model

TEST(FilterModelKeys, NoKeyKeepsTheMatchedDerivation) {
  const Scenario s = parse("[filter]\ncoupling = \"tight\"\n");
  EXPECT_TRUE(s.filter == derive_filter_config(s.imu, s.gnss, filter::FilterConfig{}));
}

TEST(FilterModelKeys, WhiteNoiseBiasAndP0InSi) {
  const Scenario s = parse(R"([filter]
accel_velocity_random_walk_ug_per_sqrt_hz = 200
gyro_angle_random_walk_deg_per_sqrt_h = 0.02
accel_bias_model = "gauss-markov"
accel_bias_gm_sigma_ug = 50
accel_bias_gm_tau_s = 600
gyro_bias_model = "random-constant"
accel_bias_initial_sigma_ug = 1000
gyro_bias_initial_sigma_dph = 10
)");
  const filter::FilterConfig& f = s.filter;
  EXPECT_DOUBLE_EQ(f.accel_vrw_psd, std::pow(200 * units::kMicroG, 2));
  EXPECT_DOUBLE_EQ(f.gyro_arw_psd, std::pow(0.02 * units::kDegPerSqrtHour, 2));
  EXPECT_EQ(f.accel_bias.model, BiasModel::kGaussMarkov);
  EXPECT_DOUBLE_EQ(f.accel_bias.sigma, 50 * units::kMicroG);
  EXPECT_DOUBLE_EQ(f.accel_bias.tau, 600.0);
  EXPECT_EQ(f.gyro_bias.model, BiasModel::kRandomConstant);
  EXPECT_EQ(f.gyro_bias.driving_psd(), 0.0);
  EXPECT_EQ(f.gyro_bias.beta(), 0.0);
  EXPECT_DOUBLE_EQ(f.initial_sigma.accel_bias, 1000 * units::kMicroG);
  EXPECT_DOUBLE_EQ(f.initial_sigma.gyro_bias, 10 * units::kDegPerHour);
}

TEST(FilterModelKeys, GaussMarkovParametersDefaultToTheMatchedOnes) {
  // A truth with in-run GM biases: the matched model is GM; only tau is replaced.
  const std::string gm_truth = "[imu]\ngrade_file = \"matched-mems.toml\"\n";
  const Scenario m = parse(gm_truth);
  ASSERT_EQ(m.filter.gyro_bias.model, BiasModel::kGaussMarkov);
  const Scenario s = parse(gm_truth + "[filter]\ngyro_bias_gm_tau_s = 42\n");
  EXPECT_EQ(s.filter.gyro_bias.model, BiasModel::kGaussMarkov);
  EXPECT_EQ(s.filter.gyro_bias.sigma, m.filter.gyro_bias.sigma);
  EXPECT_EQ(s.filter.gyro_bias.tau, 42.0);
}

TEST(FilterModelKeys, RandomWalkKeysKeepTheirEarlierMeaning) {
  const Scenario s = parse("[filter]\naccel_bias_random_walk_ug_per_sqrt_s = 3\ngyro_bias_psd_rad2_per_s3 = 2e-12\n");
  EXPECT_EQ(s.filter.accel_bias.model, BiasModel::kRandomWalk);
  EXPECT_EQ(s.filter.accel_bias.rw_psd, (3 * units::kMicroG) * (3 * units::kMicroG));
  EXPECT_EQ(s.filter.gyro_bias.model, BiasModel::kRandomWalk);
  EXPECT_EQ(s.filter.gyro_bias.rw_psd, 2e-12);
}

TEST(FilterModelKeys, ClockAsPresetAsCoefficientsOrAsPsds) {
  const Scenario ocxo = parse("[filter]\nclock = \"ocxo\"\n");
  const ClockPsd p = clock_psd(oscillator_preset(OscillatorPreset::kOcxo));
  EXPECT_EQ(ocxo.filter.clock_sf, p.S_bias);
  EXPECT_EQ(ocxo.filter.clock_sg, p.S_drift);
  const Scenario h = parse("[filter]\nclock_h0 = 2e-21\nclock_h_minus2 = 0\n");
  EXPECT_EQ(h.filter.clock_sf, clock_psd({2e-21, 0.0}).S_bias);
  EXPECT_EQ(h.filter.clock_sg, 0.0);
  const Scenario g = parse(R"([filter]
clock_phase_psd_m2_per_s = 1
clock_freq_psd_m2_per_s3 = 1
clock_bias_initial_sigma_m = 10
clock_drift_initial_sigma_mps = 0.1
)");
  EXPECT_EQ(g.filter.clock_sf, 1.0);
  EXPECT_EQ(g.filter.clock_sg, 1.0);
  EXPECT_EQ(g.filter.initial_sigma.clock_bias, 10.0);
  EXPECT_EQ(g.filter.initial_sigma.clock_drift, 0.1);
  // The truth's clock is untouched: these are the filter's assumptions only.
  EXPECT_TRUE(g.gnss.clock == GnssConfig{}.clock);
}

TEST(FilterModelKeys, MeasurementSigmas) {
  const Scenario s = parse("[filter]\nmeasurement_sigma = \"tracking\"\npseudorange_sigma_m = 2.5\npseudorange_rate_sigma_mps = 0.1\n");
  EXPECT_EQ(s.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
  EXPECT_EQ(s.filter.pseudorange_sigma, 2.5);
  EXPECT_EQ(s.filter.pseudorange_rate_sigma, 0.1);
  EXPECT_EQ(parse("").filter.measurement_sigma, filter::MeasurementSigma::kReceiver);
  EXPECT_EQ(parse("").filter.pseudorange_sigma, 0.0);
}

TEST(FilterModelKeys, InitialErrorInSi) {
  const Scenario s = parse(R"([filter.initial_error]
position_ned_m = [1, -2, 3]
velocity_ned_mps = [0.1, 0.2, -0.3]
attitude_rpy_deg = [-0.05, 0.04, 1]
accel_bias_ug = [100, 0, -100]
gyro_bias_dph = [1, 2, 3]
clock_bias_m = 10
clock_drift_mps = -0.1
)");
  const InitialErrorSpec& e = s.initial_error;
  ASSERT_TRUE(e.any());
  EXPECT_EQ(*e.position_ned, Eigen::Vector3d(1, -2, 3));
  EXPECT_EQ(*e.velocity_ned, Eigen::Vector3d(0.1, 0.2, -0.3));
  EXPECT_FALSE(e.attitude_ned.has_value());
  EXPECT_TRUE(e.attitude_rpy->isApprox(Eigen::Vector3d(-0.05, 0.04, 1) * units::kDeg));
  EXPECT_TRUE(e.accel_bias->isApprox(Eigen::Vector3d(100, 0, -100) * units::kMicroG));
  EXPECT_TRUE(e.gyro_bias->isApprox(Eigen::Vector3d(1, 2, 3) * units::kDegPerHour));
  EXPECT_EQ(*e.clock_bias, 10.0);
  EXPECT_EQ(*e.clock_drift, -0.1);
  EXPECT_FALSE(parse("").initial_error.any());
}

TEST(FilterModelKeys, ImuGradeAcceptsAGradeFile) {
  const Scenario s = parse("[filter]\nimu_grade = \"matched-mems.toml\"\n");
  EXPECT_EQ(s.filter_imu_grade, kDataDir + "/matched-mems.toml");
  const ImuErrorModel m = load_imu_grade_file(kDataDir + "/matched-mems.toml");
  EXPECT_TRUE(s.filter == derive_filter_config(m, s.gnss, filter::FilterConfig{}));
  EXPECT_TRUE(filter_imu_model(s) == m);
  EXPECT_CONTAINS(parse_error("[filter]\nimu_grade = \"missing.toml\"\n"), "filter.imu_grade");
  EXPECT_CONTAINS(parse_error("[filter]\nimu_grade = \"missing.toml\"\n"), "not found");
  EXPECT_CONTAINS(parse_error("[filter]\nimu_grade = \"no-such-grade\"\n"), "filter.imu_grade");
}

struct BadKey {
  const char* text;
  const char* key;   // the key the message must name
  const char* what;  // and a part of the reason
};

TEST(FilterModelKeys, BadCombinationsNameTheirKey) {
  const BadKey cases[] = {
      {"[filter]\ngyro_bias_model = \"random-constant\"\ngyro_bias_gm_tau_s = 10\n", "filter.gyro_bias_model", "no parameters"},
      {"[filter]\naccel_bias_model = \"gauss-markov\"\naccel_bias_psd_m2_per_s5 = 1e-7\n", "accel_bias_psd_m2_per_s5", "random-walk parameter"},
      {"[filter]\naccel_bias_model = \"random-walk\"\naccel_bias_gm_sigma_ug = 1\n", "accel_bias_gm_sigma_ug", "Gauss-Markov"},
      {"[filter]\naccel_bias_random_walk_ug_per_sqrt_s = 1\naccel_bias_psd_m2_per_s5 = 1e-7\n", "accel_bias_psd_m2_per_s5", "not both"},
      {"[imu]\ngrade_file = \"matched-mems.toml\"\n[filter]\naccel_bias_model = \"random-walk\"\n",
       "accel_bias_random_walk_ug_per_sqrt_s", "missing"},
      {"[filter]\naccel_bias_model = \"pink\"\n", "filter.accel_bias_model", "random-constant"},
      {"[filter]\nclock = \"ocxo\"\nclock_phase_psd_m2_per_s = 1\n", "clock_phase_psd_m2_per_s", "not both"},
      {"[filter]\nmeasurement_sigma = \"uere\"\n", "filter.measurement_sigma", "tracking"},
      {"[filter]\npseudorange_sigma_m = -1\n", "filter.pseudorange_sigma_m", "> 0"},
      {"[filter]\ngyro_bias_initial_sigma_dph = 0\n", "filter.gyro_bias_initial_sigma_dph", "> 0"},
      {"[filter.initial_error]\nposition_ned_m = [1, 2]\n", "filter.initial_error.position_ned_m", "3 numbers"},
      {"[filter.initial_error]\nattitude_ned_deg = [0, 0, 1]\nattitude_rpy_deg = [0, 0, 1]\n", "attitude_rpy_deg", "not both"},
      {"[filter.initial_error]\nbogus = 1\n", "filter.initial_error.bogus", ""},
  };
  for (const BadKey& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string m = parse_error(c.text);
    EXPECT_CONTAINS(m, c.key);
    EXPECT_CONTAINS(m, c.what);
    EXPECT_CONTAINS(m, "scen.toml:");
  }
}

// ---------------------------------------------------------------------------------------------
// Near-zero bias P0

TEST(FilterModelWarnings, NearZeroBiasP0IsReported) {
  const Scenario s = parse("[imu]\ngrade_file = \"fixed-bias-only.toml\"\n");
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_CONTAINS(s.warnings[0], "accelerometer bias P0");
  EXPECT_CONTAINS(s.warnings[0], "accel_bias_initial_sigma_ug");
  EXPECT_CONTAINS(s.warnings[1], "gyro bias P0");
  EXPECT_TRUE(scenario_warnings(s) == s.warnings);
  // Giving the P0 (or a filter grade with a bias distribution) clears it; INS-only never warns.
  EXPECT_TRUE(parse("[imu]\ngrade_file = \"fixed-bias-only.toml\"\n[filter]\naccel_bias_initial_sigma_ug = 300\n"
                    "gyro_bias_initial_sigma_dph = 1\n").warnings.empty());
  EXPECT_TRUE(parse("[imu]\ngrade_file = \"fixed-bias-only.toml\"\n[filter]\nimu_grade = \"tactical\"\n").warnings.empty());
  EXPECT_TRUE(parse("[imu]\ngrade_file = \"fixed-bias-only.toml\"\n[filter]\ncoupling = \"ins-only\"\n").warnings.empty());
  EXPECT_TRUE(parse("").warnings.empty());
}

}  // namespace
}  // namespace navmc

namespace navmc {
namespace {

// The Groves demo is written with direct keys: spot-check that each maps where its comment says.
TEST(GrovesDemo10, DirectKeysGiveGrovesTuning) {
  const Scenario s = parse_scenario_file(kSource + "/montecarlo/scenarios/groves-demo10.toml");
  EXPECT_EQ(s.gnss.rate_hz, 2.0);
  EXPECT_EQ(s.gnss.constellation.walker.n_satellites, 30);
  EXPECT_EQ(s.filter.pseudorange_sigma, 2.5);
  EXPECT_EQ(s.filter.pseudorange_rate_sigma, 0.1);
  EXPECT_DOUBLE_EQ(s.filter.accel_vrw_psd, std::pow(200 * units::kMicroG, 2));
  EXPECT_EQ(s.filter.accel_bias.rw_psd, 1e-7);
  EXPECT_EQ(s.filter.gyro_bias.rw_psd, 2e-12);
  EXPECT_EQ(s.filter.clock_sf, 1.0);
  EXPECT_EQ(s.filter.clock_sg, 1.0);
  EXPECT_DOUBLE_EQ(s.filter.initial_sigma.accel_bias, 1000 * units::kMicroG);
  EXPECT_DOUBLE_EQ(s.filter.initial_sigma.gyro_bias, 10 * units::kDegPerHour);
  EXPECT_EQ(s.filter.initial_sigma.position, 10.0);
  EXPECT_EQ(*s.initial_error.position_ned, Eigen::Vector3d(4, 2, 3));
  EXPECT_TRUE(s.initial_error.attitude_ned->isApprox(Eigen::Vector3d(-0.05, 0.04, 1) * units::kDeg));
  EXPECT_TRUE(s.warnings.empty());
}

}  // namespace
}  // namespace navmc
