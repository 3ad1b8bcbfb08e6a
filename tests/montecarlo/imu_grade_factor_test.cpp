// The imu_grade campaign factor against a base scenario with a [filter] table: keys set there win
// over what the factor derives, every other filter model stays matched to the cell's truth grade.
// Oracle: the cell's filter equals that of the same scenario parsed with the cell's grade as its
// own [imu] grade; each family also checks its own values, so the oracle cannot hide a key that
// both paths drop.
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/units.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace navmc::mc {
namespace {

const std::string kCampaignDir = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";
const std::vector<std::string> kCellGrades = {"navigation", "consumer-mems"};

std::string campaign(const std::string& truth_grade, const std::string& filter_keys, bool with_factor) {
  return "name = \"g\"\nruns = 2\n[scenario]\n[scenario.imu]\ngrade = \"" + truth_grade + "\"\n[scenario.filter]\n" +
         filter_keys + (with_factor ? "[grid]\nimu_grade = [\"navigation\", \"consumer-mems\"]\n" : "");
}

struct Cells {
  std::vector<Scenario> factor;  // cell scenarios of the imu_grade factor (base grade tactical)
  std::vector<Scenario> direct;  // the same scenario parsed with the cell's grade in [imu]
  Scenario base;                 // the base scenario (tactical) on its own
};

Cells cells(const std::string& filter_keys) {
  Cells out;
  const Campaign c = parse_campaign_string(campaign("tactical", filter_keys, true), "grade.toml", kCampaignDir);
  EXPECT_EQ(c.cells.size(), kCellGrades.size());
  for (const Cell& cell : c.cells) out.factor.push_back(cell.scenario);
  for (const std::string& g : kCellGrades)
    out.direct.push_back(
        parse_campaign_string(campaign(g, filter_keys, false), "direct.toml", kCampaignDir).cells.at(0).scenario);
  out.base = parse_campaign_string(campaign("tactical", filter_keys, false), "base.toml", kCampaignDir).cells.at(0).scenario;
  return out;
}

void expect_as_if_parsed(const Cells& c) {
  ASSERT_EQ(c.factor.size(), c.direct.size());
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    SCOPED_TRACE(kCellGrades[i]);
    EXPECT_EQ(c.factor[i].imu_grade, kCellGrades[i]);
    EXPECT_TRUE(c.factor[i].filter == c.direct[i].filter);
    EXPECT_EQ(c.factor[i].filter_imu_grade, c.direct[i].filter_imu_grade);
    EXPECT_TRUE(c.factor[i].initial_error == c.direct[i].initial_error);
    EXPECT_EQ(c.factor[i].coupling, c.direct[i].coupling);
    EXPECT_EQ(c.factor[i].init, c.direct[i].init);
  }
}

double sq(double x) { return x * x; }

TEST(ImuGradeFactor, WithoutFilterKeysTheFilterIsMatchedToEachCellsGrade) {
  const Cells c = cells("");
  expect_as_if_parsed(c);
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    const ImuErrorModel m = imu_grade(kCellGrades[i]);
    const filter::FilterConfig f = derive_filter_config(m, c.factor[i].gnss, filter::FilterConfig{});
    EXPECT_TRUE(c.factor[i].filter == f) << kCellGrades[i];
  }
}

TEST(ImuGradeFactor, OnTheBuiltInScenarioEveryModelFollowsTheCellsGrade) {
  // builtin.toml's [filter] sets Groves' random-walk bias tuning for its tactical truth: a
  // default, not the user's choice, so a grade sweep on it stays matched per grade.
  const Campaign c = parse_campaign_string("name = \"g\"\nruns = 2\n[grid]\nimu_grade = [\"navigation\", "
                                           "\"consumer-mems\"]\n", "builtin-sweep.toml", kCampaignDir);
  ASSERT_EQ(c.cells.size(), kCellGrades.size());
  EXPECT_EQ(default_scenario().filter.accel_bias.model, filter::BiasModel::kRandomWalk);
  for (std::size_t i = 0; i < c.cells.size(); ++i) {
    const Scenario& s = c.cells[i].scenario;
    const filter::FilterConfig f = derive_filter_config(imu_grade(kCellGrades[i]), s.gnss, default_scenario().filter);
    EXPECT_TRUE(s.filter == f) << kCellGrades[i];
    EXPECT_EQ(s.filter.accel_bias.model, filter::BiasModel::kGaussMarkov) << kCellGrades[i];
    EXPECT_DOUBLE_EQ(s.filter.initial_sigma.position, default_scenario().filter.initial_sigma.position);
  }
}

