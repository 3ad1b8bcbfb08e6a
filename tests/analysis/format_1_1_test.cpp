// Format 1.1 of the campaign file (montecarlo/SCHEMA.md) end to end: the driver writes the
// showcase truth/estimate histories, the GPS-epoch whiteness sums and the matched_model cell
// attribute; the analysis uses them, and still reads a 1.0 file (the same file with the 1.1 and
// later objects removed and the version set back) with its fallback rule.
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include "navmc/analysis/cell_analysis.hpp"
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/run/run_record.hpp"

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navmc {
namespace {

namespace fs = std::filesystem;
const std::string kCampaigns = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_dir() { return test::scratch_dir("navmc_format11"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

// ci-consistency.toml with 3 runs per cell and `output_extra` appended to [output].
std::string run_ci(const std::string& name, const std::string& output_extra) {
  std::string text = read_text(kCampaigns + "/ci-consistency.toml");
  text.replace(text.find("runs = 100"), 10, "runs = 3");
  text += output_extra;
  const mc::Campaign c = mc::parse_campaign_string(text, kCampaigns + "/ci-consistency.toml", kCampaigns);
  mc::RunOptions o;
  o.output_path = (temp_dir() / (name + ".h5")).string();
  o.force = true;
  o.threads = 2;
  EXPECT_TRUE(mc::run_campaign(c, o).complete);
  return o.output_path;
}

std::vector<double> read_doubles(hid_t f, const std::string& path, std::vector<hsize_t>* dims = nullptr) {
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t s = H5Dget_space(d);
  std::vector<hsize_t> dd(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dd.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : dd) n *= x;
  std::vector<double> v(n);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  if (dims) *dims = dd;
  return v;
}

std::int64_t int_attr(hid_t loc, const char* name, int index = 0) {
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  std::int64_t v[4] = {0, 0, 0, 0};
  H5Aread(a, H5T_NATIVE_INT64, v);
  H5Aclose(a);
  return v[index];
}

TEST(Format11, ShowcaseStatesAgreeWithTheStoredErrors) {
  const std::string h5 = run_ci("showcase", "trajectory_runs = 2\n");
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(int_attr(f, "format_version", 0), 1);
  EXPECT_GE(int_attr(f, "format_version", 1), 1);  // 1.1 or a later minor version
  const std::string g = "cells/cell_0000/";
  std::vector<hsize_t> dims;
  const std::vector<double> tru = read_doubles(f, g + "truth_states", &dims);
  const std::vector<double> est = read_doubles(f, g + "estimate_states");
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_EQ(dims[0], 2u);  // trajectory_runs = 2 of 3 runs
  EXPECT_EQ(dims[2], static_cast<hsize_t>(kNavComponents));
  const std::size_t E = dims[1], W = dims[2];
  const std::vector<double> pos = read_doubles(f, g + "pos_error_ned");
  const std::vector<double> att = read_doubles(f, g + "att_error_rpy_deg");
  const std::vector<double> err = read_doubles(f, g + "error");
  ASSERT_GT(E, 100u);
  // Start of the ci-consistency flight: 52 N, 1 W, 1000 m, 80 m/s at heading 30 deg.
  EXPECT_NEAR(tru[kNavLat], 52.0, 1e-6);
  EXPECT_NEAR(tru[kNavLon], -1.0, 1e-6);
  EXPECT_NEAR(tru[kNavHeight], 1000.0, 1e-3);
  EXPECT_NEAR(std::hypot(tru[kNavVelN], tru[kNavVelE]), 80.0, 1e-6);
  EXPECT_NEAR(tru[kNavYaw], 30.0, 1e-6);
  const double deg = M_PI / 180.0, R_earth = 6.38e6;
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t k = 0; k < E; k += 10) {
      const double* t = &tru[(r * E + k) * W];
      const double* e = &est[(r * E + k) * W];
      const double* dp = &pos[(r * E + k) * 3];
      const double* da = &att[(r * E + k) * 3];
      const double* dx = &err[(r * E + k) * 17];
      // Estimate minus truth in human units matches the stored NED / Euler / bias errors (the
      // NED position error is resolved at the true position: equal to first order, |dr| ~ m).
      EXPECT_NEAR((e[kNavLat] - t[kNavLat]) * deg * R_earth, dp[0], 0.01 * std::abs(dp[0]) + 0.05);
      EXPECT_NEAR(-(e[kNavHeight] - t[kNavHeight]), dp[2], 1e-3);
      // The estimate's Euler angles are w.r.t. NED at the estimated position, the stored error's
      // at the true one: they differ by the NED tilt |dr| / R ~ 1e-5 deg for metre-level errors.
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(e[kNavRoll + j] - t[kNavRoll + j], da[j], 1e-4);
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(e[kNavAccelBiasX + j] - t[kNavAccelBiasX + j], dx[9 + j], 1e-9);
        EXPECT_NEAR((e[kNavGyroBiasX + j] - t[kNavGyroBiasX + j]) * deg / 3600.0, dx[12 + j], 1e-12);
      }
      EXPECT_NEAR(e[kNavClockBias] - t[kNavClockBias], dx[15], 1e-6);
    }
  // Matched cell (r_scale = 1) and its overconfident control.
  const hid_t c0 = H5Gopen2(f, "cells/cell_0000", H5P_DEFAULT);
  const hid_t c1 = H5Gopen2(f, "cells/cell_0001", H5P_DEFAULT);
  EXPECT_EQ(int_attr(c0, "matched_model"), 1);
  EXPECT_EQ(int_attr(c1, "matched_model"), 0);
  H5Gclose(c0);
  H5Gclose(c1);
  std::vector<hsize_t> wd;
  const std::vector<double> cnt = read_doubles(f, g + "run_whiteness_lag_count", &wd);
  ASSERT_EQ(wd.size(), 3u);
  EXPECT_EQ(wd[0], 3u);
  EXPECT_EQ(wd[1], 3u);
  EXPECT_EQ(wd[2], 10u);
  EXPECT_GT(cnt[0], 1000.0);  // pseudorange pairs at lag 1 GPS epoch of run 0
  H5Fclose(f);

  const analysis::CampaignFile file(h5);
  const analysis::CellInfo& cell = file.cell("r_scale=1");
  EXPECT_EQ(cell.trajectory_runs, 2);
  EXPECT_TRUE(cell.has_gps_whiteness);
  ASSERT_TRUE(cell.matched_model.has_value());
  analysis::AnalysisOptions opt;
  const analysis::CellAnalysis a = analysis::analyze_cell(file, cell, opt);
  EXPECT_TRUE(a.matched);
  EXPECT_EQ(a.matched_reason.rfind("rule:", 0), 0u) << a.matched_reason;
  ASSERT_EQ(a.gps_whiteness.size(), 2u);
  EXPECT_TRUE(a.gps_whiteness[0].gps_epochs);
  EXPECT_DOUBLE_EQ(a.gps_whiteness[0].lag_interval_s, 0.5);  // 2 Hz GPS
  const analysis::CellAnalysis b = analysis::analyze_cell(file, file.cell("r_scale=0.5"), opt);
  EXPECT_FALSE(b.matched);
  EXPECT_NE(b.matched_reason.find("r_scale = 0.5"), std::string::npos) << b.matched_reason;
}

TEST(Format11, TrajectoryRunsZeroDisablesAndNegativeIsRejected) {
  const std::string h5 = run_ci("no-showcase", "trajectory_runs = 0\n");
  const analysis::CampaignFile file(h5);
  EXPECT_EQ(file.cells()[0].trajectory_runs, 0);
  std::string text = read_text(kCampaigns + "/ci-consistency.toml") + "trajectory_runs = -1\n";
  try {
    mc::parse_campaign_string(text, "neg.toml", kCampaigns);
    FAIL() << "trajectory_runs = -1 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory_runs"), std::string::npos) << e.what();
  }
  mc::OutputOptions o;
  o.trajectory_runs = -2;
  ASSERT_TRUE(o.validate().has_value());
  EXPECT_NE(o.validate()->find("output.trajectory_runs"), std::string::npos);
}

