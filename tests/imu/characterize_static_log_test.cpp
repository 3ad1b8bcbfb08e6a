#include "navmc/imu/static_log_reader.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/imu/characterize.hpp"
#include "navmc/units.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace navmc {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("navmc_h8_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// Expect a ConfigError whose message contains `needle`.
template <class F>
void expect_config_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

std::vector<StaticSample> read_all(const std::string& path, const StaticLogOptions& o = {}) {
  StaticLogReader r(path, o);
  std::vector<StaticSample> out;
  StaticSample s;
  while (r.next(s)) out.push_back(s);
  return out;
}

TEST(StaticLogReader, HeaderWithDegreesAndMps2) {
  const std::string p = write_temp("deg.csv",
                                   "# comment\n"
                                   "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n"
                                   "0.00,1,2,3,0.1,0.2,9.8\n"
                                   "0.01, 1 ,2,3,0.1,0.2,9.8\n"
                                   "\n"
                                   "0.02,-1,2,3,0.1,0.2,9.8\r\n");
  StaticLogReader r(p, {});
  EXPECT_NEAR(r.rate_hz(), 100.0, 1e-9);  // median time step
  EXPECT_TRUE(r.stats().rate_from_time);
  StaticSample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_NEAR(s.omega_ib_b[1], 2.0 * units::kDeg, 1e-15);
  EXPECT_EQ(s.f_ib_b[2], 9.8);
  ASSERT_TRUE(r.next(s));
  ASSERT_TRUE(r.next(s));
  EXPECT_NEAR(s.omega_ib_b[0], -units::kDeg, 1e-15);
  EXPECT_EQ(s.t, 0.02);
  EXPECT_FALSE(r.next(s));
  EXPECT_EQ(r.stats().samples, 3u);
}

TEST(StaticLogReader, IncrementColumnsAnyOrderAreDividedByThePeriod) {
  const std::string p = write_temp("inc.csv",
                                   "dv_z_mps,dv_y_mps,dv_x_mps,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad\n"
                                   "0.0981,0,0,1e-6,2e-6,3e-6\n"
                                   "0.0981,0,0,1e-6,2e-6,3e-6\n");
  StaticLogOptions o;
  o.rate_hz = 100.0;  // no time column: rate required
  const std::vector<StaticSample> s = read_all(p, o);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0].f_ib_b[2], 9.81, 1e-12);
  EXPECT_NEAR(s[0].omega_ib_b[2], 3e-4, 1e-16);
  EXPECT_NEAR(s[1].t, 0.01, 1e-15);  // k / rate
  expect_config_error([&] { read_all(p, {}); }, "--rate");
}

TEST(StaticLogReader, HeaderlessNeedsUnitsAndConvertsG) {
  const std::string p = write_temp("nohdr.csv", "0,0.1,0.2,0.3,0,0,1\n0.005,0.1,0.2,0.3,0,0,1\n");
  expect_config_error([&] { read_all(p, {}); }, "--gyro-unit");
  StaticLogOptions o;
  o.gyro_unit = GyroColumnUnit::kRadPerS;
  o.accel_unit = AccelColumnUnit::kG;
  StaticLogReader r(p, o);
  EXPECT_NEAR(r.rate_hz(), 200.0, 1e-9);
  StaticSample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.omega_ib_b[2], 0.3);
  EXPECT_EQ(s.f_ib_b[2], units::kStandardGravity);
}

TEST(StaticLogReader, MalformedLineStopsWithLineNumber) {
  const std::string text =
      "time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_g,accel_y_g,accel_z_g\n"
      "0.00,0,0,0,0,0,1\n"
      "0.01,0,0,0,0,0,1\n"
      "0.02,0,0,abc,0,0,1\n"    // line 4: not a number
      "0.03,0,0,0,0,0\n"        // line 5: too few fields
      "0.03,0,0,0,0,0,1\n"      // line 6: time does not increase
      "0.04,0,0,0,0,0,1\n";
  const std::string p = write_temp("bad.csv", text);
  StaticLogOptions o;
  o.rate_hz = 100.0;
  expect_config_error([&] { read_all(p, o); }, p + ":4: field 4 'abc'");
  o.skip_bad_lines = true;
  StaticLogReader r(p, o);
  StaticSample s;
  int n = 0;
  while (r.next(s)) ++n;
  // Line 6 repeats t = 0.03 but the previous *valid* time is 0.02, so it is accepted.
  EXPECT_EQ(n, 4);  // lines 2, 3, 6, 7
  EXPECT_EQ(r.stats().bad_lines, 2u);
  EXPECT_EQ(r.stats().first_bad_lines, (std::vector<std::uint64_t>{4, 5}));
  const std::string p2 = write_temp("back.csv",
                                    "time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_g,accel_y_g,accel_z_g\n"
                                    "0.00,0,0,0,0,0,1\n0.01,0,0,0,0,0,1\n0.005,0,0,0,0,0,1\n");
  expect_config_error([&] { read_all(p2, {}); }, p2 + ":4: time 0.005 s does not increase");
}

TEST(StaticLogReader, BadHeadersAreRejected) {
  const auto reject = [](const std::string& header, const std::string& needle) {
    const std::string p = write_temp("hdr.csv", header + "\n0,0,0,0,0,0,0\n");
    expect_config_error([&] { StaticLogReader r(p, {}); }, needle);
  };
  reject("time_s,gyro_x_dps,gyro_y_dps,gyro_z_radps,accel_x_g,accel_y_g,accel_z_g", "same unit");
  reject("time_s,gyro_x_dps,gyro_y_dps,gyro_q_dps,accel_x_g,accel_y_g,accel_z_g", "axis");
  reject("time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,temperature_c", "unknown column");
  reject("time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g", "lacks an accel axis");
  reject("time_s,gyro_x_mps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g", "unknown unit");
  expect_config_error([] { StaticLogReader r("/nonexistent/navmc.csv", {}); }, "cannot open");
}

TEST(StaticLogReader, CountsTimeGaps) {
  std::string text = "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
  for (int k = 0; k < 50; ++k) text += std::to_string(k < 25 ? 0.01 * k : 0.01 * k + 0.5) + ",0,0,0,0,0,9.8\n";
  StaticLogReader r(write_temp("gap.csv", text), {});
  StaticSample s;
  while (r.next(s)) {
  }
  EXPECT_EQ(r.stats().time_gaps, 1u);
}

TEST(CharacterizeStaticLog, TooShortRecordIsAnInputError) {
  std::string text = "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
  for (int k = 0; k < 50; ++k) text += std::to_string(0.01 * k) + ",0,0,0,0,0,9.8\n";
  expect_config_error([&] { characterize_static_log(write_temp("short.csv", text), {}, {}); },
                      "valid samples");
}

}  // namespace
}  // namespace navmc