TEST(ImuGradeFactor, ExplicitImuNoisePsdKeysWin) {
  const Cells c = cells("accel_velocity_random_walk_ug_per_sqrt_hz = 50\n");
  expect_as_if_parsed(c);
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    EXPECT_DOUBLE_EQ(c.factor[i].filter.accel_vrw_psd, sq(50 * units::kMicroG)) << kCellGrades[i];
    // The key not given follows the cell's truth.
    EXPECT_EQ(c.factor[i].filter.gyro_arw_psd,
              derive_filter_config(imu_grade(kCellGrades[i]), c.factor[i].gnss, {}).gyro_arw_psd);
    EXPECT_NE(c.factor[i].filter.gyro_arw_psd, c.base.filter.gyro_arw_psd);
  }
}

TEST(ImuGradeFactor, ExplicitBiasModelKeysWin) {
  const Cells c = cells(
      "gyro_bias_model = \"random-walk\"\ngyro_bias_random_walk_dph_per_sqrt_s = 0.01\n"
      "accel_bias_gm_sigma_ug = 70\naccel_bias_gm_tau_s = 45\n");
  expect_as_if_parsed(c);
  for (const Scenario& s : c.factor) {
    EXPECT_EQ(s.filter.gyro_bias.model, filter::BiasModel::kRandomWalk);
    EXPECT_DOUBLE_EQ(s.filter.gyro_bias.rw_psd, sq(0.01 * units::kDegPerHour));
    EXPECT_EQ(s.filter.accel_bias.model, filter::BiasModel::kGaussMarkov);
    EXPECT_DOUBLE_EQ(s.filter.accel_bias.sigma, 70 * units::kMicroG);
    EXPECT_DOUBLE_EQ(s.filter.accel_bias.tau, 45.0);
  }
}

TEST(ImuGradeFactor, ExplicitBiasP0KeysWin) {
  const Cells c = cells("accel_bias_initial_sigma_ug = 123\n");
  expect_as_if_parsed(c);
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    EXPECT_DOUBLE_EQ(c.factor[i].filter.initial_sigma.accel_bias, 123 * units::kMicroG);
    EXPECT_EQ(c.factor[i].filter.initial_sigma.gyro_bias,
              derive_filter_config(imu_grade(kCellGrades[i]), c.factor[i].gnss, {}).initial_sigma.gyro_bias);
  }
}

TEST(ImuGradeFactor, ExplicitClockKeysWin) {
  const Cells plain = cells("");
  const Cells c = cells("clock = \"rubidium\"\nclock_bias_initial_sigma_m = 7\n");
  expect_as_if_parsed(c);
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    EXPECT_DOUBLE_EQ(c.factor[i].filter.clock_sf, c.base.filter.clock_sf);
    EXPECT_NE(c.factor[i].filter.clock_sf, plain.factor[i].filter.clock_sf);  // the key changes it
    EXPECT_DOUBLE_EQ(c.factor[i].filter.initial_sigma.clock_bias, 7.0);
  }
}