TEST(Format11, ReaderStillReadsFormat10Files) {
  const std::string src = run_ci("v11", "");
  const std::string h5 = (temp_dir() / "v10.h5").string();
  fs::copy_file(src, h5, fs::copy_options::overwrite_existing);
  {
    const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const std::int64_t v10[2] = {1, 0};
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, v10);
    H5Aclose(a);
    for (const char* cell : {"cells/cell_0000", "cells/cell_0001"}) {
      const hid_t g = H5Gopen2(f, cell, H5P_DEFAULT);
      // The objects of 1.1 and of later minor versions.
      for (const char* d : {"truth_states", "estimate_states", "run_whiteness_lag_sum", "run_whiteness_lag_count",
                            "run_whiteness_sq_sum", "run_whiteness_sq_count", "run_denial_start_s", "run_denial_end_s"})
        EXPECT_GE(H5Ldelete(g, d, H5P_DEFAULT), 0) << d;
      for (const char* a : {"matched_model", "matched_model_reason", "eff_denial_kind"})
        EXPECT_GE(H5Adelete(g, a), 0) << a;
      H5Gclose(g);
    }
    H5Fclose(f);
  }
  const analysis::CampaignFile file(h5);
  EXPECT_EQ(file.format_version()[1], 0);
  const analysis::CellInfo& cell = file.cell("r_scale=1");
  EXPECT_FALSE(cell.matched_model.has_value());
  EXPECT_FALSE(cell.has_gps_whiteness);
  EXPECT_EQ(cell.trajectory_runs, 0);
  analysis::AnalysisOptions opt;
  const analysis::CellAnalysis a = analysis::analyze_cell(file, cell, opt);
  EXPECT_TRUE(a.matched) << a.matched_reason;  // fallback rule on the stored campaign text
  EXPECT_TRUE(a.gps_whiteness.empty());
  EXPECT_FALSE(a.whiteness.empty());  // record-epoch whiteness from the stored innovations
  const analysis::CellAnalysis b = analysis::analyze_cell(file, file.cell("r_scale=0.5"), opt);
  EXPECT_FALSE(b.matched);
  EXPECT_NE(b.matched_reason.find("r_scale = 0.5"), std::string::npos);
}

}  // namespace
}  // namespace navmc
