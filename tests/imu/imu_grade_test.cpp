#include "navmc/imu/imu_grade.hpp"

#include "navmc/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace navmc {
namespace {

TEST(ImuGrade, CatalogueNames) {
  const std::vector<std::string> names = imu_grade_names();
  const std::vector<std::string> expected = {"paper-mems", "consumer-mems", "industrial-mems",
                                             "tactical", "navigation"};
  EXPECT_EQ(names, expected);
}

TEST(ImuGrade, EveryBuiltInGradeParsesAndValidates) {
  for (const std::string& name : imu_grade_names()) {
    const ImuGrade g = imu_grade_info(name);
    EXPECT_EQ(g.name, name);
    EXPECT_FALSE(g.provenance.empty()) << name;
    EXPECT_FALSE(g.model.validate().has_value()) << name;
    // Every grade has white noise on both sensors (all sources give it).
    EXPECT_GT(g.model.accel.white_noise_density.minCoeff(), 0.0) << name;
    EXPECT_GT(g.model.gyro.white_noise_density.minCoeff(), 0.0) << name;
  }
}

TEST(ImuGrade, PaperMemsMatchesPaperInSi) {
  const ImuErrorModel m = imu_grade("paper-mems");
  for (int i = 0; i < 3; ++i) {
    // q_a = 300 ug/sqrt(Hz) = 300 * 9.80665e-6 = 2.941995e-3 m/s^2/sqrt(Hz).
    EXPECT_NEAR(m.accel.white_noise_density[i], 2.941995e-3, 1e-12);
    // q_g = 220 (deg/h)/sqrt(Hz) = 220 * pi / 180 / 3600 = 1.066590e-3 rad/s/sqrt(Hz)
    // (= 3.667 deg/sqrt(h)).
    EXPECT_NEAR(m.gyro.white_noise_density[i], 1.0665900984e-3, 1e-12);
    EXPECT_DOUBLE_EQ(m.accel.gauss_markov_sigma[i], 0.0077);
    EXPECT_DOUBLE_EQ(m.accel.gauss_markov_tau[i], 270.0);
    // 192 deg/h = 9.308423e-4 rad/s.
    EXPECT_NEAR(m.gyro.gauss_markov_sigma[i], 9.30842267730e-4, 1e-14);
    EXPECT_DOUBLE_EQ(m.gyro.gauss_markov_tau[i], 270.0);
  }
  // The paper's q_ba = 6.62e-4 is the GM driving noise sqrt(2 sigma^2 / tau).
  EXPECT_NEAR(std::sqrt(m.accel.gauss_markov_psd()[0]), 6.62e-4, 0.01e-4);
  EXPECT_TRUE(m.accel.turn_on_bias_sigma.isZero(0.0));
  EXPECT_EQ(m.gyro.quantization, 0.0);
}

TEST(ImuGrade, TacticalMatchesGroves) {
  const ImuErrorModel m = imu_grade("tactical");
  EXPECT_NEAR(m.accel.turn_on_bias_sigma[0], 1000 * units::kMicroG, 1e-15);
  EXPECT_NEAR(m.gyro.turn_on_bias_sigma[0], 10 * units::kDegPerHour, 1e-18);
  EXPECT_NEAR(m.accel.white_noise_density[0], 100 * units::kMicroG, 1e-15);
  EXPECT_NEAR(m.gyro.white_noise_density[0], 0.01 * units::kDegPerSqrtHour, 1e-18);
  EXPECT_DOUBLE_EQ(m.accel.quantization, 1e-4);
  EXPECT_DOUBLE_EQ(m.gyro.quantization, 2e-6);
  EXPECT_NEAR(m.gyro_g_sensitivity_sigma,
              1.1 * units::kDegPerHour / units::kStandardGravity, 1e-20);
}

TEST(ImuGrade, UnknownGradeListsKnownNames) {
  try {
    imu_grade("military");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("military"), std::string::npos) << msg;
    for (const std::string& n : imu_grade_names()) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

/// Parse `text` and expect a ConfigError whose message contains every string in `words`.
void expect_error(const std::string& text, std::initializer_list<const char*> words) {
  try {
    parse_imu_grade(TomlTable::parse_string(text, "grade.toml"));
    FAIL() << "no exception for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const char* w : words) EXPECT_NE(msg.find(w), std::string::npos) << msg << " / " << w;
  }
}

TEST(ImuGrade, BadValuesNameKeyLineAndUnit) {
  // Negative sigma: key, file, line (line 4) and unit.
  expect_error("name = \"x\"\n\n[accel]\nturn_on_bias_sigma_ug = -5\n",
               {"grade.toml:4", "accel.turn_on_bias_sigma_ug", ">= 0", "ug"});
  // tau <= 0.
  expect_error("name = \"x\"\n[gyro]\nbias_instability_sigma_dph = 1\nbias_instability_tau_s = 0\n",
               {"grade.toml:4", "gyro.bias_instability_tau_s", "> 0", "(s)"});
  // Unknown key.
  expect_error("name = \"x\"\n[accel]\nbogus = 1\n", {"grade.toml:3", "accel.bogus", "unknown key",
                                                       "turn_on_bias_sigma_ug (ug)"});
  // Known quantity, unknown unit suffix: the message lists the accepted spellings.
  expect_error("name = \"x\"\n[gyro]\nangle_random_walk_deg_per_h = 1\n",
               {"grade.toml:3", "gyro.angle_random_walk_deg_per_h", "unit suffix",
                "angle_random_walk_deg_per_sqrt_h (deg/sqrt(h))",
                "angle_random_walk_dph_per_sqrt_hz ((deg/h)/sqrt(Hz))"});
  // Unknown top-level key.
  expect_error("name = \"x\"\ncolour = 1\n", {"grade.toml:2", "colour", "unknown key"});
  // Two spellings of one quantity.
  expect_error(
      "name = \"x\"\n[gyro]\nangle_random_walk_deg_per_sqrt_h = 1\n"
      "angle_random_walk_dph_per_sqrt_hz = 60\n",
      {"gyro.angle_random_walk", "only one unit"});
  // Wrong type / wrong array length.
  expect_error("name = \"x\"\n[accel]\nfixed_bias_ug = \"big\"\n",
               {"grade.toml:3", "accel.fixed_bias_ug", "array of 3 numbers", "ug"});
  expect_error("name = \"x\"\n[accel]\nfixed_bias_ug = [1, 2]\n",
               {"accel.fixed_bias_ug", "got 2 numbers"});
  expect_error("name = \"x\"\n[gyro]\nquantization_rad = [1e-6, 1e-6, 1e-6]\n",
               {"gyro.quantization_rad", "expected a number", "rad per LSB"});
  // Misalignment matrix with a diagonal element.
  expect_error("name = \"x\"\n[accel]\nmisalignment_mrad = [1, 0, 0, 0, 0, 0, 0, 0, 0]\n",
               {"accel.misalignment_mrad", "diagonal", "mrad"});
  expect_error("name = \"x\"\n[gyro]\ng_sensitivity_dph_per_g = [1, 2, 3]\n",
               {"gyro.g_sensitivity_dph_per_g", "9 numbers", "(deg/h)/g"});
  // GM sigma without tau.
  expect_error("name = \"x\"\n[accel]\nbias_instability_sigma_ug = 10\n",
               {"accel.bias_instability_sigma_ug", "bias_instability_tau_s"});
  // Missing name.
  expect_error("[accel]\nturn_on_bias_sigma_ug = 1\n", {"name", "missing"});
  // Not finite (TOML allows inf).
  expect_error("name = \"x\"\n[accel]\nvelocity_random_walk_ug_per_sqrt_hz = inf\n",
               {"accel.velocity_random_walk_ug_per_sqrt_hz", "finite", "ug/sqrt(Hz)"});
}

TEST(ImuGrade, AlternativeUnitsAndPerAxisValues) {
  const std::string text = R"(
name = "custom"
[accel]
turn_on_bias_sigma_mg = [1, 2, 3]
velocity_random_walk_mps_per_sqrt_h = 0.06
bias_instability_sigma_ug = 5
bias_instability_tau_h = 1
bias_random_walk_ug_per_sqrt_h = 60
misalignment_sigma_arcsec = 3600
[gyro]
angle_random_walk_dph_per_sqrt_hz = 60
turn_on_bias_sigma_deg_per_s = 1
bias_random_walk_dph_per_sqrt_h = 60
quantization_urad = 2
g_sensitivity_dph_per_g = [1, 0, 0, 0, 1, 0, 0, 0, 1]
)";
  const ImuGrade g = parse_imu_grade_info(TomlTable::parse_string(text, "custom.toml"));
  EXPECT_EQ(g.name, "custom");
  EXPECT_EQ(g.provenance, "");
  const ImuErrorModel& m = g.model;
  EXPECT_DOUBLE_EQ(m.accel.turn_on_bias_sigma[2], 3 * units::kMilliG);
  EXPECT_DOUBLE_EQ(m.accel.white_noise_density[0], 0.001);  // 0.06 m/s/sqrt(h) = 1e-3 m/s^2/sqrt(Hz)
  EXPECT_DOUBLE_EQ(m.accel.gauss_markov_tau[1], 3600.0);
  EXPECT_DOUBLE_EQ(m.accel.bias_random_walk[0], units::kMicroG);  // 60 ug/sqrt(h) = 1 ug/sqrt(s)
  EXPECT_DOUBLE_EQ(m.accel.misalignment_sigma, units::kDeg);
  EXPECT_DOUBLE_EQ(m.gyro.white_noise_density[0], units::kDegPerSqrtHour);  // 60 dph/rtHz = 1 deg/rth
  EXPECT_DOUBLE_EQ(m.gyro.turn_on_bias_sigma[1], units::kDeg);
  EXPECT_DOUBLE_EQ(m.gyro.bias_random_walk[0], units::kDegPerHour);  // 60 (deg/h)/sqrt(h)
  EXPECT_DOUBLE_EQ(m.gyro.quantization, 2e-6);
  EXPECT_DOUBLE_EQ(m.gyro_g_sensitivity(1, 1), units::kDegPerHour / units::kStandardGravity);
  EXPECT_EQ(m.gyro_g_sensitivity(0, 1), 0.0);
}

void expect_models_close(const ImuErrorModel& a, const ImuErrorModel& b, const std::string& what) {
  // SI -> human -> SI costs at most a couple of roundings: relative 1e-14 is ample.
  auto close = [&](const auto& x, const auto& y, const char* field) {
    const double scale = std::max(x.cwiseAbs().maxCoeff(), 1e-300);
    EXPECT_LE((x - y).cwiseAbs().maxCoeff(), 1e-14 * scale) << what << " " << field;
  };
  for (const auto* s : {&a.accel, &a.gyro}) {
    const InertialSensorErrors& o = (s == &a.accel) ? b.accel : b.gyro;
    close(s->fixed_bias, o.fixed_bias, "fixed_bias");
    close(s->turn_on_bias_sigma, o.turn_on_bias_sigma, "turn_on");
    close(s->white_noise_density, o.white_noise_density, "white");
    close(s->gauss_markov_sigma, o.gauss_markov_sigma, "gm_sigma");
    close(s->gauss_markov_tau, o.gauss_markov_tau, "gm_tau");
    close(s->bias_random_walk, o.bias_random_walk, "rw");
    close(s->scale_factor, o.scale_factor, "sf");
    close(s->scale_factor_sigma, o.scale_factor_sigma, "sf_sigma");
    close(s->misalignment, o.misalignment, "misalignment");
    EXPECT_NEAR(s->misalignment_sigma, o.misalignment_sigma, 1e-14 * s->misalignment_sigma);
    EXPECT_NEAR(s->quantization, o.quantization, 1e-14 * s->quantization);
  }
  close(a.gyro_g_sensitivity, b.gyro_g_sensitivity, "g_sens");
  EXPECT_NEAR(a.gyro_g_sensitivity_sigma, b.gyro_g_sensitivity_sigma,
              1e-14 * a.gyro_g_sensitivity_sigma);
}

TEST(ImuGrade, FormatParseRoundTrip) {
  for (const std::string& name : imu_grade_names()) {
    const ImuGrade g = imu_grade_info(name);
    const std::string text = format_imu_grade(g.model, g.name, g.provenance);
    const ImuGrade back = parse_imu_grade_info(TomlTable::parse_string(text, name + ".toml"));
    EXPECT_EQ(back.name, g.name);
    EXPECT_EQ(back.provenance, g.provenance);
    expect_models_close(g.model, back.model, name);
  }
  // A model using every field, per-axis values and matrices, and a provenance needing escapes.
  ImuErrorModel m = imu_grade("consumer-mems");
  m.accel.fixed_bias = Eigen::Vector3d(1e-3, -2.5e-3, 7e-4);
  m.gyro.fixed_bias = Eigen::Vector3d::Constant(-3e-6);
  m.accel.bias_random_walk = Eigen::Vector3d(1e-5, 2e-5, 3e-5);
  m.gyro.bias_random_walk = Eigen::Vector3d::Constant(1e-7);
  m.accel.scale_factor = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  m.gyro.gauss_markov_tau = Eigen::Vector3d(100, 200, 300);
  m.accel.misalignment << 0, 1e-3, 2e-3, -1e-3, 0, 3e-3, 4e-3, -5e-3, 0;
  m.gyro_g_sensitivity << 1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6, 7e-6, 8e-6, 9e-6;
  const std::string prov = "quote \" backslash \\ newline\n end";
  const std::string text = format_imu_grade(m, "everything", prov);
  const ImuGrade back = parse_imu_grade_info(TomlTable::parse_string(text, "everything.toml"));
  EXPECT_EQ(back.provenance, prov);
  expect_models_close(m, back.model, "everything");
  // The format is the same one the built-in texts use (human units in key names).
  EXPECT_NE(text.find("turn_on_bias_sigma_ug = 10000"), std::string::npos) << text;
  EXPECT_NE(text.find("fixed_bias_ug = ["), std::string::npos) << text;
}

TEST(ImuGrade, LoadGradeFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path good = dir / "navmc_imu_grade_test_good.toml";
  const std::filesystem::path bad = dir / "navmc_imu_grade_test_bad.toml";
  {
    std::ofstream(good) << imu_grade_text("tactical");
    std::ofstream(bad) << "name = \"x\"\n[gyro]\nturn_on_bias_sigma_dph = -1\n";
  }
  expect_models_close(load_imu_grade_file(good.string()), imu_grade("tactical"), "file");
  try {
    load_imu_grade_file(bad.string());
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(bad.string() + ":3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("deg/h"), std::string::npos) << msg;
  }
  EXPECT_THROW(load_imu_grade_file((dir / "navmc_no_such_grade.toml").string()), ConfigError);
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace navmc