TEST(ImuGradeFactor, TuningAndMeasurementKeysWin) {
  const Cells c = cells(
      "position_sigma_m = 4\nvelocity_sigma_mps = 0.2\nattitude_sigma_deg = 0.3\nprocess_noise_scale = 2\n"
      "pseudorange_variance_scale = 3\ngate_probability = 0.999\nmeasurement_sigma = \"tracking\"\n"
      "pseudorange_sigma_m = 2.5\ncovariance_interval_steps = 2\n");
  expect_as_if_parsed(c);
  for (const Scenario& s : c.factor) {
    EXPECT_DOUBLE_EQ(s.filter.initial_sigma.position, 4.0);
    EXPECT_DOUBLE_EQ(s.filter.initial_sigma.velocity, 0.2);
    EXPECT_DOUBLE_EQ(s.filter.initial_sigma.attitude, 0.3 * units::kDeg);
    EXPECT_DOUBLE_EQ(s.filter.process_noise_scale, 2.0);
    EXPECT_DOUBLE_EQ(s.filter.pseudorange_variance_scale, 3.0);
    EXPECT_DOUBLE_EQ(s.filter.gate_probability, 0.999);
    EXPECT_EQ(s.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
    EXPECT_DOUBLE_EQ(s.filter.pseudorange_sigma, 2.5);
    EXPECT_EQ(s.filter.covariance_interval_steps, 2);
  }
}

TEST(ImuGradeFactor, ScaleFactorStatesStayAndTheirP0FollowsTheCellsGradeUnlessGiven) {
  const Cells c = cells("states = [\"scale_factors\"]\naccel_scale_factor_sigma_ppm = 900\n");
  expect_as_if_parsed(c);
  // navigation 7 ppm, consumer-mems 31000 ppm gyro scale factor; the base (tactical) has 350.
  const std::vector<double> gyro_ppm = {7.0, 31000.0};
  for (std::size_t i = 0; i < c.factor.size(); ++i) {
    const filter::FilterConfig& f = c.factor[i].filter;
    EXPECT_TRUE(f.accel_scale_factor.estimated);
    EXPECT_TRUE(f.gyro_scale_factor.estimated);
    EXPECT_DOUBLE_EQ(f.accel_scale_factor.initial_sigma, 900e-6);
    EXPECT_NEAR(f.gyro_scale_factor.initial_sigma, gyro_ppm[i] * 1e-6, 1e-12) << kCellGrades[i];
  }
  EXPECT_NEAR(c.base.filter.gyro_scale_factor.initial_sigma, 350e-6, 1e-12);
}

TEST(ImuGradeFactor, ScaleFactorStatesOnAGradeWithoutScaleFactorErrorsAreRefusedNamingTheCell) {
  // industrial-mems has no scale-factor error, so no matched P0 exists (the base's 520 ppm was
  // kept before); the same message as a scenario with that grade, plus the cell.
  const std::string text = "name = \"g\"\nruns = 2\n[scenario.filter]\nstates = [\"scale_factors\"]\n"
                           "[grid]\nimu_grade = [\"tactical\", \"industrial-mems\"]\n";
  std::string message;
  try {
    parse_campaign_string(text, "sf.toml", kCampaignDir);
  } catch (const ConfigError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cell 'imu_grade=industrial-mems'"), std::string::npos) << message;
  EXPECT_NE(message.find("sf.toml:4: key 'scenario.filter.states'"), std::string::npos) << message;
  EXPECT_NE(message.find("no accel scale-factor error"), std::string::npos) << message;
}

TEST(ImuGradeFactor, RangeErrorStatesStay) {
  const Cells c = cells("states = [\"range_errors\"]\nrange_error_hold_s = 2\n");
  expect_as_if_parsed(c);
  for (const Scenario& s : c.factor) {
    EXPECT_TRUE(s.filter.range_errors.estimated);
    EXPECT_DOUBLE_EQ(s.filter.range_errors.hold_s, 2.0);
    EXPECT_EQ(s.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
  }
}

TEST(ImuGradeFactor, AFilterGradeKeepsTheFilterOnThatGrade) {
  // A deliberate mismatch: the filter stays on industrial-mems whatever the cell's truth.
  const Cells c = cells("imu_grade = \"industrial-mems\"\n");
  expect_as_if_parsed(c);
  const filter::FilterConfig f = derive_filter_config(imu_grade("industrial-mems"), c.base.gnss, {});
  for (const Scenario& s : c.factor) {
    EXPECT_EQ(s.filter_imu_grade, "industrial-mems");
    EXPECT_TRUE(s.filter == f);
  }
}

TEST(ImuGradeFactor, InitialErrorAndInitStay) {
  const Cells c = cells("init = \"lsq\"\n[scenario.filter.initial_error]\nposition_ned_m = [1, 2, 3]\n");
  expect_as_if_parsed(c);
  for (const Scenario& s : c.factor) {
    EXPECT_EQ(s.init, InitMode::kLeastSquares);
    ASSERT_TRUE(s.initial_error.position_ned.has_value());
    EXPECT_EQ(*s.initial_error.position_ned, Eigen::Vector3d(1, 2, 3));
  }
}

}  // namespace
}  // namespace navmc::mc
